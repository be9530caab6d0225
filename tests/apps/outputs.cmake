# SPDX-License-Identifier: BSD-3-Clause
# Outputs, batches and command-line conventions (issue 18, items 5, 6, 11). Included from CMakeLists.txt.
set(OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/outputs)
file(MAKE_DIRECTORY ${OUT_DIR} ${OUT_DIR}/a ${OUT_DIR}/b)
configure_file(${SAMPLE} ${OUT_DIR}/input.pcd COPYONLY)
configure_file(${SAMPLE} ${OUT_DIR}/a/scan.pcd COPYONLY)
configure_file(${SAMPLE} ${OUT_DIR}/b/scan.pcd COPYONLY)
file(WRITE ${OUT_DIR}/garbage.pcd "this is no point cloud\n")
file(WRITE ${OUT_DIR}/target.json "")
file(CREATE_LINK target.json ${OUT_DIR}/link.json SYMBOLIC)
file(REMOVE ${OUT_DIR}/not_yet.png)
file(CREATE_LINK not_yet.png ${OUT_DIR}/dangling.png SYMBOLIC) # its target does not exist yet
file(SIZE ${SAMPLE} SAMPLE_SIZE)

# Item 5: a link is written through (the link stays), a device is written in place (/dev/full refuses the data and
# stays a device), an input is never an output unless --force, two outputs never name one file, every path is
# checked before the first is written, and '-' is standard output.
roomscan_success(cli_out_through_symlink SYMLINK ${OUT_DIR}/link.json JSON_LENGTH ${OUT_DIR}/target.json planes 1 99
  RUN ${RS} extract ${SAMPLE} --planes ${OUT_DIR}/link.json -q)
if(TARGET roomscan_render) # a link whose target is yet to be made: the picture is made there, the link stays
  roomscan_success(cli_render_through_dangling_symlink SYMLINK ${OUT_DIR}/dangling.png
    PNG ${OUT_DIR}/not_yet.png 320 240
    RUN ${RS} render ${SAMPLE} --size 320x240 -o ${OUT_DIR}/dangling.png -q)
  set_tests_properties(cli_render_through_dangling_symlink PROPERTIES LABELS render)
endif()
roomscan_check(cli_out_device_full EXIT 1 MATCHES STDERR "cannot write '/dev/full' \\(the device refused the data"
  LINES STDERR 1 RUN ${RS} extract ${SAMPLE} --planes /dev/full -q)
roomscan_expect_failure(cli_out_is_the_input 2 "the output '.*input.pcd' is the input .*give --force to replace it"
  extract ${OUT_DIR}/input.pcd --planes ${OUT_DIR}/input.pcd)
roomscan_check(cli_out_input_unchanged EXIT 2 SIZE ${OUT_DIR}/input.pcd ${SAMPLE_SIZE}
  RUN ${RS} extract ${OUT_DIR}/input.pcd -o ${OUT_DIR}/input.pcd)
roomscan_expect_failure(cli_out_named_twice 2 "name the same file: two outputs of this run would write it"
  extract ${SAMPLE} --planes ${OUT_DIR}/twice.json --labels ${OUT_DIR}/./twice.json)
roomscan_check(cli_out_checked_before_writing EXIT 1 MATCHES STDERR "the directory of '.*no_such_dir/l.txt'.* does not exist"
  LINES STDERR 1 ABSENT ${OUT_DIR}/first.json
  RUN ${RS} extract ${SAMPLE} --planes ${OUT_DIR}/first.json --labels ${OUT_DIR}/no_such_dir/l.txt)
roomscan_expect_failure(cli_out_directory 1 "'.*outputs/a' is a directory" extract ${SAMPLE} --planes ${OUT_DIR}/a)
roomscan_success(cli_out_stdout MATCHES STDOUT "^{\n \"input\"" MATCHES STDOUT "\"planes\": .\n"
  RUN ${RS} extract ${SAMPLE} --planes -)
roomscan_expect_failure(cli_out_stdout_twice 2 "only one output can go to standard output"
  extract ${SAMPLE} --planes - --labels -)

