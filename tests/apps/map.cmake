# SPDX-License-Identifier: BSD-3-Clause
# roomscan map (issue 20, item 2): a simulated path of 4 stops through the office (seed 6; poses known exactly),
# mapped with and without odometry: the outputs exist and parse, the poses are within 5 mm of the truth; a malformed
# odometry file (wrong column count, NaN, fewer lines than sweeps) is an error before any output; an existing output
# directory is written into only with --force; map --recording maps the sweeps of a device recording. Included from
# CMakeLists.txt.
set(MAP_DIR ${CMAKE_CURRENT_BINARY_DIR}/map)
file(MAKE_DIRECTORY ${MAP_DIR} ${MAP_DIR}/existing)
file(WRITE ${MAP_DIR}/columns.tum "0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n")
file(WRITE ${MAP_DIR}/nan.tum "0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n")
file(WRITE ${MAP_DIR}/short.tum "0 0 0 0 0 0 0 1\n")
set(MAP_PATH ${MAP_DIR}/path)
set(MAP_SWEEPS ${MAP_PATH}/sweep_0000.pcd ${MAP_PATH}/sweep_0001.pcd ${MAP_PATH}/sweep_0002.pcd
    ${MAP_PATH}/sweep_0003.pcd)
roomscan_success(cli_map_make_path WRITES ${MAP_PATH}/sweep_0003.pcd
  RUN ${RS} simulate --scene office --path 4 --seed 6 -o ${MAP_PATH} -q)
set_tests_properties(cli_map_make_path PROPERTIES FIXTURES_SETUP map_path)

# The truth (poses_gt.tum): sweep 1 at (0.41096, -0.14829), sweep 3 at (1.12344, -1.03984); qz of sweep 3 -0.654765.
# 106856 points per sweep (361 x 296).
roomscan_success(cli_map_with_odometry
  MATCHES STDOUT "^4 of 4 sweeps mapped, [0-9]+ planes, [0-9]+ optimizations"
  LINES ${MAP_DIR}/odo/poses.tum 4
  MATCHES ${MAP_DIR}/odo/poses.tum "^0 0\\.000000000 0\\.000000000 0\\.000000000 0\\.000000000 0\\.000000000 0\\.000000000 1\\.000000000\n1 "
  JSON_NUMBER ${MAP_DIR}/odo/map.json poses.1.tum.0 0.40596 0.41596
  JSON_NUMBER ${MAP_DIR}/odo/map.json poses.1.tum.1 -0.15329 -0.14329
  JSON_NUMBER ${MAP_DIR}/odo/map.json poses.3.tum.0 1.11844 1.12844
  JSON_NUMBER ${MAP_DIR}/odo/map.json poses.3.tum.1 -1.04484 -1.03484
  JSON_NUMBER ${MAP_DIR}/odo/map.json poses.3.tum.5 -0.6556 -0.6539
  JSON_LENGTH ${MAP_DIR}/odo/map.json planes 8 60
  JSON_LENGTH ${MAP_DIR}/odo/map.json poses 4 4
  JSON_LENGTH ${MAP_DIR}/odo/map.json skipped 0 0
  JSON_LENGTH ${MAP_DIR}/odo/map.json timing_ms.per_sweep 4 4
  JSON_NUMBER ${MAP_DIR}/odo/map.json timing_ms.total 0.001 1e6
  JSON_LENGTH ${MAP_DIR}/odo/map.json planes.0.outline 3 1000
  JSON_MATCHES ${MAP_DIR}/odo/map.json planes.0.class "^(floor|ceiling|wall|door|table|cupboard|window|other)$"
  LINES ${MAP_DIR}/odo/labels/sweep_0002.txt 106856
  COUNT ${MAP_DIR}/odo/labels/sweep_0002.txt "(^|\n)-1\n" 1 100000
  MATCHES ${MAP_DIR}/odo/map.pcd "FIELDS x y z label rgb\n"
  WRITES ${MAP_DIR}/odo/map.pcd
  RUN ${RS} map ${MAP_SWEEPS} -o ${MAP_DIR}/odo --odometry ${MAP_PATH}/odometry.tum --classify --force)
