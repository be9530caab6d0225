# SPDX-License-Identifier: BSD-3-Clause
# roomscan simulate along a trajectory (issue 19, item 4): --path N (a random walk) and --trajectory FILE (TUM poses)
# write one sweep per pose with its ground truth, poses_gt.tum and odometry.tum into -o DIR; bad input exits 1 or 2
# before DIR is made. Included from CMakeLists.txt (RS, RUN_CLI, roomscan_check, roomscan_success are defined there).
set(TRAJ_DIR ${CMAKE_CURRENT_BINARY_DIR}/trajectory)
file(MAKE_DIRECTORY ${TRAJ_DIR})
set(TUM_IDENTITY "0 0.000000000 0.000000000 0.000000000 0.000000000 0.000000000 0.000000000 1.000000000\n")

# A walk of 3 stops in the office: three sweeps of 361 x 296 points, each with its labels and planes, in its own
# frame (VIEWPOINT at the origin); 3 poses in each TUM file, sweep 0 at the identity.
set(PATH_CHECKS "")
foreach(k 0000 0001 0002)
  list(APPEND PATH_CHECKS WRITES ${TRAJ_DIR}/path/sweep_${k}.pcd LINES ${TRAJ_DIR}/path/sweep_${k}.gt_labels.txt 106856
    JSON_LENGTH ${TRAJ_DIR}/path/sweep_${k}.gt_planes.json planes 8 60)
endforeach()
roomscan_success(cli_simulate_path LINES STDOUT 0 ${PATH_CHECKS} ABSENT ${TRAJ_DIR}/path/sweep_0003.pcd
  MATCHES ${TRAJ_DIR}/path/sweep_0001.pcd "\nVIEWPOINT 0 0 0 1 0 0 0\n"
  LINES ${TRAJ_DIR}/path/poses_gt.tum 3 LINES ${TRAJ_DIR}/path/odometry.tum 3
  MATCHES ${TRAJ_DIR}/path/poses_gt.tum "^${TUM_IDENTITY}1 -?[0-9]"
  MATCHES ${TRAJ_DIR}/path/odometry.tum "^${TUM_IDENTITY}1 "
  RUN ${RS} simulate --path 3 --seed 7 -o ${TRAJ_DIR}/path -q)
# The same seed again: the same walk, drift and sweeps, byte for byte.
roomscan_success(cli_simulate_path_again WRITES ${TRAJ_DIR}/path_again/poses_gt.tum
  RUN ${RS} simulate --path 3 --seed 7 -o ${TRAJ_DIR}/path_again -q)
set_tests_properties(cli_simulate_path cli_simulate_path_again PROPERTIES FIXTURES_SETUP simulated_path)
foreach(file poses_gt.tum odometry.tum sweep_0002.pcd sweep_0002.gt_planes.json)
  add_test(NAME cli_simulate_path_same_${file} COMMAND ${CMAKE_COMMAND} -E compare_files ${TRAJ_DIR}/path/${file}
    ${TRAJ_DIR}/path_again/${file})
  set_tests_properties(cli_simulate_path_same_${file} PROPERTIES FIXTURES_REQUIRED simulated_path)
endforeach()

# Two poses given in the office's frame (a timestamp-free TUM file with a comment): sweep 1 stands 1 m back and 1 m
# to the right of sweep 0, turned left by 90 deg, which poses_gt.tum says in the frame of sweep 0.
file(WRITE ${TRAJ_DIR}/office.tum "# index tx ty tz qx qy qz qw: scanner poses in the office\n"
  "0 -1.5 0.5 1.4 0 0 0 1\n\n1 -2.5 -0.5 1.4 0 0 0.7071067812 0.7071067812  # turned left\n")
roomscan_success(cli_simulate_trajectory
  MATCHES STDOUT "sweep 0 at \\(0[.]000, 0[.]000, 0[.]000\\) m, yaw 0[.]00 deg from sweep 0: 106856 valid points"
  MATCHES STDOUT "sweep 1 at \\(-1[.]000, -1[.]000, 0[.]000\\) m, yaw 90[.]00 deg from sweep 0: [0-9]+ valid points"
  MATCHES STDOUT "2 sweep.s. simulated"
  WRITES ${TRAJ_DIR}/given/sweep_0000.pcd WRITES ${TRAJ_DIR}/given/sweep_0001.pcd
  WRITES ${TRAJ_DIR}/given/sweep_0001.gt_labels.txt WRITES ${TRAJ_DIR}/given/sweep_0001.gt_planes.json
  ABSENT ${TRAJ_DIR}/given/sweep_0002.pcd LINES ${TRAJ_DIR}/given/poses_gt.tum 2
  MATCHES ${TRAJ_DIR}/given/poses_gt.tum
  "^${TUM_IDENTITY}1 -1.000000000 -1.000000000 0.000000000 0.000000000 0.000000000 0.707106781 0.707106781\n$"
  LINES ${TRAJ_DIR}/given/odometry.tum 2
  RUN ${RS} simulate --trajectory ${TRAJ_DIR}/office.tum -o ${TRAJ_DIR}/given --odometry-noise 0,0)
