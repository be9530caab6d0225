# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of build/bin/roomscan and the numbered examples: exit codes, messages, values and the files
# written. Every test runs through run_cli.cmake, which checks the exit code (0 included) and the checks named below.
set(RS $<TARGET_FILE:roomscan>)
set(SAMPLE ${PROJECT_SOURCE_DIR}/data/sample/office_sweep_small.pcd)
set(RUN_CLI ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake --)

# roomscan_check(<name> EXIT <code> <checks>... RUN <program> <args>...): the checks of run_cli.cmake, as they are.
# Every argument passes through CMake lists: no ';', and [ ] balanced in each (match a lone bracket with '.').
function(roomscan_check name)
  add_test(NAME ${name} COMMAND ${RUN_CLI} ${ARGN})
endfunction()

# roomscan_success(<name> <checks>... RUN <program> <args>...): exits 0 with nothing on stderr, and the checks.
function(roomscan_success name)
  roomscan_check(${name} EXIT 0 LINES STDERR 0 ${ARGN})
endfunction()

# roomscan_expect_failure(<name> <exit code> <stderr regex> <roomscan args>...): exits with the code, prints one
# stderr line matching the regex and nothing on stdout, and leaves nothing at the path after -o, --output, --out-dir
# or --record ("no partial file on failure"; the path is removed before the run).
function(roomscan_expect_failure name code regex)
  set(absent "")
  set(next_is_output OFF)
  foreach(arg IN LISTS ARGN)
    if(next_is_output)
      list(APPEND absent ABSENT ${arg})
    endif()
    set(next_is_output OFF)
    if(arg MATCHES "^(-o|--output|--out-dir|--record)$")
      set(next_is_output ON)
    endif()
  endforeach()
  roomscan_check(${name} EXIT ${code} MATCHES STDERR "${regex}" LINES STDERR 1 LINES STDOUT 0 ${absent}
    RUN ${RS} ${ARGN})
endfunction()

# plane_is(<var> <planes JSON> <index> <x|y|z> <+|-> <d lo> <d hi>): appends to <var> the checks that plane <index>
# of the file faces +axis or -axis (the normal's component beyond 0.9995, i.e. within 1.8 deg) and has its offset d
# (points x of the plane have <normal, x> = d) in [lo, hi] m.
function(plane_is var json index axis sign lo hi)
  string(FIND "xyz" ${axis} component)
  if(sign STREQUAL "+")
    set(range 0.9995 1)
  else()
    set(range -1 -0.9995)
  endif()
  set(${var} ${${var}} JSON_NUMBER ${json} planes.${index}.normal.${component} ${range}
    JSON_NUMBER ${json} planes.${index}.d ${lo} ${hi} PARENT_SCOPE)
endfunction()

# example_plane_is(<var> <index> <x|y|z> <+|-> <d lo> <d hi>): the same on stdout lines of examples 2 and 3,
# "plane 0: normal (-0.000 1.000 0.000), d -3.500 m, ..." (three decimals).
function(example_plane_is var index axis sign lo hi)
  set(number "(-?[0-9.]+)")
  set(before_x "plane ${index}: normal \\(")
  set(before_y "${before_x}[^ ]+ ")
  set(before_z "${before_y}[^ ]+ ")
  if(sign STREQUAL "+")
    set(range 0.999 1)
  else()
    set(range -1 -0.999)
  endif()
  set(${var} ${${var}} NUMBER STDOUT "${before_${axis}}${number}" ${range}
    NUMBER STDOUT "plane ${index}: normal [^,]*, d ${number} m" ${lo} ${hi} PARENT_SCOPE)
endfunction()

# Ground truth of the office scene (data/scenes/office.json) in the scanner's frame: the scanner stands at
# (-1.5, 0.5, 1.4), yaw 0, in a room x [-4, 4], y [-3, 3], z [0, 3]. So the walls lie at y = -3.5 and y = 2.5, the
# floor at z = -1.4, the ceiling at z = 1.6, the front wall at x = 5.5 (the window recess at 5.65, the door's at
# y = 2.6), the front of cupboard2 at y = 1.9. Both the sample and `roomscan simulate` scan this room.

string(REPLACE "." "[.]" VERSION_REGEX ${PROJECT_VERSION})
roomscan_success(cli_help MATCHES STDOUT "^roomscan: .*Usage: roomscan \\[OPTIONS\\] SUBCOMMAND"
  COUNT STDOUT "  (info|render|eval|extract|simulate|replay|record|grab|smooth) +[A-Z]" 9 9 RUN ${RS} --help)
roomscan_success(cli_version MATCHES STDOUT "^roomscan ${VERSION_REGEX}\n$" RUN ${RS} --version)
# The sample: 48 lines of 361 beams of the office with 1 cm range noise; its bounds are the room's (+- the noise).
roomscan_success(cli_info_sample MATCHES STDOUT "points +17328 \\(361 x 48, organized\\)"
  MATCHES STDOUT "fields +x:f32 y:f32 z:f32 .*range:f32 tilt:f32 beam:u16 .*line:u32\n"
  MATCHES STDOUT "invalid +0 NaN/inf, 0 at \\(0,0,0\\)"
  NUMBER STDOUT " y \\[(-?[0-9.]+), [-0-9.]+\\]" -3.55 -3.5 NUMBER STDOUT " y \\[[^,]+, (-?[0-9.]+)\\]" 2.6 2.65
  NUMBER STDOUT " z \\[(-?[0-9.]+), [-0-9.]+\\]" -1.45 -1.4 NUMBER STDOUT " z \\[[^,]+, (-?[0-9.]+)\\]" 1.6 1.65
  RUN ${RS} info ${SAMPLE})

# Coordinates stored as float64, int16 or float16 (ASCII PCDs written at configure time): the numbers are read, not
# zeros; a type PCL cannot read is refused naming the field.
set(TYPES_DIR ${CMAKE_CURRENT_BINARY_DIR}/types)
foreach(type "F 8" "I 2" "F 2")
  string(REPLACE " " "" tag "${type}")
  string(REPLACE " " ";" parts "${type}")
  list(GET parts 1 size)
  list(GET parts 0 letter)
  file(WRITE ${TYPES_DIR}/xyz_${tag}.pcd "VERSION 0.7\nFIELDS x y z\nSIZE ${size} ${size} ${size}\nTYPE ${letter} ${letter} ${letter}\n"
    "COUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n-7 8 9\n")
endforeach()
roomscan_success(cli_info_float64 MATCHES STDOUT "x .-7.000, 4.000.  y .2.000, 8.000.  z .3.000, 9.000." RUN ${RS} info
  ${TYPES_DIR}/xyz_F8.pcd)
roomscan_success(cli_info_int16 MATCHES STDOUT "x .-7.000, 4.000.  y .2.000, 8.000.  z .3.000, 9.000." RUN ${RS} info
  ${TYPES_DIR}/xyz_I2.pcd)
roomscan_expect_failure(cli_info_float16 1 "field 'x' has a type that is not a number PCL reads" info
  ${TYPES_DIR}/xyz_F2.pcd)