roomscan_success(cli_map_without_odometry
  LINES STDOUT 0
  JSON_NUMBER ${MAP_DIR}/free/map.json poses.3.tum.0 1.11844 1.12844
  JSON_NUMBER ${MAP_DIR}/free/map.json poses.3.tum.1 -1.04484 -1.03484
  JSON_LENGTH ${MAP_DIR}/free/map.json skipped 0 0
  WRITES ${MAP_DIR}/free/labels/sweep_0003.txt
  RUN ${RS} map ${MAP_SWEEPS} -o ${MAP_DIR}/free --map-voxel 0.05 --threads 2 --force -q)
# Labels against the final map: sweep 0 mapped alone leaves 2856 points without a plane (its own planes take 391 of
# the 3247 its extraction left); in the map of all four sweeps the landmarks the later stops found take 453 more
# (PlaneMap::labelUnexplained).
roomscan_success(cli_map_first_sweep_alone
  COUNT ${MAP_DIR}/alone/labels/sweep_0000.txt "-1\n" 2856 2856
  RUN ${RS} map ${MAP_PATH}/sweep_0000.pcd -o ${MAP_DIR}/alone --force -q)
roomscan_success(cli_map_first_sweep_in_the_map
  COUNT ${MAP_DIR}/four/labels/sweep_0000.txt "-1\n" 2403 2403
  RUN ${RS} map ${MAP_SWEEPS} -o ${MAP_DIR}/four --odometry ${MAP_PATH}/odometry.tum --force -q)
set_tests_properties(cli_map_with_odometry cli_map_without_odometry cli_map_first_sweep_alone
                     cli_map_first_sweep_in_the_map PROPERTIES FIXTURES_REQUIRED map_path)

# Bad input: nothing is written (roomscan_expect_failure checks that -o DIR does not appear).
roomscan_expect_failure(cli_map_odometry_columns 1 "columns.tum' line 1: 7 values, a TUM pose has 8"
  map ${SAMPLE} ${SAMPLE} -o ${MAP_DIR}/bad_columns --odometry ${MAP_DIR}/columns.tum)
roomscan_expect_failure(cli_map_odometry_nan 1 "nan.tum' line 2: 'nan' is not a finite number"
  map ${SAMPLE} ${SAMPLE} -o ${MAP_DIR}/bad_nan --odometry ${MAP_DIR}/nan.tum)
roomscan_expect_failure(cli_map_odometry_short 1 "short.tum': 1 poses for 2 sweeps"
  map ${SAMPLE} ${SAMPLE} -o ${MAP_DIR}/bad_short --odometry ${MAP_DIR}/short.tum)
roomscan_expect_failure(cli_map_bad_voxel 2 "--map-voxel must be >= 0 m" map ${SAMPLE} -o ${MAP_DIR}/bad_voxel
  --map-voxel -1)
roomscan_check(cli_map_existing_dir EXIT 2 MATCHES STDERR "output directory '.*existing' exists: give --force"
  ABSENT ${MAP_DIR}/existing/map.json
  RUN ${RS} map ${SAMPLE} -o ${MAP_DIR}/existing)

# Example 6 on the same path: sweep 3's position, and the walls among the planes.
roomscan_success(example_06_map_a_path
  MATCHES STDOUT "sweep 3 at 1\\.12[0-9] -1\\.0(39|40) -?0\\.000: [0-9]+ planes"
  MATCHES STDOUT "plane [0-9]+: wall "
  RUN $<TARGET_FILE:example_06_map_a_path> ${MAP_SWEEPS})
set_tests_properties(example_06_map_a_path PROPERTIES FIXTURES_REQUIRED map_path)

# map --recording: two sweeps of the office recorded from one place (serial.bin + can.log, through the grabber), so
# sweep 1 lies on sweep 0 (within 2 mm); labels/sweep_NNNN.txt as `roomscan replay` numbers the sweeps.
roomscan_success(cli_map_make_recording WRITES ${MAP_DIR}/rec/can.log
  RUN ${RS} simulate --sweeps 2 --record ${MAP_DIR}/rec -q)