# Item 6: inputs of one name get their directories' names; a bad input is reported at the end and the others are
# written; exit 1.
roomscan_check(cli_batch_keeps_going EXIT 1
  MATCHES STDERR "garbage.pcd' is not a PCD, PLY or text point cloud"
  MATCHES STDERR "roomscan: 1 of 3 inputs failed: .*garbage.pcd\n$"
  WRITES ${OUT_DIR}/batch/a_scan.planes.json WRITES ${OUT_DIR}/batch/b_scan.planes.json
  WRITES ${OUT_DIR}/batch/a_scan.pcd WRITES ${OUT_DIR}/batch/b_scan.labels.txt
  ABSENT ${OUT_DIR}/batch/garbage.planes.json
  RUN ${RS} extract ${OUT_DIR}/a/scan.pcd ${OUT_DIR}/b/scan.pcd ${OUT_DIR}/garbage.pcd --out-dir ${OUT_DIR}/batch -q)
roomscan_expect_failure(cli_batch_same_input_twice 2 "is given twice"
  extract ${OUT_DIR}/a/scan.pcd ${OUT_DIR}/a/../a/scan.pcd --out-dir ${OUT_DIR}/batch_twice)
set_tests_properties(cli_batch_keeps_going PROPERTIES FIXTURES_SETUP batch_out)
if(TARGET roomscan_render)
  roomscan_check(cli_render_batch_planes_per_input EXIT 0
    PNG ${OUT_DIR}/shots/a_scan.png 320 240 PNG ${OUT_DIR}/shots/b_scan.png 320 240
    RUN ${RS} render ${OUT_DIR}/a/scan.pcd ${OUT_DIR}/b/scan.pcd --planes ${OUT_DIR}/batch --size 320x240
      --out-dir ${OUT_DIR}/shots)
  set_tests_properties(cli_render_batch_planes_per_input PROPERTIES FIXTURES_REQUIRED batch_out LABELS render)
endif()

# Item 11: an unknown command names the commands; a usage error points to the command's --help; -q and -v after the
# command; a directory as input says so.
roomscan_expect_failure(cli_unknown_command 2 "unknown command 'extrct' \\(commands: info, render, eval, extract, "
  extrct ${SAMPLE})
roomscan_expect_failure(cli_usage_points_to_help 2 "\\(see roomscan extract --help\\)\n$"
  extract ${SAMPLE} --cell-size -1)
roomscan_check(cli_quiet_and_verbose_after_the_command EXIT 0 MATCHES STDOUT "points"
  RUN ${RS} info ${SAMPLE} -q -v)
roomscan_expect_failure(cli_directory_as_input 1 "is a directory" extract ${OUT_DIR}/a)

# replay into a directory holding an earlier run's sweeps: refused, or with --force those are removed first.
set(REPLAY_ARGS replay --serial ${RECORD_DIR}/serial.bin --can ${RECORD_DIR}/can.log -o ${OUT_DIR}/replay)
roomscan_check(cli_replay_first_run EXIT 0 WRITES ${OUT_DIR}/replay/sweep_0000.pcd RUN ${RS} ${REPLAY_ARGS})
roomscan_check(cli_replay_used_dir_refused EXIT 2 LINES STDERR 1
  MATCHES STDERR "replay' already holds 1 sweep file.s. of an earlier run .sweep_0000.pcd, ..... give --force"
  SIZE ${OUT_DIR}/replay/sweep_0000.pcd 2778474 RUN ${RS} ${REPLAY_ARGS})
roomscan_check(cli_replay_used_dir_force EXIT 0 JSON_NUMBER STDOUT sweeps 1 1
  SIZE ${OUT_DIR}/replay/sweep_0000.pcd 2778474 RUN ${RS} ${REPLAY_ARGS} --force)
set_tests_properties(cli_replay_first_run PROPERTIES FIXTURES_REQUIRED roomscan_recording FIXTURES_SETUP replay_used)
set_tests_properties(cli_replay_used_dir_refused PROPERTIES FIXTURES_REQUIRED "roomscan_recording;replay_used")
set_tests_properties(cli_replay_used_dir_force PROPERTIES FIXTURES_REQUIRED "roomscan_recording;replay_used"
  DEPENDS cli_replay_used_dir_refused)
