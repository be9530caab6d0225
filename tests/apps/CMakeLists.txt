# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of build/bin/roomscan: exit codes and messages.
set(RS $<TARGET_FILE:roomscan>)
set(SAMPLE ${PROJECT_SOURCE_DIR}/data/sample/office_sweep_small.pcd)

add_test(NAME cli_help COMMAND ${RS} --help)
add_test(NAME cli_version COMMAND ${RS} --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "roomscan ${PROJECT_VERSION}")
add_test(NAME cli_info_sample COMMAND ${RS} info ${SAMPLE})
set_tests_properties(cli_info_sample PROPERTIES PASS_REGULAR_EXPRESSION "points +[0-9]+ \\([0-9]+ x [0-9]+, organized\\)")

# roomscan_expect_failure(<name> <exit code> <stderr regex> args...)
function(roomscan_expect_failure name code regex)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DEXPECT_CODE=${code} -DEXPECT_REGEX=${regex}
    "-DCOMMAND=${RS};${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
endfunction()
roomscan_expect_failure(cli_no_subcommand 2 "subcommand")
roomscan_expect_failure(cli_unknown_option 2 "--bogus" info --bogus ${SAMPLE})
roomscan_expect_failure(cli_missing_file 1 "no such file" info /nonexistent.pcd)
roomscan_expect_failure(cli_not_a_pcd 1 "not a valid PCD" info ${PROJECT_SOURCE_DIR}/README.md)

# roomscan eval: label files for the 17328-point sample (361 x 48), written at configure time.
set(EVAL_DIR ${CMAKE_CURRENT_BINARY_DIR}/eval)
string(REPEAT "0\n" 8664 EVAL_HALF0)
string(REPEAT "1\n" 8664 EVAL_HALF1)
file(WRITE ${EVAL_DIR}/gt_two.txt "${EVAL_HALF0}${EVAL_HALF1}")
file(WRITE ${EVAL_DIR}/pred_one.txt "${EVAL_HALF0}${EVAL_HALF0}")
file(WRITE ${EVAL_DIR}/three.txt "0\n0\n1\n")
file(WRITE ${EVAL_DIR}/not_int.txt "0\nwall\n")
add_test(NAME cli_eval_perfect COMMAND ${RS} eval ${SAMPLE} --labels ${EVAL_DIR}/gt_two.txt --gt ${EVAL_DIR}/gt_two.txt)
set_tests_properties(cli_eval_perfect PROPERTIES PASS_REGULAR_EXPRESSION "correct +2.*F1 1.0000")
add_test(NAME cli_eval_under_json
  COMMAND ${RS} eval ${SAMPLE} --labels ${EVAL_DIR}/pred_one.txt --gt ${EVAL_DIR}/gt_two.txt --tolerance 0.9 --json)
set_tests_properties(cli_eval_under_json PROPERTIES PASS_REGULAR_EXPRESSION "\"under_segmented\": 1")
roomscan_expect_failure(cli_eval_missing_gt 2 "--gt" eval ${SAMPLE} --labels ${EVAL_DIR}/gt_two.txt)
roomscan_expect_failure(cli_eval_bad_tolerance 2 "roomscan::SegComp::tolerance" eval ${SAMPLE}
  --labels ${EVAL_DIR}/gt_two.txt --gt ${EVAL_DIR}/gt_two.txt --tolerance 0.5)
roomscan_expect_failure(cli_eval_label_count 1 "has 3 labels but .* has 17328 points" eval ${SAMPLE}
  --labels ${EVAL_DIR}/three.txt --gt ${EVAL_DIR}/gt_two.txt)
roomscan_expect_failure(cli_eval_gt_count 1 "three.txt' has 3 labels" eval ${SAMPLE}
  --labels ${EVAL_DIR}/gt_two.txt --gt ${EVAL_DIR}/three.txt)
roomscan_expect_failure(cli_eval_not_integer 1 "not an integer label" eval ${SAMPLE}
  --labels ${EVAL_DIR}/not_int.txt --gt ${EVAL_DIR}/gt_two.txt)
roomscan_expect_failure(cli_eval_missing_labels 1 "no such file" eval ${SAMPLE}
  --labels /nonexistent_labels.txt --gt ${EVAL_DIR}/gt_two.txt)