# ASCII rows that are no numbers, short rows, and more or fewer rows than the header declares: an error naming the
# line, never zeros.
set(ASCII_HEAD "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n")
file(WRITE ${TYPES_DIR}/not_a_number.pcd "${ASCII_HEAD}1 2 3\n4 abc 6\n7 8 9\n")
file(WRITE ${TYPES_DIR}/short_row.pcd "${ASCII_HEAD}1 2 3\n4 5\n7 8 9\n")
file(WRITE ${TYPES_DIR}/extra_row.pcd "${ASCII_HEAD}1 2 3\n4 5 6\n7 8 9\n1 1 1\n")
file(WRITE ${TYPES_DIR}/missing_row.pcd "${ASCII_HEAD}1 2 3\n4 5 6\n")
roomscan_expect_failure(cli_ascii_not_a_number 1 "line 11: 'abc' is not a number" info ${TYPES_DIR}/not_a_number.pcd)
roomscan_expect_failure(cli_ascii_short_row 1 "line 11: 2 values, the header declares 3 per point" extract
  ${TYPES_DIR}/short_row.pcd -o ${TYPES_DIR}/short_row_out.pcd)
roomscan_expect_failure(cli_ascii_extra_row 1 "line 13: more data rows than the 3 points" info
  ${TYPES_DIR}/extra_row.pcd)
roomscan_expect_failure(cli_ascii_missing_row 1 "truncated: 2 data rows of the 3 points" info
  ${TYPES_DIR}/missing_row.pcd)

# A recording that holds data but no sweep (no LMS telegram in it): exit 1 saying what was missing, no output left.
string(REPEAT "not an LMS stream " 300 NOT_LMS)
file(WRITE ${TYPES_DIR}/garbage_serial.bin "${NOT_LMS}")
file(WRITE ${TYPES_DIR}/garbage_can.log "(1.000000) can0 123#00\n")
roomscan_expect_failure(cli_replay_garbage 1 "no sweep: no LMS telegram was decoded .serial: 5400 bytes, 0 telegrams"
  replay --serial ${TYPES_DIR}/garbage_serial.bin --can ${TYPES_DIR}/garbage_can.log -o ${TYPES_DIR}/garbage_out)

roomscan_expect_failure(cli_no_subcommand 2 "subcommand")
roomscan_expect_failure(cli_unknown_option 2 "--bogus" info --bogus ${SAMPLE})
roomscan_expect_failure(cli_missing_file 1 "no such file" info /nonexistent.pcd)
roomscan_expect_failure(cli_not_a_pcd 1 "README.md. is not a PCD, PLY or text point cloud" info ${PROJECT_SOURCE_DIR}/README.md)

# roomscan eval: label files for the 17328-point sample (361 x 48), written at configure time.
set(EVAL_DIR ${CMAKE_CURRENT_BINARY_DIR}/eval)
string(REPEAT "0\n" 8664 EVAL_HALF0)
string(REPEAT "1\n" 8664 EVAL_HALF1)
file(WRITE ${EVAL_DIR}/gt_two.txt "${EVAL_HALF0}${EVAL_HALF1}")
file(WRITE ${EVAL_DIR}/pred_one.txt "${EVAL_HALF0}${EVAL_HALF0}")
file(WRITE ${EVAL_DIR}/three.txt "0\n0\n1\n")
file(WRITE ${EVAL_DIR}/not_int.txt "0\nwall\n")
roomscan_success(cli_eval_perfect NUMBER STDOUT "ground-truth regions +([0-9]+)" 2 2
  NUMBER STDOUT "detected regions +([0-9]+)" 2 2 NUMBER STDOUT "correct +([0-9]+)" 2 2
  NUMBER STDOUT "over-segmented +([0-9]+)" 0 0 NUMBER STDOUT "under-segmented +([0-9]+)" 0 0
  NUMBER STDOUT "missed +([0-9]+)" 0 0 NUMBER STDOUT "noise +([0-9]+)" 0 0
  MATCHES STDOUT "precision 1[.]0000  recall 1[.]0000  F1 1[.]0000\n" MATCHES STDOUT "mean angle +0[.]000 deg over 2 "
  RUN ${RS} eval ${SAMPLE} --labels ${EVAL_DIR}/gt_two.txt --gt ${EVAL_DIR}/gt_two.txt)
# One region covering both halves of the ground truth: under-segmented once, nothing else.
roomscan_success(cli_eval_under_json JSON_NUMBER STDOUT counts.under_segmented 1 1 JSON_NUMBER STDOUT counts.correct 0 0
  JSON_NUMBER STDOUT counts.over_segmented 0 0 JSON_NUMBER STDOUT counts.missed 0 0 JSON_NUMBER STDOUT counts.noise 0 0
  JSON_LENGTH STDOUT under_segmented 1 1 JSON_NUMBER STDOUT under_segmented.0.detected 0 0
  JSON_LENGTH STDOUT under_segmented.0.ground_truth 2 2 JSON_NUMBER STDOUT under_segmented.0.ground_truth.0 0 0
  JSON_NUMBER STDOUT under_segmented.0.ground_truth.1 1 1
  JSON_NUMBER STDOUT f1 0 0 JSON_NUMBER STDOUT tolerance 0.9 0.9 JSON_NUMBER STDOUT ground_truth_regions 2 2
  JSON_NUMBER STDOUT detected_regions 1 1
  RUN ${RS} eval ${SAMPLE} --labels ${EVAL_DIR}/pred_one.txt --gt ${EVAL_DIR}/gt_two.txt --tolerance 0.9 --json)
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
roomscan_success(cli_extract_params_doc MATCHES STDOUT
  "^[|] parameter [|].*\n[|] `inlier_distance` [|] `--inlier-distance` [|] 0.05 [|] m [|] > 0 [|].*[|] `threads` [|]"
  COUNT STDOUT "\n[|] `[a-z_]+` [|] `--" 26 26 RUN ${RS} extract --params-doc)
roomscan_success(cli_extract_help_defaults MATCHES STDOUT
  "--min-points INT=10 .*--score TEXT=msac .*--refine,--no-refine.*--max-merge-gap FLOAT=3 .*--no-narrow-fit"
  RUN ${RS} extract --help)
roomscan_expect_failure(cli_extract_bad_score 2 "--score: .*'ransac' is unknown \\(valid: distance_sum, msac\\)" extract
  ${SAMPLE} --score ransac)
roomscan_expect_failure(cli_extract_bad_see_through 2 "Params::see_through_ratio = 0 is invalid: must lie in \\(0, 1."
  extract ${SAMPLE} --see-through-ratio 0)
