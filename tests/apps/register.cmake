# SPDX-License-Identifier: BSD-3-Clause
# roomscan register (issue 19, item 3): two office sweeps 0.6 m and 30 deg apart (known exactly), with and without a
# guess; two different rooms and an all-NaN sweep are "cannot register" (exit 3, the reason in RESULT.json); a bad
# --init is a usage error. Included from CMakeLists.txt.
set(REG_DIR ${CMAKE_CURRENT_BINARY_DIR}/register)
file(MAKE_DIRECTORY ${REG_DIR})
file(WRITE ${REG_DIR}/two.tum "0 -1.5 0.5 1.4 0 0 0 1\n1 -0.9 0.8 1.4 0 0 0.258819045 0.965925826\n")
file(WRITE ${REG_DIR}/nan.pcd "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
  "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\nnan nan nan\nnan nan nan\nnan nan nan\n")
roomscan_success(cli_register_make_pair WRITES ${REG_DIR}/pair/sweep_0001.pcd
  RUN ${RS} simulate --scene office --trajectory ${REG_DIR}/two.tum -o ${REG_DIR}/pair -q)
roomscan_success(cli_register_make_hall WRITES ${REG_DIR}/hall.pcd RUN ${RS} simulate --scene hall -o ${REG_DIR}/hall.pcd -q)
set_tests_properties(cli_register_make_pair cli_register_make_hall PROPERTIES FIXTURES_SETUP register_pair)

# The truth: sweep 1 is at (0.6, 0.3, 0) turned 30 deg about z in the frame of sweep 0 (poses_gt.tum).
roomscan_check(cli_register_without_guess EXIT 0
  MATCHES STDOUT "sweep_0001.pcd -> .*sweep_0000.pcd: t = \\(0\\.(599|600)[0-9], 0\\.(299|300)[0-9], -?0\\.000[0-9]\\) m, rotation 30\\.00[0-9] deg"
  JSON_MATCHES ${REG_DIR}/no_guess.json converged "^ON$"
  JSON_NUMBER ${REG_DIR}/no_guess.json pose.0 0.598 0.602
  JSON_NUMBER ${REG_DIR}/no_guess.json pose.1 0.298 0.302
  JSON_NUMBER ${REG_DIR}/no_guess.json pose.5 0.2585 0.2591
  JSON_NUMBER ${REG_DIR}/no_guess.json matrix.0.3 0.598 0.602
  JSON_LENGTH ${REG_DIR}/no_guess.json matched 6 40
  JSON_LENGTH ${REG_DIR}/no_guess.json covariance 6 6
  JSON_LENGTH ${REG_DIR}/no_guess.json unconstrained.translation 0 0
  JSON_NUMBER ${REG_DIR}/no_guess.json timing_ms.total 0.001 1e6
  RUN ${RS} register ${REG_DIR}/pair/sweep_0001.pcd ${REG_DIR}/pair/sweep_0000.pcd -o ${REG_DIR}/no_guess.json)
roomscan_success(cli_register_with_guess
  JSON_NUMBER ${REG_DIR}/guess.json pose.0 0.598 0.602
  JSON_NUMBER ${REG_DIR}/guess.json pose.1 0.298 0.302
  WRITES ${REG_DIR}/aligned.pcd
  RUN ${RS} register ${REG_DIR}/pair/sweep_0001.pcd ${REG_DIR}/pair/sweep_0000.pcd
  --init "0.63 0.28 0.01 0 0 0.25 0.968246" -o ${REG_DIR}/guess.json --aligned ${REG_DIR}/aligned.pcd -q)
roomscan_check(cli_register_different_rooms EXIT 3
  MATCHES STDERR "cannot register '.*hall.pcd' on '.*sweep_0000.pcd': no hypothesis explains enough planes"
  JSON_MATCHES ${REG_DIR}/rooms.json converged "^OFF$"
  JSON_MATCHES ${REG_DIR}/rooms.json reason "different places"
  RUN ${RS} register ${REG_DIR}/hall.pcd ${REG_DIR}/pair/sweep_0000.pcd -o ${REG_DIR}/rooms.json)
roomscan_check(cli_register_all_nan EXIT 3 MATCHES STDERR "cannot register .*: no planes in the source sweep"
  ABSENT ${REG_DIR}/nan_aligned.pcd
  RUN ${RS} register ${REG_DIR}/nan.pcd ${REG_DIR}/pair/sweep_0000.pcd --aligned ${REG_DIR}/nan_aligned.pcd)
set_tests_properties(cli_register_without_guess cli_register_with_guess cli_register_different_rooms
  cli_register_all_nan PROPERTIES FIXTURES_REQUIRED register_pair)
roomscan_expect_failure(cli_register_bad_init 2 "--init must be 'tx ty tz qx qy qz qw' \\(7 numbers\\), got '1 2 3'"
  register ${SAMPLE} ${SAMPLE} --init "1 2 3")
roomscan_expect_failure(cli_register_init_not_unit 2 "--init: the quaternion \\(qx qy qz qw\\) must have norm 1"
  register ${SAMPLE} ${SAMPLE} --init "0 0 0 0 0 0 2")

# Example 5 on the same pair: the translation, and the rotation matrix's first row (cos 30, -sin 30, 0).
roomscan_success(example_05_register_sweeps
  MATCHES STDOUT "^translation 0\\.(599|600)[0-9] 0\\.(299|300)[0-9] -?0\\.000[0-9], [0-9]+ planes matched\n 0\\.866[0-9]+ -0\\.(499|500)[0-9]+ +-?0\\.000"
  RUN $<TARGET_FILE:example_05_register_sweeps> ${REG_DIR}/pair/sweep_0001.pcd ${REG_DIR}/pair/sweep_0000.pcd)
set_tests_properties(example_05_register_sweeps PROPERTIES FIXTURES_REQUIRED register_pair)