set_tests_properties(cli_map_make_recording PROPERTIES FIXTURES_SETUP map_recording)
roomscan_success(cli_map_recording
  MATCHES STDOUT "^2 of 2 sweeps mapped, [0-9]+ planes"
  LINES ${MAP_DIR}/from_rec/poses.tum 2
  JSON_NUMBER ${MAP_DIR}/from_rec/map.json poses.1.tum.0 -0.002 0.002
  JSON_NUMBER ${MAP_DIR}/from_rec/map.json poses.1.tum.1 -0.002 0.002
  JSON_NUMBER ${MAP_DIR}/from_rec/map.json poses.1.tum.2 -0.002 0.002
  JSON_NUMBER ${MAP_DIR}/from_rec/map.json poses.1.tum.5 -0.0002 0.0002
  JSON_MATCHES ${MAP_DIR}/from_rec/map.json inputs.1 "^sweep_0001$"
  JSON_MATCHES ${MAP_DIR}/from_rec/map.json recording "rec$"
  LINES ${MAP_DIR}/from_rec/labels/sweep_0001.txt 106856
  WRITES ${MAP_DIR}/from_rec/map.pcd
  RUN ${RS} map --recording ${MAP_DIR}/rec -o ${MAP_DIR}/from_rec --force)
set_tests_properties(cli_map_recording PROPERTIES FIXTURES_REQUIRED map_recording)
# A failure after DIR was made (the odometry has fewer poses than the recording has sweeps) removes DIR again.
roomscan_expect_failure(cli_map_recording_short_odometry 1
  "short.tum': 1 poses, but the recording has more sweeps"
  map --recording ${MAP_DIR}/rec -o ${MAP_DIR}/rec_short --odometry ${MAP_DIR}/short.tum)
set_tests_properties(cli_map_recording_short_odometry PROPERTIES FIXTURES_REQUIRED map_recording)
roomscan_expect_failure(cli_map_recording_missing 1 "cannot open .*no_recording/serial.bin"
  map --recording ${MAP_DIR}/no_recording -o ${MAP_DIR}/rec_missing)
roomscan_expect_failure(cli_map_recording_and_files 2 "give SWEEP files or --recording DIR, not both"
  map ${SAMPLE} --recording ${MAP_DIR}/rec -o ${MAP_DIR}/rec_both)
roomscan_expect_failure(cli_map_no_input 2 "map needs SWEEP files or --recording DIR" map -o ${MAP_DIR}/rec_none)
# The same recording replayed into files and mapped from them gives the same poses and labels, bit for bit.
roomscan_check(cli_map_replay_recording EXIT 0 WRITES ${MAP_DIR}/rec_sweeps/sweep_0001.pcd
  RUN ${RS} replay --serial ${MAP_DIR}/rec/serial.bin --can ${MAP_DIR}/rec/can.log -o ${MAP_DIR}/rec_sweeps --force)
roomscan_success(cli_map_replayed_files WRITES ${MAP_DIR}/from_files/poses.tum
  RUN ${RS} map ${MAP_DIR}/rec_sweeps/sweep_0000.pcd ${MAP_DIR}/rec_sweeps/sweep_0001.pcd -o ${MAP_DIR}/from_files
  --force -q)
add_test(NAME cli_map_recording_equals_files_poses
  COMMAND ${CMAKE_COMMAND} -E compare_files ${MAP_DIR}/from_rec/poses.tum ${MAP_DIR}/from_files/poses.tum)
add_test(NAME cli_map_recording_equals_files_labels COMMAND ${CMAKE_COMMAND} -E compare_files
  ${MAP_DIR}/from_rec/labels/sweep_0001.txt ${MAP_DIR}/from_files/labels/sweep_0001.txt)
set_tests_properties(cli_map_replay_recording PROPERTIES FIXTURES_REQUIRED map_recording FIXTURES_SETUP map_replayed)
set_tests_properties(cli_map_replayed_files PROPERTIES FIXTURES_REQUIRED map_replayed FIXTURES_SETUP map_from_files)
set_tests_properties(cli_map_recording PROPERTIES FIXTURES_SETUP map_from_recording)
set_tests_properties(cli_map_recording_equals_files_poses cli_map_recording_equals_files_labels
  PROPERTIES FIXTURES_REQUIRED "map_from_files;map_from_recording")