# Quiet, and every switch lands in the parameters of the planes JSON.
set(EXTRACT_DIR ${CMAKE_CURRENT_BINARY_DIR}/extract)
file(MAKE_DIRECTORY ${EXTRACT_DIR})
set(SWITCHES_JSON ${EXTRACT_DIR}/switches.json)
roomscan_success(cli_extract_switches LINES STDOUT 0 WRITES ${SWITCHES_JSON}
  JSON_MATCHES ${SWITCHES_JSON} parameters.refine "^OFF$"
  JSON_MATCHES ${SWITCHES_JSON} parameters.visibility_merge "^OFF$"
  JSON_MATCHES ${SWITCHES_JSON} parameters.fit_narrow_cells "^OFF$"
  JSON_MATCHES ${SWITCHES_JSON} parameters.score "^distance_sum$"
  JSON_MATCHES ${SWITCHES_JSON} parameters.outline "^hull$"
  JSON_NUMBER ${SWITCHES_JSON} parameters.max_merge_gap 1 1 JSON_LENGTH ${SWITCHES_JSON} parameters 26 26
  RUN ${RS} extract ${SAMPLE} -q --no-refine --no-visibility-merge --no-narrow-fit --score distance_sum
  --outline hull --max-merge-gap 1 --planes ${SWITCHES_JSON})
# The sample's planes: 9 today (allowed 8 to 10); the five largest are the room's walls, cupboard front, floor and
# ceiling, in this order (largest first); one label per point, as many 0 labels as plane 0 has points (3675 today).
set(SAMPLE_PLANES ${EXTRACT_DIR}/sample_planes.json)
set(SAMPLE_LABELS ${EXTRACT_DIR}/sample_labels.txt)
set(SAMPLE_CLOUD ${EXTRACT_DIR}/sample_labelled.pcd)
set(SAMPLE_TRUTH "")
plane_is(SAMPLE_TRUTH ${SAMPLE_PLANES} 0 y + -3.51 -3.49)
plane_is(SAMPLE_TRUTH ${SAMPLE_PLANES} 1 y - -1.91 -1.89)
plane_is(SAMPLE_TRUTH ${SAMPLE_PLANES} 2 y - -2.51 -2.49)
plane_is(SAMPLE_TRUTH ${SAMPLE_PLANES} 3 z + -1.41 -1.39)
plane_is(SAMPLE_TRUTH ${SAMPLE_PLANES} 4 z - -1.61 -1.59)
roomscan_success(cli_extract_sample NUMBER STDOUT "([0-9]+) planes from 17328 points" 8 10
  WRITES ${SAMPLE_PLANES} WRITES ${SAMPLE_LABELS} WRITES ${SAMPLE_CLOUD} JSON_LENGTH ${SAMPLE_PLANES} planes 8 10
  JSON_NUMBER ${SAMPLE_PLANES} points 17328 17328 JSON_NUMBER ${SAMPLE_PLANES} planes.0.points 3600 3750 ${SAMPLE_TRUTH}
  LINES ${SAMPLE_LABELS} 17328 COUNT ${SAMPLE_LABELS} "0\n" 3600 3750
  RUN ${RS} extract ${SAMPLE} --planes ${SAMPLE_PLANES} --labels ${SAMPLE_LABELS} -o ${SAMPLE_CLOUD})
set_tests_properties(cli_extract_sample PROPERTIES FIXTURES_SETUP extract_sample)
roomscan_success(cli_extract_sample_cloud MATCHES STDOUT "points +17328 \\(361 x 48, organized\\)"
  MATCHES STDOUT "fields +x:f32 y:f32 z:f32 .* label:u32 rgb:f32\n" RUN ${RS} info ${SAMPLE_CLOUD})
set_tests_properties(cli_extract_sample_cloud PROPERTIES FIXTURES_REQUIRED extract_sample)

# roomscan smooth: parameters are checked before any file is read (exit 2), data and file errors exit 1.
set(SMOOTH_DIR ${CMAKE_CURRENT_BINARY_DIR}/smooth)
file(MAKE_DIRECTORY ${SMOOTH_DIR})
roomscan_expect_failure(cli_smooth_missing_file 1 "no such file" smooth /nonexistent.pcd -o ${SMOOTH_DIR}/missing.pcd)
roomscan_expect_failure(cli_smooth_even_window 2 "window_size = 4" smooth /nonexistent.pcd -o ${SMOOTH_DIR}/even.pcd
  --window 4)
roomscan_expect_failure(cli_smooth_negative_jump 2 "max_range_jump" smooth /nonexistent.pcd -o ${SMOOTH_DIR}/jump.pcd
  --max-jump -0.1)
roomscan_expect_failure(cli_smooth_needs_output 2 "output" smooth /nonexistent.pcd)
roomscan_expect_failure(cli_smooth_not_a_pcd 1 "README.md. is not a PCD, PLY or text point cloud" smooth ${PROJECT_SOURCE_DIR}/README.md
  -o ${SMOOTH_DIR}/not_a_pcd.pcd)
if(EXISTS ${ROOMSCAN_SHARED_DATA_DIR}/pcl_rooms/room_scan1.pcd)
  roomscan_expect_failure(cli_smooth_unorganized 1 "not organized" smooth
    ${ROOMSCAN_SHARED_DATA_DIR}/pcl_rooms/room_scan1.pcd -o ${SMOOTH_DIR}/unorganized.pcd)
endif()
if(EXISTS ${ROOMSCAN_SHARED_DATA_DIR}/dlut/A601.pcd)
  set(SMOOTH_A601 ${SMOOTH_DIR}/smooth_A601.pcd)
  roomscan_success(cli_smooth_dlut LINES STDOUT 0 WRITES ${SMOOTH_A601}
    RUN ${RS} smooth ${ROOMSCAN_SHARED_DATA_DIR}/dlut/A601.pcd -o ${SMOOTH_A601} --window 7 --max-jump inf)
  set_tests_properties(cli_smooth_dlut PROPERTIES FIXTURES_SETUP smooth_dlut)
  # Same grid and invalid returns as the input; a 7-beam average pulls in the farthest point (x 8.368 m in A601).
  roomscan_success(cli_smooth_dlut_info MATCHES STDOUT "points +51984 \\(361 x 144, organized\\)"
    MATCHES STDOUT "0 NaN/inf, 1805 at \\(0,0,0\\)" NUMBER STDOUT " x \\[[^,]+, ([0-9.]+)\\]" 8.15 8.21
    RUN ${RS} info ${SMOOTH_A601})
  set_tests_properties(cli_smooth_dlut_info PROPERTIES FIXTURES_REQUIRED smooth_dlut)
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
  roomscan_success(cli_render_sample LINES STDOUT 0 WRITES ${RENDER_DIR}/sample.png PNG ${RENDER_DIR}/sample.png 320 240
    RUN ${RS} render ${SAMPLE} -o ${RENDER_DIR}/sample.png --size 320x240)
  roomscan_success(cli_render_planes_top LINES STDOUT 0 WRITES ${RENDER_DIR}/sample_planes.png
    PNG ${RENDER_DIR}/sample_planes.png 320 240 RUN ${RS} render ${SAMPLE} --planes ${RENDER_DIR}/floor.json
    -o ${RENDER_DIR}/sample_planes.png --view top --size 320x240)
  roomscan_success(cli_render_two_inputs_quiet LINES STDOUT 0 WRITES ${RENDER_DIR}/batch
    PNG ${RENDER_DIR}/batch/office_sweep_small.png 160 120 PNG ${RENDER_DIR}/batch/second_room.png 160 120
    RUN ${RS} render ${SAMPLE} ${RENDER_DIR}/second_room.pcd --out-dir ${RENDER_DIR}/batch --size 160x120)
  roomscan_expect_failure(cli_render_same_stem 2 "is given twice" render ${SAMPLE} ${SAMPLE}
    --out-dir ${RENDER_DIR}/same_stem)
  roomscan_expect_failure(cli_render_bad_view 2 "--view" render ${SAMPLE} -o ${RENDER_DIR}/bad_view.png --view diagonal)
  roomscan_expect_failure(cli_render_bad_size 2 "--size '12'" render ${SAMPLE} -o ${RENDER_DIR}/bad_size.png --size 12)
  roomscan_expect_failure(cli_render_small_size 2 "roomscan::RenderOptions::width = 8" render ${SAMPLE}
    -o ${RENDER_DIR}/small_size.png --size 8x100)
  roomscan_expect_failure(cli_render_no_output 2 "no output" render ${SAMPLE})
  roomscan_expect_failure(cli_render_several_with_o 2 "use --out-dir" render ${SAMPLE} ${SAMPLE}
    -o ${RENDER_DIR}/several.png)
  roomscan_expect_failure(cli_render_missing_file 1 "no such file" render /nonexistent.pcd -o ${RENDER_DIR}/missing.png)
  roomscan_expect_failure(cli_render_no_intensity 1 "no intensity field" render ${SAMPLE}
    -o ${RENDER_DIR}/no_intensity.png --color intensity)
  roomscan_expect_failure(cli_render_label_count 1 "has 3 labels but .* has 17328 points" render ${SAMPLE}
    --labels ${RENDER_DIR}/three_labels.txt -o ${RENDER_DIR}/label_count.png)
  roomscan_check(cli_render_no_display EXIT 1 MATCHES STDERR "DISPLAY is not set.*xvfb-run -a" LINES STDERR 1
    ABSENT ${RENDER_DIR}/no_display.png
    RUN ${CMAKE_COMMAND} -E env --unset=DISPLAY ${RS} render ${SAMPLE} -o ${RENDER_DIR}/no_display.png)