roomscan_success(cli_simulate_trajectory_no_drift MATCHES ${TRAJ_DIR}/given_exact/odometry.tum
  "^${TUM_IDENTITY}1 -1.000000000 -1.000000000 0.000000000 0.000000000 0.000000000 0.707106781 0.707106781\n$"
  RUN ${RS} simulate --trajectory ${TRAJ_DIR}/office.tum -o ${TRAJ_DIR}/given_exact --odometry-noise 0,0 -q)

# Bad TUM files: exit 1 naming the file and the line; no output directory is left.
file(WRITE ${TRAJ_DIR}/not_a_number.tum "0 -1.5 0.5 1.4 0 0 0 1\n1 -2.5 x 1.4 0 0 0 1\n")
file(WRITE ${TRAJ_DIR}/short.tum "# poses\n0 -1.5 0.5 1.4 0 0 0 1\n1 -2.5 0.5 1.4 0 0 1\n")
file(WRITE ${TRAJ_DIR}/outside.tum "0 -1.5 0.5 1.4 0 0 0 1\n1 9 0 1.4 0 0 0 1\n")
file(WRITE ${TRAJ_DIR}/tilted.tum "0 -1.5 0.5 1.4 0 0 0 1\n1 -1.5 0.5 1.4 0.1305262 0 0 0.9914449\n")
file(WRITE ${TRAJ_DIR}/empty.tum "# nothing\n")
roomscan_expect_failure(cli_simulate_trajectory_not_a_number 1 "not_a_number.tum' line 2: 'x' is not a number"
  simulate --trajectory ${TRAJ_DIR}/not_a_number.tum -o ${TRAJ_DIR}/not_a_number_out)
roomscan_expect_failure(cli_simulate_trajectory_short_line 1
  "short.tum' line 3: 7 values, a TUM pose has 8 \\(index tx ty tz qx qy qz qw\\)"
  simulate --trajectory ${TRAJ_DIR}/short.tum -o ${TRAJ_DIR}/short_out)
roomscan_expect_failure(cli_simulate_trajectory_outside 1
  "outside.tum' line 2: pose 1: scene 'office': scanner pose \\(9, 0, 1.4\\) is outside every room"
  simulate --trajectory ${TRAJ_DIR}/outside.tum -o ${TRAJ_DIR}/outside_out)
roomscan_expect_failure(cli_simulate_trajectory_tilted 1 "tilted.tum' line 2: pose 1 is tilted by 15 deg"
  simulate --trajectory ${TRAJ_DIR}/tilted.tum -o ${TRAJ_DIR}/tilted_out)
roomscan_expect_failure(cli_simulate_trajectory_empty 1 "empty.tum' holds no pose"
  simulate --trajectory ${TRAJ_DIR}/empty.tum -o ${TRAJ_DIR}/empty_out)
roomscan_expect_failure(cli_simulate_trajectory_missing 1 "no such file"
  simulate --trajectory ${TRAJ_DIR}/missing.tum -o ${TRAJ_DIR}/missing_out)

# A room too small for a step of 0.4 m at 0.5 m from its walls: exit 1 saying so.
file(WRITE ${TRAJ_DIR}/tiny_room.json "{\"name\": \"tiny\", \"scanner\": {\"position\": [0, 0, 1.2]}, \"primitives\": "
  "[{\"type\": \"room\", \"id\": \"room\", \"center\": [0, 0, 1.5], \"size\": [1.4, 1.4, 3]}]}\n")
roomscan_expect_failure(cli_simulate_path_too_small 1 "scene 'tiny': no walk of 2 stops fits"
  simulate --scene ${TRAJ_DIR}/tiny_room.json --path 2 -o ${TRAJ_DIR}/tiny_out)

# Usage errors: exit 2.
roomscan_expect_failure(cli_simulate_path_and_trajectory 2 "give --trajectory FILE or --path N, not both"
  simulate --path 2 --trajectory ${TRAJ_DIR}/office.tum -o ${TRAJ_DIR}/both_out)
roomscan_expect_failure(cli_simulate_path_zero 2 "--path must be >= 1 stop, got 0"
  simulate --path 0 -o ${TRAJ_DIR}/zero_out)
roomscan_expect_failure(cli_simulate_path_needs_dir 2 "give -o DIR" simulate --path 2)
roomscan_expect_failure(cli_simulate_path_single_options 2 "--sweeps, --record: not with --trajectory or --path"
  simulate --path 2 --sweeps 2 --record ${TRAJ_DIR}/record_out -o ${TRAJ_DIR}/single_out)
roomscan_expect_failure(cli_simulate_path_bad_noise 2 "--odometry-noise must be FRACTION,DEG"
  simulate --path 2 --odometry-noise 0.03 -o ${TRAJ_DIR}/noise_out)
roomscan_expect_failure(cli_simulate_path_negative_noise 2 "roomscan::OdometryNoise::translation_fraction = -1"
  simulate --path 2 --odometry-noise -1,1 -o ${TRAJ_DIR}/negative_noise_out)
roomscan_success(cli_simulate_help_trajectory MATCHES STDOUT "--trajectory TEXT +Simulate one sweep at each pose"
  MATCHES STDOUT "--path INT" MATCHES STDOUT "--odometry-noise TEXT=0[.]03,1" MATCHES STDOUT "--margin FLOAT=0[.]5"
  RUN ${RS} simulate --help)