# roomscan extract: one option per row of the parameter table (grid_plane_params.h), defaults in --help, the table
# as Markdown with --params-doc; bad values exit 2 naming the field.
add_test(NAME cli_extract_params_doc COMMAND ${RS} extract --params-doc)
set_tests_properties(cli_extract_params_doc PROPERTIES PASS_REGULAR_EXPRESSION
  "^[|] parameter [|].*\n[|] `inlier_distance` [|] `--inlier-distance` [|] 0.05 [|] m [|] > 0 [|].*[|] `threads` [|]")
add_test(NAME cli_extract_help_defaults COMMAND ${RS} extract --help)
set_tests_properties(cli_extract_help_defaults PROPERTIES PASS_REGULAR_EXPRESSION
  "--min-points INT=10 .*--score TEXT=msac .*--refine,--no-refine.*--max-merge-gap FLOAT=3 .*--no-narrow-fit")
roomscan_expect_failure(cli_extract_bad_score 2 "--score: .*'ransac' is unknown \\(valid: distance_sum, msac\\)" extract
  ${SAMPLE} --score ransac)
roomscan_expect_failure(cli_extract_bad_see_through 2 "Params::see_through_ratio = 0 is invalid: must lie in \\(0, 1\\]"
  extract ${SAMPLE} --see-through-ratio 0)
roomscan_expect_failure(cli_extract_switches 0 "^$" extract ${SAMPLE} -q --no-refine --no-visibility-merge
  --no-narrow-fit --score distance_sum --outline hull --max-merge-gap 1)

# roomscan smooth: parameters are checked before any file is read (exit 2), data and file errors exit 1.
set(SMOOTH_OUT ${CMAKE_CURRENT_BINARY_DIR}/smooth_out.pcd)
roomscan_expect_failure(cli_smooth_missing_file 1 "no such file" smooth /nonexistent.pcd -o ${SMOOTH_OUT})
roomscan_expect_failure(cli_smooth_even_window 2 "window_size = 4" smooth /nonexistent.pcd -o ${SMOOTH_OUT} --window 4)
roomscan_expect_failure(cli_smooth_negative_jump 2 "max_range_jump" smooth /nonexistent.pcd -o ${SMOOTH_OUT} --max-jump -0.1)
roomscan_expect_failure(cli_smooth_needs_output 2 "output" smooth /nonexistent.pcd)
roomscan_expect_failure(cli_smooth_not_a_pcd 1 "not a valid PCD" smooth ${PROJECT_SOURCE_DIR}/README.md -o ${SMOOTH_OUT})
if(EXISTS ${ROOMSCAN_SHARED_DATA_DIR}/pcl_rooms/room_scan1.pcd)
  roomscan_expect_failure(cli_smooth_unorganized 1 "not organized" smooth
    ${ROOMSCAN_SHARED_DATA_DIR}/pcl_rooms/room_scan1.pcd -o ${SMOOTH_OUT})
endif()
if(EXISTS ${ROOMSCAN_SHARED_DATA_DIR}/dlut/A601.pcd)
  add_test(NAME cli_smooth_dlut COMMAND ${RS} smooth ${ROOMSCAN_SHARED_DATA_DIR}/dlut/A601.pcd
    -o ${CMAKE_CURRENT_BINARY_DIR}/smooth_A601.pcd --window 7 --max-jump inf)
  set_tests_properties(cli_smooth_dlut PROPERTIES FIXTURES_SETUP smooth_dlut)
  add_test(NAME cli_smooth_dlut_info COMMAND ${RS} info ${CMAKE_CURRENT_BINARY_DIR}/smooth_A601.pcd)
  set_tests_properties(cli_smooth_dlut_info PROPERTIES FIXTURES_REQUIRED smooth_dlut
    PASS_REGULAR_EXPRESSION "361 x 144, organized.*1805 at \\(0,0,0\\)")
endif()