endif()

# roomscan simulate --record / roomscan replay: a recorded noise-free office sweep assembled again. The lead-in and
# the sweep take 310 LMS telegrams of 734 bytes and 315 CAN frames (one per log line) today.
set(RECORD_DIR ${CMAKE_CURRENT_BINARY_DIR}/record)
roomscan_success(cli_simulate_record
  MATCHES STDOUT "sweep 0: 361 x 296 beams, 106856 valid points, 15 significant ground-truth planes\n"
  MATCHES STDOUT "recorded 310 telegrams \\(227540 bytes\\) and 315 CAN frames"
  WRITES ${RECORD_DIR} SIZE ${RECORD_DIR}/serial.bin 227540 LINES ${RECORD_DIR}/can.log 315
  RUN ${RS} simulate --noise 0 --record ${RECORD_DIR})
set_tests_properties(cli_simulate_record PROPERTIES FIXTURES_SETUP roomscan_recording)
roomscan_success(cli_replay_recording JSON_NUMBER STDOUT serial.telegrams 310 310
  JSON_NUMBER STDOUT serial.crc_errors 0 0 JSON_NUMBER STDOUT serial.bytes_skipped 0 0
  JSON_NUMBER STDOUT can_frames 315 315 JSON_NUMBER STDOUT rows_missing 0 0
  JSON_NUMBER STDOUT telegrams.used 310 310 JSON_NUMBER STDOUT sweeps 1 1 JSON_NUMBER STDOUT sweeps_partial_dropped 2 2
  WRITES ${RECORD_DIR}/sweeps/sweep_0000.pcd ABSENT ${RECORD_DIR}/sweeps/sweep_0001.pcd
  RUN ${RS} replay --serial ${RECORD_DIR}/serial.bin --can ${RECORD_DIR}/can.log -o ${RECORD_DIR}/sweeps)
set_tests_properties(cli_replay_recording PROPERTIES FIXTURES_REQUIRED roomscan_recording FIXTURES_SETUP replayed_sweep)
# Noise-free: the replayed sweep's bounds are the room's, to the millimetre.
roomscan_success(cli_replay_recording_info MATCHES STDOUT "points +106856 \\(361 x 296, organized\\)"
  MATCHES STDOUT "bounds +x \\[0[.]000, 5[.]650\\]  y \\[-3[.]500, 2[.]600\\]  z \\[-1[.]400, 1[.]600\\] m"
  RUN ${RS} info ${RECORD_DIR}/sweeps/sweep_0000.pcd)
set_tests_properties(cli_replay_recording_info PROPERTIES FIXTURES_REQUIRED replayed_sweep)
# With --keep-partial the lead-in (11 lines) and the tail (3 lines) are written around the full sweep.
roomscan_success(cli_replay_keep_partial JSON_NUMBER STDOUT sweeps 3 3 JSON_NUMBER STDOUT sweeps_partial_dropped 0 0
  WRITES ${RECORD_DIR}/partial/sweep_0000.pcd WRITES ${RECORD_DIR}/partial/sweep_0001.pcd
  WRITES ${RECORD_DIR}/partial/sweep_0002.pcd ABSENT ${RECORD_DIR}/partial/sweep_0003.pcd
  RUN ${RS} replay --serial ${RECORD_DIR}/serial.bin --can ${RECORD_DIR}/can.log -o ${RECORD_DIR}/partial
  --keep-partial)
set_tests_properties(cli_replay_keep_partial PROPERTIES FIXTURES_REQUIRED roomscan_recording)
roomscan_expect_failure(cli_replay_missing_file 1 "serial.bin" replay --serial /nonexistent/serial.bin
  --can /nonexistent/can.log -o ${RECORD_DIR}/none)
roomscan_expect_failure(cli_simulate_record_other_scanner 2 "LMS200 device streams only" simulate --scanner s300
  --record ${RECORD_DIR}/s300)
roomscan_expect_failure(cli_replay_bad_mirror_offset 2 "mirror_offset = 5" replay --serial ${RECORD_DIR}/serial.bin
  --can ${RECORD_DIR}/can.log -o ${RECORD_DIR}/bad_mirror_offset --mirror-offset 5)
set_tests_properties(cli_replay_bad_mirror_offset PROPERTIES FIXTURES_REQUIRED roomscan_recording)

# roomscan simulate with ground truth: one sweep of 361 x 296 points, one ground-truth label per point, 52 planes in
# the scene's ground truth (15 significant, as simulate prints), the third of them exactly the wall y = -3.5.
set(SIM_DIR ${CMAKE_CURRENT_BINARY_DIR}/simulate)
file(MAKE_DIRECTORY ${SIM_DIR})
roomscan_success(cli_simulate_ground_truth LINES STDOUT 0 WRITES ${SIM_DIR}/sweep.pcd WRITES ${SIM_DIR}/labels.txt
  WRITES ${SIM_DIR}/planes.json LINES ${SIM_DIR}/labels.txt 106856
  JSON_LENGTH ${SIM_DIR}/planes.json planes 52 52 COUNT ${SIM_DIR}/planes.json "\"significant\": true" 15 15
  JSON_MATCHES ${SIM_DIR}/planes.json planes.2.name "^room/wall-y$"
  JSON_NUMBER ${SIM_DIR}/planes.json planes.2.normal.1 1 1 JSON_NUMBER ${SIM_DIR}/planes.json planes.2.d -3.5 -3.5
  RUN ${RS} simulate -q -o ${SIM_DIR}/sweep.pcd --gt-labels ${SIM_DIR}/labels.txt --gt-planes ${SIM_DIR}/planes.json)
