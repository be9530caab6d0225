# SPDX-License-Identifier: BSD-3-Clause
# --up auto (issue 18, item 3): up from the PCD's VIEWPOINT, from the planes, or "unknown" with a warning, never a
# guess. A class is counted twice in a planes JSON: in "planes" and in "landmarks". Included from CMakeLists.txt (RS, RUN_CLI, roomscan_check, roomscan_success are defined there).
set(UP_DIR ${CMAKE_CURRENT_BINARY_DIR}/up)
file(MAKE_DIRECTORY ${UP_DIR})

# A simulated office turned to a random orientation: the planes tell up (and agree with the VIEWPOINT, which holds
# the turn).
roomscan_success(cli_up_make_turned_office WRITES ${UP_DIR}/turned.pcd
  RUN ${RS} simulate --scene office --random-orientation 3 -o ${UP_DIR}/turned.pcd -q)
roomscan_success(cli_up_from_planes_turned
  JSON_MATCHES ${UP_DIR}/turned.json up_source "^planes$"
  COUNT ${UP_DIR}/turned.json "\"class\": \"floor\"" 2 2
  COUNT ${UP_DIR}/turned.json "\"class\": \"ceiling\"" 2 2
  COUNT ${UP_DIR}/turned.json "\"class\": \"wall\"" 6 12
  RUN ${RS} extract ${UP_DIR}/turned.pcd --classify --planes ${UP_DIR}/turned.json -q)
set_tests_properties(cli_up_make_turned_office PROPERTIES FIXTURES_SETUP up_turned)
set_tests_properties(cli_up_from_planes_turned PROPERTIES FIXTURES_REQUIRED up_turned)

# The office with the scanner 0.3 m above the floor (a small robot): up from the planes, floor and ceiling right.
roomscan_success(cli_up_make_low_office WRITES ${UP_DIR}/low.pcd
  RUN ${RS} simulate --scene office --pose -1.5,0.5,0.3,0 -o ${UP_DIR}/low.pcd -q)
roomscan_success(cli_up_from_planes_low_sensor
  JSON_MATCHES ${UP_DIR}/low.json up_source "^planes$"
  JSON_MATCHES ${UP_DIR}/low.json up_sign_known "^ON$"
  JSON_NUMBER ${UP_DIR}/low.json up.2 0.999 1.0
  COUNT ${UP_DIR}/low.json "\"class\": \"floor\"" 2 2
  COUNT ${UP_DIR}/low.json "\"class\": \"ceiling\"" 2 2
  RUN ${RS} extract ${UP_DIR}/low.pcd --classify --planes ${UP_DIR}/low.json -q)
set_tests_properties(cli_up_make_low_office PROPERTIES FIXTURES_SETUP up_low)
set_tests_properties(cli_up_from_planes_low_sensor PROPERTIES FIXTURES_REQUIRED up_low)

# An empty box room reads as a room about every one of its axes: up is unknown, every plane is unknown, a warning
# says why, exit 0 (the planes are right; only their classes are not known). --up 0,0,1 classifies it.
roomscan_success(cli_up_make_box WRITES ${UP_DIR}/box.pcd
  RUN ${RS} simulate --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/empty_box_scene.json -o ${UP_DIR}/box.pcd -q)
roomscan_check(cli_up_unknown_in_an_empty_box EXIT 0
  MATCHES STDERR "warning: .*box.pcd': up is unknown \\(two axes 90 deg apart read as a room about as well"
  LINES STDERR 1
  JSON_MATCHES ${UP_DIR}/box.json up_source "^none$"
  JSON_MATCHES ${UP_DIR}/box.json up_reason "two axes"
  COUNT ${UP_DIR}/box.json "\"class\": \"unknown\"" 5 5
  RUN ${RS} extract ${UP_DIR}/box.pcd --classify --planes ${UP_DIR}/box.json)
roomscan_success(cli_up_given_in_an_empty_box
  JSON_MATCHES ${UP_DIR}/box_given.json up_source "^given$"
  COUNT ${UP_DIR}/box_given.json "\"class\": \"floor\"" 2 2
  COUNT ${UP_DIR}/box_given.json "\"class\": \"ceiling\"" 2 2
  COUNT ${UP_DIR}/box_given.json "\"class\": \"wall\"" 6 6
  RUN ${RS} extract ${UP_DIR}/box.pcd --classify --up 0,0,1 --planes ${UP_DIR}/box_given.json -q)
# The empty box turned: the planes cannot tell, the VIEWPOINT (which holds the turn) can.
roomscan_success(cli_up_make_turned_box WRITES ${UP_DIR}/box_turned.pcd
  RUN ${RS} simulate --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/empty_box_scene.json --random-orientation 5
  -o ${UP_DIR}/box_turned.pcd -q)
roomscan_success(cli_up_from_viewpoint
  JSON_MATCHES ${UP_DIR}/box_turned.json up_source "^viewpoint$"
  COUNT ${UP_DIR}/box_turned.json "\"class\": \"floor\"" 2 2
  COUNT ${UP_DIR}/box_turned.json "\"class\": \"ceiling\"" 2 2
  COUNT ${UP_DIR}/box_turned.json "\"class\": \"wall\"" 6 6
  RUN ${RS} extract ${UP_DIR}/box_turned.pcd --classify --planes ${UP_DIR}/box_turned.json -q)
set_tests_properties(cli_up_make_turned_box PROPERTIES FIXTURES_SETUP up_box_turned)
set_tests_properties(cli_up_from_viewpoint PROPERTIES FIXTURES_REQUIRED up_box_turned)
set_tests_properties(cli_up_make_box PROPERTIES FIXTURES_SETUP up_box)
set_tests_properties(cli_up_unknown_in_an_empty_box cli_up_given_in_an_empty_box PROPERTIES FIXTURES_REQUIRED up_box)