# map --shapes (issue 21, item 4): four stops among the objects room's five bins and pillars (radii 0.1-0.5 m, walk
# 3): five cylinder landmarks, the first pillar (pillar_a, radius 0.4 m) at its place in the first sweep's frame;
# with --classify the cuboids of the map planes; without --shapes map.json's cylinder list is empty.
set(MAP_OBJECTS ${MAP_DIR}/objects_path)
roomscan_success(cli_map_make_objects_path WRITES ${MAP_OBJECTS}/sweep_0003.pcd
  RUN ${RS} simulate --scene objects --path 4 --seed 3 -o ${MAP_OBJECTS} -q)
roomscan_success(cli_map_shapes
  MATCHES STDOUT "^4 of 4 sweeps mapped, [0-9]+ planes, 5 cylinders, [1-9][0-9]* cuboids"
  JSON_LENGTH ${MAP_DIR}/objects/map.json cylinders 5 5
  JSON_NUMBER ${MAP_DIR}/objects/map.json cylinders.0.radius 0.39 0.41
  JSON_NUMBER ${MAP_DIR}/objects/map.json cylinders.0.axis.2 0.9998 1
  JSON_LENGTH ${MAP_DIR}/objects/map.json cylinders.0.sweeps 2 4
  JSON_LENGTH ${MAP_DIR}/objects/map.json cuboids 1 20
  LINES ${MAP_DIR}/objects/labels/sweep_0000.cylinders.txt 106856
  COUNT ${MAP_DIR}/objects/labels/sweep_0000.cylinders.txt "(^|\n)0\n" 300 100000
  MATCHES ${MAP_DIR}/objects/map.pcd "FIELDS x y z label rgb cylinder\nSIZE 4 4 4 4 4 4\nTYPE F F F U F I\n"
  RUN ${RS} map ${MAP_OBJECTS}/sweep_0000.pcd ${MAP_OBJECTS}/sweep_0001.pcd ${MAP_OBJECTS}/sweep_0002.pcd
  ${MAP_OBJECTS}/sweep_0003.pcd --odometry ${MAP_OBJECTS}/odometry.tum --classify --shapes -o ${MAP_DIR}/objects --force)
roomscan_success(cli_map_without_shapes
  ABSENT ${MAP_DIR}/objects_planes/labels/sweep_0000.cylinders.txt
  JSON_LENGTH ${MAP_DIR}/objects_planes/map.json cylinders 0 0
  JSON_LENGTH ${MAP_DIR}/objects_planes/map.json cuboids 0 0
  RUN ${RS} map ${MAP_OBJECTS}/sweep_0000.pcd ${MAP_OBJECTS}/sweep_0001.pcd --classify -o ${MAP_DIR}/objects_planes
  --force -q)
# map.pcd with --shapes: the cylinder of each kept point, as an int32 field beside the plane label; in ASCII the
# points on cylinder 0 (the 0.4 m pillar, thinned to 1 cm voxels) are its last column's zeros.
roomscan_success(cli_map_shapes_pcd_cylinders
  COUNT ${MAP_DIR}/objects/map_ascii.pcd "[^\n ]+ 0\n" 1000 1000000
  COUNT ${MAP_DIR}/objects/map_ascii.pcd "[^\n ]+ -1\n" 10000 10000000
  RUN $<TARGET_FILE:convert_cloud> ${MAP_DIR}/objects/map.pcd ${MAP_DIR}/objects/map_ascii.pcd pcd-ascii)
set_tests_properties(cli_map_shapes PROPERTIES FIXTURES_SETUP map_objects_shapes)
set_tests_properties(cli_map_shapes_pcd_cylinders PROPERTIES FIXTURES_REQUIRED map_objects_shapes)
set_tests_properties(cli_map_make_objects_path PROPERTIES FIXTURES_SETUP map_objects)
set_tests_properties(cli_map_shapes cli_map_without_shapes PROPERTIES FIXTURES_REQUIRED map_objects)