set_tests_properties(cli_simulate_ground_truth PROPERTIES FIXTURES_SETUP simulated_sweep)
roomscan_success(cli_simulate_sweep_info MATCHES STDOUT "points +106856 \\(361 x 296, organized\\)"
  MATCHES STDOUT "invalid +0 NaN/inf, 0 at \\(0,0,0\\)" RUN ${RS} info ${SIM_DIR}/sweep.pcd)
set_tests_properties(cli_simulate_sweep_info PROPERTIES FIXTURES_REQUIRED simulated_sweep)

# The numbered examples run on the sample sweep and on a fresh recording of the simulator (1 cm noise).
set(EX_DIR ${CMAKE_CURRENT_BINARY_DIR}/examples)
file(MAKE_DIRECTORY ${EX_DIR})
roomscan_success(examples_make_recording LINES STDOUT 0 WRITES ${EX_DIR}/sweep.pcd WRITES ${EX_DIR}/recording
  SIZE ${EX_DIR}/recording/serial.bin 227540 LINES ${EX_DIR}/recording/can.log 315
  RUN ${RS} simulate --scene office --sweeps 1 -o ${EX_DIR}/sweep.pcd --record ${EX_DIR}/recording -q)
set_tests_properties(examples_make_recording PROPERTIES FIXTURES_SETUP example_data)
# Example 1 prints PCL coefficients, a x + b y + c z + d = 0, so d is minus the offset: the wall y = -3.5 has d 3.5.
roomscan_success(example_01_extract_planes COUNT STDOUT "plane [0-9]+: " 8 10
  NUMBER STDOUT "plane 0: [^ ]+ x [+] (-?[0-9.]+) y" 0.999 1
  NUMBER STDOUT "plane 0: [^=]* z [+] (-?[0-9.]+) = 0" 3.49 3.51
  NUMBER STDOUT "plane 0: [^,]*, ([0-9]+) points" 3600 3750
  NUMBER STDOUT "plane 3: [^ ]+ x [+] [^ ]+ y [+] (-?[0-9.]+) z" 0.999 1
  NUMBER STDOUT "plane 3: [^=]* z [+] (-?[0-9.]+) = 0" 1.39 1.41
  RUN $<TARGET_FILE:example_01_extract_planes> ${SAMPLE})
# Examples 2 and 3 smooth the simulated sweep (5 beams) and extract 16 planes today (allowed 14 to 18); the
# largest is the wall y = -3.5 with 26788 points; smoothing halves its rms (1 cm noise: 5.0 mm today).
set(SWEEP_TRUTH "")
example_plane_is(SWEEP_TRUTH 0 y + -3.51 -3.49)
example_plane_is(SWEEP_TRUTH 2 y - -2.51 -2.49)
example_plane_is(SWEEP_TRUTH 3 z - -1.61 -1.59)
example_plane_is(SWEEP_TRUTH 4 z + -1.41 -1.39)
example_plane_is(SWEEP_TRUTH 5 x - -5.51 -5.49)
roomscan_success(example_02_smooth_then_extract COUNT STDOUT "plane [0-9]+: " 14 18 ${SWEEP_TRUTH}
  NUMBER STDOUT "plane 0: [^,]*, [^,]*, ([0-9]+) points" 26000 27500
  NUMBER STDOUT "plane 0: [^\n]*, rms ([0-9.]+) mm" 4 6
  RUN $<TARGET_FILE:example_02_smooth_then_extract> ${EX_DIR}/sweep.pcd)
roomscan_success(example_03_grabber_pipeline MATCHES STDOUT "^sweep 0: 361 x 296, [0-9]+ planes\n"
  COUNT STDOUT "sweep [0-9]+: " 1 1 NUMBER STDOUT "sweep 0: 361 x 296, ([0-9]+) planes" 14 18
  COUNT STDOUT "plane [0-9]+: " 14 18 ${SWEEP_TRUTH} RUN $<TARGET_FILE:example_03_grabber_pipeline> ${EX_DIR}/recording)
set_tests_properties(example_02_smooth_then_extract example_03_grabber_pipeline PROPERTIES
  FIXTURES_REQUIRED example_data)
if(TARGET example_04_render)
  roomscan_success(example_04_render NUMBER STDOUT "^([0-9]+) planes -> [^\n]*example[.]png\n$" 8 10
    WRITES ${EX_DIR}/example.png PNG ${EX_DIR}/example.png 800 600
    RUN $<TARGET_FILE:example_04_render> ${SAMPLE} ${EX_DIR}/example.png)
endif()

# roomscan grab / replay with --smooth --extract on a fresh two-sweep recording; record and grab on devices that
# are not there (no SocketCAN here; a pty master stands in for a serial device that opens) fail in one line and
# leave no files. rsnocan0 fails with or without SocketCAN in the kernel.
set(GRAB_DIR ${CMAKE_CURRENT_BINARY_DIR}/grab)
roomscan_success(cli_grab_make_recording LINES STDOUT 0 WRITES ${GRAB_DIR}/recording
  SIZE ${GRAB_DIR}/recording/serial.bin 444804
  LINES ${GRAB_DIR}/recording/can.log 613 RUN ${RS} simulate --record ${GRAB_DIR}/recording --sweeps 2 -q)
set_tests_properties(cli_grab_make_recording PROPERTIES FIXTURES_SETUP grab_recording)
roomscan_success(cli_grab_recording_extract JSON_NUMBER STDOUT sweeps 2 2 JSON_LENGTH STDOUT planes_per_sweep 2 2
  JSON_NUMBER STDOUT planes_per_sweep.0 14 18 JSON_NUMBER STDOUT planes_per_sweep.1 14 18
  JSON_NUMBER STDOUT serial.crc_errors 0 0 JSON_NUMBER STDOUT rows_missing 0 0
  WRITES ${GRAB_DIR}/out/sweep_0000.pcd WRITES ${GRAB_DIR}/out/sweep_0001.pcd
  WRITES ${GRAB_DIR}/out/sweep_0000_planes.json WRITES ${GRAB_DIR}/out/sweep_0001_planes.json
  ABSENT ${GRAB_DIR}/out/sweep_0002.pcd
  RUN ${RS} grab --recording ${GRAB_DIR}/recording -o ${GRAB_DIR}/out --extract)
set_tests_properties(cli_grab_recording_extract PROPERTIES FIXTURES_REQUIRED grab_recording FIXTURES_SETUP grab_out)
roomscan_success(cli_grab_sweep_files
  COUNT STDOUT "points +106856 \\(361 x 296, organized\\)\n +fields [^\n]*label:u32" 2 2
  MATCHES STDOUT "sweep_0000.pcd\n.*sweep_0001.pcd\n"
  RUN ${RS} info ${GRAB_DIR}/out/sweep_0000.pcd ${GRAB_DIR}/out/sweep_0001.pcd)