roomscan_expect_failure(cli_up_bad_text 2 "--up must be auto or x,y,z, got 'sideways'"
  extract ${SAMPLE} --classify --up sideways)
roomscan_expect_failure(cli_up_zero 2 "--up must be a non-zero vector" extract ${SAMPLE} --classify --up 0,0,0)
roomscan_expect_failure(cli_render_up_bad 2 "--up must be auto or x,y,z" render ${SAMPLE} --up 1,2 -o ${UP_DIR}/x.png)

# A scan stored in a frame whose VIEWPOINT is not the sensor (as DLUT's are): the office turned and moved, then
# written with VIEWPOINT 0 0 0. Its rows show the tilt axis and the beam centre on it (13.846, -1.840, -3.332),
# which extract takes, with a note; the horizontal tilt axis and the true sensor let the planes tell up. With
# --viewpoint file the VIEWPOINT is kept as it is, and up is unknown.
roomscan_success(cli_viewpoint_make_moved_office WRITES ${UP_DIR}/moved.pcd
  RUN $<TARGET_FILE:convert_cloud> ${UP_DIR}/turned.pcd ${UP_DIR}/moved.pcd pcd-no-viewpoint)
roomscan_check(cli_viewpoint_from_rows EXIT 0
  MATCHES STDERR "note: .*moved.pcd': the rows of this scan put the sensor 14.36 m from the VIEWPOINT, at \\(13.846, -1.840, -3.332\\)"
  JSON_MATCHES ${UP_DIR}/moved.json viewpoint_source "^rows$"
  JSON_NUMBER ${UP_DIR}/moved.json viewpoint.0 13.84 13.85
  JSON_NUMBER ${UP_DIR}/moved.json viewpoint.2 -3.34 -3.32
  JSON_MATCHES ${UP_DIR}/moved.json up_source "^planes$"
  COUNT ${UP_DIR}/moved.json "\"class\": \"floor\"" 2 2
  COUNT ${UP_DIR}/moved.json "\"class\": \"ceiling\"" 2 2
  RUN ${RS} extract ${UP_DIR}/moved.pcd --classify --planes ${UP_DIR}/moved.json)
roomscan_success(cli_viewpoint_file_keeps_it
  JSON_MATCHES ${UP_DIR}/moved_file.json viewpoint_source "^file$"
  JSON_NUMBER ${UP_DIR}/moved_file.json viewpoint.0 0 0
  JSON_MATCHES ${UP_DIR}/moved_file.json up_source "^none$"
  RUN ${RS} extract ${UP_DIR}/moved.pcd --classify --viewpoint file --planes ${UP_DIR}/moved_file.json -q)
roomscan_success(cli_viewpoint_given
  JSON_MATCHES ${UP_DIR}/moved_given.json viewpoint_source "^given$"
  JSON_NUMBER ${UP_DIR}/moved_given.json viewpoint.1 -1.5 -1.5
  RUN ${RS} extract ${UP_DIR}/moved.pcd --viewpoint 1,-1.5,2 --planes ${UP_DIR}/moved_given.json -q)
set_tests_properties(cli_viewpoint_make_moved_office PROPERTIES FIXTURES_REQUIRED up_turned FIXTURES_SETUP up_moved)
set_tests_properties(cli_viewpoint_from_rows cli_viewpoint_file_keeps_it cli_viewpoint_given
  PROPERTIES FIXTURES_REQUIRED up_moved)
# The office stored with a camera's VIEWPOINT orientation (up along -y): the planes are sure of +z and win, and a
# warning says that the stored orientation said otherwise.
roomscan_success(cli_up_make_camera_office WRITES ${UP_DIR}/camera.pcd
  RUN $<TARGET_FILE:convert_cloud> ${UP_DIR}/low.pcd ${UP_DIR}/camera.pcd pcd-camera-orientation)
roomscan_check(cli_up_planes_overrule_the_viewpoint EXIT 0
  MATCHES STDERR "warning: .*camera.pcd': the VIEWPOINT orientation puts up at \\(-?0.00, -1.00, -?0.00\\), the planes at \\(-?0.00, -?0.00, 1.00\\). the planes are taken \\(give --up x,y,z to choose\\)"
  LINES STDERR 1
  JSON_MATCHES ${UP_DIR}/camera.json up_source "^planes$"
  COUNT ${UP_DIR}/camera.json "\"class\": \"floor\"" 2 2
  RUN ${RS} extract ${UP_DIR}/camera.pcd --classify --planes ${UP_DIR}/camera.json)
roomscan_check(cli_up_planes_overrule_quietly EXIT 0 LINES STDERR 0
  RUN ${RS} extract ${UP_DIR}/camera.pcd --classify --planes ${UP_DIR}/camera_quiet.json -q)
set_tests_properties(cli_up_make_camera_office PROPERTIES FIXTURES_REQUIRED up_low FIXTURES_SETUP up_camera)
set_tests_properties(cli_up_planes_overrule_the_viewpoint cli_up_planes_overrule_quietly
  PROPERTIES FIXTURES_REQUIRED up_camera)
# The sample sweep's VIEWPOINT is its sensor: nothing to say, the VIEWPOINT is taken.
roomscan_check(cli_viewpoint_sample_is_its_own EXIT 0 LINES STDERR 0
  JSON_MATCHES ${UP_DIR}/sample_vp.json viewpoint_source "^file$"
  RUN ${RS} extract ${SAMPLE} --planes ${UP_DIR}/sample_vp.json)
roomscan_expect_failure(cli_viewpoint_bad_text 2 "--viewpoint must be auto, file or x,y,z, got 'sensor'"
  extract ${SAMPLE} --viewpoint sensor)