# roomscan render (needs X: `make test` runs ctest under xvfb-run). Quiet on success when stderr is piped.
if(TARGET roomscan_render)
  set(RENDER_DIR ${CMAKE_CURRENT_BINARY_DIR}/render)
  configure_file(${SAMPLE} ${RENDER_DIR}/second_room.pcd COPYONLY)
  file(WRITE ${RENDER_DIR}/floor.json "{\"planes\": [{\"id\": 0, \"normal\": [0, 0, 1], \"d\": -1, \"centroid\": [1.25, 0, -1],
    \"eigenvalues\": [0, 0.1, 0.2], \"u\": [1, 0, 0], \"v\": [0, 1, 0], \"rms\": 0.01, \"rect_min\": [-1.25, -1.5],
    \"rect_max\": [1.25, 1.5], \"box\": {\"min\": [0, -1.5, -1.01], \"max\": [2.5, 1.5, -0.99]}, \"outline\": [],
    \"class\": \"floor\"}]}\n")
  file(WRITE ${RENDER_DIR}/three_labels.txt "0\n0\n1\n")
  roomscan_expect_failure(cli_render_sample 0 "^$" render ${SAMPLE} -o ${RENDER_DIR}/sample.png --size 320x240)
  roomscan_expect_failure(cli_render_planes_top 0 "^$" render ${SAMPLE} --planes ${RENDER_DIR}/floor.json
    -o ${RENDER_DIR}/sample_planes.png --view top --size 320x240)
  roomscan_expect_failure(cli_render_two_inputs_quiet 0 "^$" render ${SAMPLE} ${RENDER_DIR}/second_room.pcd
    --out-dir ${RENDER_DIR}/batch --size 160x120)
  roomscan_expect_failure(cli_render_same_stem 2 "would both be written" render ${SAMPLE} ${SAMPLE}
    --out-dir ${RENDER_DIR}/batch)
  roomscan_expect_failure(cli_render_bad_view 2 "--view" render ${SAMPLE} -o ${RENDER_DIR}/x.png --view diagonal)
  roomscan_expect_failure(cli_render_bad_size 2 "--size '12'" render ${SAMPLE} -o ${RENDER_DIR}/x.png --size 12)
  roomscan_expect_failure(cli_render_small_size 2 "roomscan::RenderOptions::width = 8" render ${SAMPLE}
    -o ${RENDER_DIR}/x.png --size 8x100)
  roomscan_expect_failure(cli_render_no_output 2 "no output" render ${SAMPLE})
  roomscan_expect_failure(cli_render_several_with_o 2 "use --out-dir" render ${SAMPLE} ${SAMPLE} -o ${RENDER_DIR}/x.png)
  roomscan_expect_failure(cli_render_missing_file 1 "no such file" render /nonexistent.pcd -o ${RENDER_DIR}/x.png)
  roomscan_expect_failure(cli_render_no_intensity 1 "no intensity field" render ${SAMPLE} -o ${RENDER_DIR}/x.png
    --color intensity)
  roomscan_expect_failure(cli_render_label_count 1 "has 3 labels but .* has 17328 points" render ${SAMPLE}
    --labels ${RENDER_DIR}/three_labels.txt -o ${RENDER_DIR}/x.png)
  add_test(NAME cli_render_no_display COMMAND ${CMAKE_COMMAND} -DEXPECT_CODE=1 "-DEXPECT_REGEX=DISPLAY is not set.*xvfb-run -a"
    "-DCOMMAND=${CMAKE_COMMAND};-E;env;--unset=DISPLAY;${RS};render;${SAMPLE};-o;${RENDER_DIR}/x.png"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
endif()

# roomscan simulate --record / roomscan replay: a recorded noise-free office sweep assembled again.
set(RECORD_DIR ${CMAKE_CURRENT_BINARY_DIR}/record)
add_test(NAME cli_simulate_record COMMAND ${RS} simulate --noise 0 --record ${RECORD_DIR})
set_tests_properties(cli_simulate_record PROPERTIES FIXTURES_SETUP roomscan_recording
  PASS_REGULAR_EXPRESSION "recorded 3[0-9][0-9] telegrams")
add_test(NAME cli_replay_recording COMMAND ${RS} replay --serial ${RECORD_DIR}/serial.bin --can ${RECORD_DIR}/can.log
  -o ${RECORD_DIR}/sweeps)
set_tests_properties(cli_replay_recording PROPERTIES FIXTURES_REQUIRED roomscan_recording
  PASS_REGULAR_EXPRESSION "\"crc_errors\": 0.*\"sweeps\": 1,")
add_test(NAME cli_replay_keep_partial COMMAND ${RS} replay --serial ${RECORD_DIR}/serial.bin
  --can ${RECORD_DIR}/can.log -o ${RECORD_DIR}/partial --keep-partial)
set_tests_properties(cli_replay_keep_partial PROPERTIES FIXTURES_REQUIRED roomscan_recording
  PASS_REGULAR_EXPRESSION "\"sweeps\": 3,")
roomscan_expect_failure(cli_replay_missing_file 1 "serial.bin" replay --serial /nonexistent/serial.bin
  --can /nonexistent/can.log -o ${RECORD_DIR}/none)
roomscan_expect_failure(cli_simulate_record_other_scanner 2 "LMS200 device streams only" simulate --scanner s300
  --record ${RECORD_DIR}/s300)
roomscan_expect_failure(cli_replay_bad_mirror_offset 2 "mirror_offset = 5" replay --serial ${RECORD_DIR}/serial.bin
  --can ${RECORD_DIR}/can.log -o ${RECORD_DIR}/x --mirror-offset 5)

# The numbered examples run on the sample sweep and on a fresh recording of the simulator.
set(EX_DIR ${CMAKE_CURRENT_BINARY_DIR}/examples)
add_test(NAME examples_make_recording COMMAND ${RS} simulate --scene office --sweeps 1 -o ${EX_DIR}/sweep.pcd
  --record ${EX_DIR}/recording -q)
set_tests_properties(examples_make_recording PROPERTIES FIXTURES_SETUP example_data)
file(MAKE_DIRECTORY ${EX_DIR})
add_test(NAME example_01_extract_planes COMMAND example_01_extract_planes ${SAMPLE})
set_tests_properties(example_01_extract_planes PROPERTIES PASS_REGULAR_EXPRESSION "plane 0: ")
add_test(NAME example_02_smooth_then_extract COMMAND example_02_smooth_then_extract ${EX_DIR}/sweep.pcd)
add_test(NAME example_03_grabber_pipeline COMMAND example_03_grabber_pipeline ${EX_DIR}/recording)
set_tests_properties(example_02_smooth_then_extract example_03_grabber_pipeline PROPERTIES
  FIXTURES_REQUIRED example_data PASS_REGULAR_EXPRESSION "plane 0: ")
if(TARGET example_04_render)
  add_test(NAME example_04_render COMMAND example_04_render ${SAMPLE} ${EX_DIR}/example.png)
  set_tests_properties(example_04_render PROPERTIES PASS_REGULAR_EXPRESSION "planes -> ")
endif()

# roomscan grab / replay with --smooth --extract on a fresh two-sweep recording; record and grab on devices that
# are not there (no SocketCAN here; a pty master stands in for a serial device that opens) fail in one line and
# leave no files. rsnocan0 fails with or without SocketCAN in the kernel.
set(GRAB_DIR ${CMAKE_CURRENT_BINARY_DIR}/grab)
file(REMOVE_RECURSE ${GRAB_DIR}/record_missing_serial ${GRAB_DIR}/record_no_can ${GRAB_DIR}/grab_missing_serial
  ${GRAB_DIR}/grab_no_can)
file(WRITE ${GRAB_DIR}/expect_absent.cmake
  "if(EXISTS \"\${ABSENT}\")\n  message(FATAL_ERROR \"\${ABSENT} was left behind\")\nendif()\n")
add_test(NAME cli_grab_make_recording COMMAND ${RS} simulate --record ${GRAB_DIR}/recording --sweeps 2 -q)
set_tests_properties(cli_grab_make_recording PROPERTIES FIXTURES_SETUP grab_recording)
add_test(NAME cli_grab_recording_extract COMMAND ${RS} grab --recording ${GRAB_DIR}/recording -o ${GRAB_DIR}/out
  --extract)
set_tests_properties(cli_grab_recording_extract PROPERTIES FIXTURES_REQUIRED grab_recording FIXTURES_SETUP grab_out
  PASS_REGULAR_EXPRESSION "\"planes_per_sweep\": \\[\n +[1-9][0-9]*,\n +[1-9][0-9]*\n +\\].*\"sweeps\": 2,")
add_test(NAME cli_grab_sweep_files COMMAND ${RS} info ${GRAB_DIR}/out/sweep_0000.pcd ${GRAB_DIR}/out/sweep_0001.pcd)
set_tests_properties(cli_grab_sweep_files PROPERTIES FIXTURES_REQUIRED grab_out
  PASS_REGULAR_EXPRESSION "sweep_0000.pcd\n +points +106856 \\(361 x 296, organized\\)\n +fields .*label:i32.*sweep_0001.pcd")
add_test(NAME cli_grab_planes_json COMMAND ${CMAKE_COMMAND} -E cat ${GRAB_DIR}/out/sweep_0000_planes.json
  ${GRAB_DIR}/out/sweep_0001_planes.json)
set_tests_properties(cli_grab_planes_json PROPERTIES FIXTURES_REQUIRED grab_out
  PASS_REGULAR_EXPRESSION "\"input\": \"[^\"]*sweep_0000.pcd\".*\"planes\": \\[\n +{\n +\"area\".*\"input\": \"[^\"]*sweep_0001.pcd\"")
add_test(NAME cli_grab_recording_one_sweep_smooth COMMAND ${RS} grab --recording ${GRAB_DIR}/recording
  -o ${GRAB_DIR}/one --sweeps 1 --smooth)
set_tests_properties(cli_grab_recording_one_sweep_smooth PROPERTIES FIXTURES_REQUIRED grab_recording
  PASS_REGULAR_EXPRESSION "\"sweeps\": 1,")
add_test(NAME cli_replay_smooth_extract COMMAND ${RS} replay --serial ${GRAB_DIR}/recording/serial.bin
  --can ${GRAB_DIR}/recording/can.log -o ${GRAB_DIR}/replayed --smooth --extract --cell-size 0.25)
set_tests_properties(cli_replay_smooth_extract PROPERTIES FIXTURES_REQUIRED grab_recording
  PASS_REGULAR_EXPRESSION "\"planes_per_sweep\": \\[\n +[1-9][0-9]*,\n +[1-9][0-9]*\n +\\].*\"sweeps\": 2,")
roomscan_expect_failure(cli_grab_bad_window 2 "window_size = 4" grab --recording ${GRAB_DIR}/recording
  -o ${GRAB_DIR}/x --smooth --window 4)
roomscan_expect_failure(cli_grab_needs_a_source 2 "--recording DIR" grab -o ${GRAB_DIR}/x)
roomscan_expect_failure(cli_grab_recording_excludes_serial 2 "excludes" grab --recording ${GRAB_DIR}/recording
  --serial /dev/ttyUSB0 -o ${GRAB_DIR}/x)
roomscan_expect_failure(cli_grab_missing_recording 1 "serial.bin" grab --recording /nonexistent -o ${GRAB_DIR}/x)
foreach(cmd record grab)
  roomscan_expect_failure(cli_${cmd}_missing_serial 1 "SerialPort::open\\(/nonexistent/ttyUSB0\\)" ${cmd}
    --serial /nonexistent/ttyUSB0 --can can0 -o ${GRAB_DIR}/${cmd}_missing_serial)
  roomscan_expect_failure(cli_${cmd}_no_can 1 "SocketCanTransport\\(rsnocan0\\)" ${cmd} --serial /dev/ptmx
    --can rsnocan0 -o ${GRAB_DIR}/${cmd}_no_can)
  foreach(case missing_serial no_can)
    set_tests_properties(cli_${cmd}_${case} PROPERTIES FIXTURES_SETUP ${cmd}_${case})
    add_test(NAME cli_${cmd}_${case}_leaves_nothing COMMAND ${CMAKE_COMMAND} -DABSENT=${GRAB_DIR}/${cmd}_${case}
      -P ${GRAB_DIR}/expect_absent.cmake)
    set_tests_properties(cli_${cmd}_${case}_leaves_nothing PROPERTIES FIXTURES_REQUIRED ${cmd}_${case})
  endforeach()
endforeach()
roomscan_expect_failure(cli_record_bad_duration 2 "--duration must be >= 0" record --serial /dev/ptmx --can can0
  -o ${GRAB_DIR}/x --duration -1)
roomscan_expect_failure(cli_record_needs_can 2 "--can" record --serial /dev/ptmx -o ${GRAB_DIR}/x)