set_tests_properties(cli_grab_sweep_files PROPERTIES FIXTURES_REQUIRED grab_out)
set(GRAB_TRUTH "")
foreach(sweep 0000 0001)
  set(planes ${GRAB_DIR}/out/sweep_${sweep}_planes.json)
  list(APPEND GRAB_TRUTH JSON_MATCHES ${planes} input "sweep_${sweep}[.]pcd$" JSON_NUMBER ${planes} points 106856 106856
    JSON_LENGTH ${planes} planes 14 18)
  plane_is(GRAB_TRUTH ${planes} 0 y + -3.51 -3.49)
endforeach()
roomscan_success(cli_grab_planes_json ${GRAB_TRUTH}
  RUN ${CMAKE_COMMAND} -E cat ${GRAB_DIR}/out/sweep_0000_planes.json ${GRAB_DIR}/out/sweep_0001_planes.json)
set_tests_properties(cli_grab_planes_json PROPERTIES FIXTURES_REQUIRED grab_out)
roomscan_success(cli_grab_recording_one_sweep_smooth JSON_NUMBER STDOUT sweeps 1 1
  WRITES ${GRAB_DIR}/one/sweep_0000.pcd ABSENT ${GRAB_DIR}/one/sweep_0001.pcd
  ABSENT ${GRAB_DIR}/one/sweep_0000_planes.json
  RUN ${RS} grab --recording ${GRAB_DIR}/recording -o ${GRAB_DIR}/one --sweeps 1 --smooth)
set_tests_properties(cli_grab_recording_one_sweep_smooth PROPERTIES FIXTURES_REQUIRED grab_recording)
set(REPLAYED ${GRAB_DIR}/replayed)
roomscan_success(cli_replay_smooth_extract JSON_NUMBER STDOUT sweeps 2 2 JSON_LENGTH STDOUT planes_per_sweep 2 2
  JSON_NUMBER STDOUT planes_per_sweep.0 12 18 JSON_NUMBER STDOUT planes_per_sweep.1 12 18
  WRITES ${REPLAYED}/sweep_0000.pcd WRITES ${REPLAYED}/sweep_0001.pcd WRITES ${REPLAYED}/sweep_0000_planes.json
  WRITES ${REPLAYED}/sweep_0001_planes.json
  JSON_NUMBER ${REPLAYED}/sweep_0000_planes.json parameters.cell_size 0.2499 0.2501
  JSON_NUMBER ${REPLAYED}/sweep_0001_planes.json parameters.cell_size 0.2499 0.2501
  RUN ${RS} replay --serial ${GRAB_DIR}/recording/serial.bin --can ${GRAB_DIR}/recording/can.log -o ${REPLAYED}
  --smooth --extract --cell-size 0.25)
set_tests_properties(cli_replay_smooth_extract PROPERTIES FIXTURES_REQUIRED grab_recording)
roomscan_expect_failure(cli_grab_bad_window 2 "window_size = 4" grab --recording ${GRAB_DIR}/recording
  -o ${GRAB_DIR}/bad_window --smooth --window 4)
roomscan_expect_failure(cli_grab_needs_a_source 2 "--recording DIR" grab -o ${GRAB_DIR}/needs_a_source)
roomscan_expect_failure(cli_grab_recording_excludes_serial 2 "excludes" grab --recording ${GRAB_DIR}/recording
  --serial /dev/ttyUSB0 -o ${GRAB_DIR}/excludes_serial)
roomscan_expect_failure(cli_grab_missing_recording 1 "serial.bin" grab --recording /nonexistent
  -o ${GRAB_DIR}/missing_recording)
# These four also check that no output directory is left (formerly the separate cli_*_leaves_nothing tests).
foreach(cmd record grab)
  roomscan_expect_failure(cli_${cmd}_missing_serial 1 "SerialPort::open\\(/nonexistent/ttyUSB0\\)" ${cmd}
    --serial /nonexistent/ttyUSB0 --can can0 -o ${GRAB_DIR}/${cmd}_missing_serial)
  roomscan_expect_failure(cli_${cmd}_no_can 1 "SocketCanTransport\\(rsnocan0\\)" ${cmd} --serial /dev/ptmx
    --can rsnocan0 -o ${GRAB_DIR}/${cmd}_no_can)
endforeach()
roomscan_expect_failure(cli_record_bad_duration 2 "--duration must be >= 0" record --serial /dev/ptmx --can can0
  -o ${GRAB_DIR}/bad_duration --duration -1)
roomscan_expect_failure(cli_record_needs_can 2 "--can" record --serial /dev/ptmx -o ${GRAB_DIR}/needs_can)

# Far outliers (issue 18, item 1): a floor (60 x 60 points, 5 cm apart, at z = -1) and a wall (60 x 40, at x = 3.5),
# and the same with 1 point at 1e12 m, 5 at 1e30 m and one at -1e30 m on each axis. The outliers used to move the
# grid's frame away from every real point (0 planes, exit 0); now they are ignored, counted and reported.
set(FAR_DIR ${CMAKE_CURRENT_BINARY_DIR}/far)
function(metres_of_cm var cm) # cm (an integer, >= 0) as metres with two decimals
  math(EXPR whole "${cm} / 100")
  math(EXPR part "${cm} % 100")
  if(part LESS 10)
    set(part "0${part}")
  endif()
  set(${var} "${whole}.${part}" PARENT_SCOPE)
endfunction()
set(FAR_ROWS "")
foreach(i RANGE 0 59)
  math(EXPR cm "${i} * 5")
  metres_of_cm(u ${cm})
  foreach(j RANGE 0 59)
    math(EXPR cm "${j} * 5")
    metres_of_cm(v ${cm})
    string(APPEND FAR_ROWS "${u} ${v} -1\n")
    if(i LESS 40)
      string(APPEND FAR_ROWS "3.5 ${v} ${u}\n")
    endif()
  endforeach()
endforeach()
set(FAR_HEAD "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nHEIGHT 1\n")
file(WRITE ${FAR_DIR}/clean.pcd "${FAR_HEAD}WIDTH 6000\nPOINTS 6000\nDATA ascii\n${FAR_ROWS}")
file(WRITE ${FAR_DIR}/far.pcd "${FAR_HEAD}WIDTH 6009\nPOINTS 6009\nDATA ascii\n${FAR_ROWS}1e12 2 1\n1e30 0 -1e30\n"
  "1e30 1e30 -1e30\n1e30 2e30 -1e30\n1e30 3e30 -1e30\n1e30 4e30 -1e30\n-1e30 0 0\n0 -1e30 0\n0 0 -1e30\n")
set(FAR_PLANES JSON_LENGTH ${FAR_DIR}/PLANES.json planes 2 2 JSON_NUMBER ${FAR_DIR}/PLANES.json planes.0.points 3600 3600
  JSON_NUMBER ${FAR_DIR}/PLANES.json planes.1.points 2400 2400
  JSON_NUMBER ${FAR_DIR}/PLANES.json stats.finite_points 6000 6000)
string(REPLACE PLANES clean FAR_CLEAN "${FAR_PLANES}")
string(REPLACE PLANES far FAR_FAR "${FAR_PLANES}")
roomscan_success(cli_extract_no_far_outliers MATCHES STDOUT "clean.pcd: 2 planes from 6000 points" ${FAR_CLEAN}
  JSON_NUMBER ${FAR_DIR}/clean.json stats.out_of_range_points 0 0
  RUN ${RS} extract ${FAR_DIR}/clean.pcd --planes ${FAR_DIR}/clean.json)
roomscan_check(cli_extract_far_outliers EXIT 0 MATCHES STDOUT "far.pcd: 2 planes from 6000 points" ${FAR_FAR}
  JSON_NUMBER ${FAR_DIR}/far.json stats.out_of_range_points 9 9 LINES STDERR 1
  MATCHES STDERR "^roomscan: warning: '[^']*far.pcd': 9 points farther than 104845 m from the cloud's centre were ignored\n$"
  RUN ${RS} extract ${FAR_DIR}/far.pcd --planes ${FAR_DIR}/far.json)
roomscan_success(cli_extract_far_outliers_quiet LINES STDOUT 0 JSON_NUMBER ${FAR_DIR}/far_quiet.json planes.0.points
  3600 3600 RUN ${RS} extract ${FAR_DIR}/far.pcd -q --planes ${FAR_DIR}/far_quiet.json)

# PCDs hold exactly what their headers declare (issue 18, item 4): no "_" padding fields (Open3D's tensor reader
# and PCL's PLY writer fail on them), the fields packed, no bytes after the last point (PCL's writer padded the file
# by a page), the organized layout kept and the label as uint32. Sizes: the header, then 106856 points of 26 bytes
# (x y z range tilt: 4 each, beam 2, line 4), of 34 with label and rgb.
set(PACKED_DIR ${CMAKE_CURRENT_BINARY_DIR}/packed)
file(MAKE_DIRECTORY ${PACKED_DIR})
roomscan_success(cli_packed_simulate SIZE ${PACKED_DIR}/sim.pcd 2778474
  RUN ${RS} simulate -q --noise 0 -o ${PACKED_DIR}/sim.pcd)
set_tests_properties(cli_packed_simulate PROPERTIES FIXTURES_SETUP packed_sim)
roomscan_success(cli_packed_smooth SIZE ${PACKED_DIR}/smooth.pcd 2778474
  RUN ${RS} smooth ${PACKED_DIR}/sim.pcd -o ${PACKED_DIR}/smooth.pcd)
roomscan_success(cli_packed_extract SIZE ${PACKED_DIR}/labelled.pcd 3633344
  RUN ${RS} extract -q ${PACKED_DIR}/sim.pcd -o ${PACKED_DIR}/labelled.pcd)
set_tests_properties(cli_packed_smooth cli_packed_extract PROPERTIES FIXTURES_REQUIRED packed_sim)
set_tests_properties(cli_packed_extract PROPERTIES FIXTURES_SETUP packed_out)
roomscan_success(cli_packed_replay SIZE ${PACKED_DIR}/replayed/sweep_0000.pcd 3633344
  RUN ${RS} replay --serial ${RECORD_DIR}/serial.bin --can ${RECORD_DIR}/can.log -o ${PACKED_DIR}/replayed --extract --force)
set_tests_properties(cli_packed_replay PROPERTIES FIXTURES_REQUIRED roomscan_recording FIXTURES_SETUP packed_out)
roomscan_success(cli_packed_fields COUNT STDOUT "points +106856 \\(361 x 296, organized\\)\n +fields +x:f32 y:f32 z:f32 range:f32 tilt:f32 beam:u16 line:u32 label:u32 rgb:f32\n" 2 2
  NOT_MATCHES STDOUT " _:"
  RUN ${RS} info ${PACKED_DIR}/labelled.pcd ${PACKED_DIR}/replayed/sweep_0000.pcd)
set_tests_properties(cli_packed_fields PROPERTIES FIXTURES_REQUIRED packed_out)

# Input formats (issue 18, item 9): the simulated sweep as PLY (pcl::PLYWriter, binary and ascii) and as x y z text
# gives the same 16 planes as the PCD, the largest the wall y = -3.5 with the same 27105 points.
add_executable(convert_cloud convert_cloud.cpp)
target_link_libraries(convert_cloud PRIVATE roomscan::core ${PCL_LIBRARIES})
roomscan_set_warnings(convert_cloud)
set(FORMATS_DIR ${CMAKE_CURRENT_BINARY_DIR}/formats)
file(MAKE_DIRECTORY ${FORMATS_DIR})
foreach(kind ply-binary ply-ascii xyz)
  string(REPLACE "ply-" "" stem ${kind})
  set(ext ply)
  if(kind STREQUAL "xyz")
    set(ext xyz)
  endif()
  roomscan_success(cli_formats_write_${stem} WRITES ${FORMATS_DIR}/sweep_${stem}.${ext}
    RUN $<TARGET_FILE:convert_cloud> ${SIM_DIR}/sweep.pcd ${FORMATS_DIR}/sweep_${stem}.${ext} ${kind})
  set_tests_properties(cli_formats_write_${stem} PROPERTIES FIXTURES_REQUIRED simulated_sweep
    FIXTURES_SETUP sweep_formats)
endforeach()
set(FORMAT_INPUTS pcd ${SIM_DIR}/sweep.pcd binary ${FORMATS_DIR}/sweep_binary.ply ascii ${FORMATS_DIR}/sweep_ascii.ply
  xyz ${FORMATS_DIR}/sweep_xyz.xyz)
while(FORMAT_INPUTS)
  list(POP_FRONT FORMAT_INPUTS tag input)
  set(planes ${FORMATS_DIR}/planes_${tag}.json)
  set(truth JSON_LENGTH ${planes} planes 16 16 JSON_NUMBER ${planes} points 106856 106856
    JSON_NUMBER ${planes} planes.0.points 27105 27105)
  plane_is(truth ${planes} 0 y + -3.51 -3.49)
  roomscan_success(cli_formats_extract_${tag} ${truth} WRITES ${planes}
    RUN ${RS} extract ${input} -o ${FORMATS_DIR}/labelled_${tag}.pcd --planes ${planes})
  set_tests_properties(cli_formats_extract_${tag} PROPERTIES FIXTURES_REQUIRED "simulated_sweep;sweep_formats")
endwhile()
roomscan_success(cli_formats_info_ply MATCHES STDOUT "format +PLY\n +points +106856 \\(361 x 296, organized\\)\n"
  MATCHES STDOUT "fields +x:f32 y:f32 z:f32 range:f32 tilt:f32 beam:u16 line:u32\n"
  MATCHES STDOUT "invalid +0 NaN/inf" NUMBER STDOUT " y .(-?[0-9.]+), " -3.55 -3.5
  RUN ${RS} info ${FORMATS_DIR}/sweep_binary.ply)
roomscan_success(cli_formats_info_ply_header MATCHES STDOUT "points +106856 \\(106856 x 1, unorganized\\)"
  MATCHES STDOUT "bounds +not read \\(--header\\)" NOT_MATCHES STDOUT "invalid" RUN ${RS} info --header
  ${FORMATS_DIR}/sweep_ascii.ply)
roomscan_success(cli_formats_info_xyz MATCHES STDOUT "format +text\n +points +106856 \\(106856 x 1, unorganized\\)\n"
  MATCHES STDOUT "fields +x:f32 y:f32 z:f32\n" RUN ${RS} info ${FORMATS_DIR}/sweep_xyz.xyz)
roomscan_success(cli_formats_eval_xyz MATCHES STDOUT "F1 1[.]0000" RUN ${RS} eval ${FORMATS_DIR}/sweep_xyz.xyz
  --labels ${SIM_DIR}/labels.txt --gt ${SIM_DIR}/labels.txt)
set_tests_properties(cli_formats_info_ply cli_formats_info_ply_header cli_formats_info_xyz cli_formats_eval_xyz
  PROPERTIES FIXTURES_REQUIRED "simulated_sweep;sweep_formats")

# Bad input in the other formats: one line naming the problem, exit 1.
file(WRITE ${FORMATS_DIR}/bad_row.xyz "1 2 3\n4 five 6\n")
file(WRITE ${FORMATS_DIR}/bad_row.csv "x,y,z\n1,2,3\n4,,6\n")
file(WRITE ${FORMATS_DIR}/short.pts "3\n1 2 3 9\n4 5 6 9\n")
file(WRITE ${FORMATS_DIR}/truncated.ply "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
  "property float y\nproperty float z\nend_header\n0123456789")
file(WRITE ${FORMATS_DIR}/no_vertex.ply "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
  "end_header\n3 0 1 2\n")
string(ASCII 1 2 3 4 5 6 7 8 14 15 16 17 18 127 200 255 GARBAGE)
string(REPEAT "${GARBAGE}" 64 GARBAGE)
file(WRITE ${FORMATS_DIR}/garbage.pcd "${GARBAGE}")
roomscan_expect_failure(cli_formats_bad_row 1 "bad_row.xyz' line 2: 'five' is not a number" info
  ${FORMATS_DIR}/bad_row.xyz)
roomscan_expect_failure(cli_formats_empty_value 1 "bad_row.csv' line 3: an empty value between two ','" extract
  ${FORMATS_DIR}/bad_row.csv -o ${FORMATS_DIR}/bad_row_out.pcd)
roomscan_expect_failure(cli_formats_pts_count 1 "short.pts' has 2 rows, but its first line declares 3 points" info
  ${FORMATS_DIR}/short.pts)
roomscan_expect_failure(cli_formats_truncated_ply 1 "truncated.ply' is truncated: 10 of 36 data bytes" extract
  ${FORMATS_DIR}/truncated.ply -o ${FORMATS_DIR}/truncated_out.pcd)
roomscan_expect_failure(cli_formats_no_vertex 1 "no_vertex.ply' is not a PLY point cloud: it has no 'vertex' element"
  info ${FORMATS_DIR}/no_vertex.ply)
roomscan_expect_failure(cli_formats_garbage 1 "garbage.pcd' is not a PCD, PLY or text point cloud \\([ -~]*\\)\n$"
  info ${FORMATS_DIR}/garbage.pcd)
roomscan_expect_failure(cli_formats_directory 1 "cannot read '[^']*formats': is a directory" extract ${FORMATS_DIR}
  -o ${FORMATS_DIR}/directory_out.pcd)

# Resources (issue 18, item 10): sparse files (no disk used) of 4e9 points of 824 bytes, 3.3 TB: `info` prints their
# header at once, a read says what memory it needs instead of std::bad_alloc, eval checks the label counts first.
string(REPEAT " 8" 100 HUGE_PAD_SIZES)
string(REPEAT "property double p\n" 100 HUGE_PLY_PAD)
file(WRITE ${FORMATS_DIR}/huge_header.pcd "VERSION 0.7\nFIELDS x y z pad\nSIZE 8 8 8 8\nTYPE F F F F\nCOUNT 1 1 1 100\n"
  "WIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\nDATA binary\n")
file(WRITE ${FORMATS_DIR}/huge_header.ply "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
  "property double x\nproperty double y\nproperty double z\n${HUGE_PLY_PAD}end_header\n")
file(WRITE ${FORMATS_DIR}/three_labels.txt "0\n0\n1\n")
foreach(ext pcd ply)
  add_test(NAME cli_huge_make_${ext} COMMAND sh -c
    "cp ${FORMATS_DIR}/huge_header.${ext} ${FORMATS_DIR}/huge.${ext} && truncate -s 3400G ${FORMATS_DIR}/huge.${ext}")
  add_test(NAME cli_huge_remove_${ext} COMMAND ${CMAKE_COMMAND} -E rm -f ${FORMATS_DIR}/huge.${ext})
  set_tests_properties(cli_huge_make_${ext} PROPERTIES FIXTURES_SETUP huge_${ext})
  set_tests_properties(cli_huge_remove_${ext} PROPERTIES FIXTURES_CLEANUP huge_${ext})
  roomscan_success(cli_huge_info_${ext} MATCHES STDOUT "points +4000000000 \\(4000000000 x 1, unorganized\\)"
    MATCHES STDOUT "bounds +not read: 3296[.]0 GB of points \\(--full reads them\\)" RUN ${RS} info
    ${FORMATS_DIR}/huge.${ext})
  roomscan_expect_failure(cli_huge_full_${ext} 1 "huge[.]${ext}': needs 3296[.]0 GB, have [0-9.]+ GB" info --full
    ${FORMATS_DIR}/huge.${ext})
  roomscan_expect_failure(cli_huge_extract_${ext} 1 "huge[.]${ext}': needs 3296[.]0 GB, have" extract
    ${FORMATS_DIR}/huge.${ext} -o ${FORMATS_DIR}/huge_out_${ext}.pcd)
  roomscan_expect_failure(cli_huge_eval_${ext} 1 "three_labels.txt' has 3 labels but .* has 4000000000 points" eval
    ${FORMATS_DIR}/huge.${ext} --labels ${FORMATS_DIR}/three_labels.txt --gt ${FORMATS_DIR}/three_labels.txt)
  set_tests_properties(cli_huge_info_${ext} cli_huge_full_${ext} cli_huge_extract_${ext} cli_huge_eval_${ext}
    PROPERTIES FIXTURES_REQUIRED huge_${ext} TIMEOUT 20)
endforeach()

include(${CMAKE_CURRENT_SOURCE_DIR}/up.cmake)

include(${CMAKE_CURRENT_SOURCE_DIR}/outputs.cmake)

include(${CMAKE_CURRENT_SOURCE_DIR}/trajectory.cmake)

include(${CMAKE_CURRENT_SOURCE_DIR}/register.cmake)

include(${CMAKE_CURRENT_SOURCE_DIR}/map.cmake)

include(${CMAKE_CURRENT_SOURCE_DIR}/shapes.cmake)
