# SPDX-License-Identifier: BSD-3-Clause
# Cylinders and cuboids (issue 21): `simulate --gt-shapes/--gt-shape-labels` and `extract --shapes/--shape-labels`,
# with known answers from the simulator. Included from CMakeLists.txt (RS, roomscan_check, roomscan_success and
# roomscan_expect_failure are defined there).
set(SHAPES_DIR ${CMAKE_CURRENT_BINARY_DIR}/shapes)
file(MAKE_DIRECTORY ${SHAPES_DIR})

# The corridor (data/scenes/corridor.json) in the scanner's frame: the scanner stands at (-8, -0.2, 1), yaw 0, so the
# pillar (base (-5.6, 0.45, 0), radius 0.2 m, 2.6 m tall) has its axis at (2.4, 0.65), from z = -1 to 1.6.
roomscan_success(cli_shapes_make_corridor WRITES ${SHAPES_DIR}/corridor.pcd WRITES ${SHAPES_DIR}/corridor_gt.json
  WRITES ${SHAPES_DIR}/corridor_gt_labels.txt
  JSON_LENGTH ${SHAPES_DIR}/corridor_gt.json cylinders 1 1
  JSON_NUMBER ${SHAPES_DIR}/corridor_gt.json cylinders.0.radius 0.2 0.2
  JSON_NUMBER ${SHAPES_DIR}/corridor_gt.json cylinders.0.axis_point.0 2.3999 2.4001
  JSON_NUMBER ${SHAPES_DIR}/corridor_gt.json cylinders.0.axis_point.1 0.6499 0.6501
  JSON_NUMBER ${SHAPES_DIR}/corridor_gt.json cylinders.0.extent.1 2.6 2.6
  JSON_NUMBER ${SHAPES_DIR}/corridor_gt.json cylinders.0.points 3000 5000
  JSON_LENGTH ${SHAPES_DIR}/corridor_gt.json boxes 3 3
  JSON_NUMBER ${SHAPES_DIR}/corridor_gt.json boxes.0.size.2 1.8 1.8
  COUNT ${SHAPES_DIR}/corridor_gt_labels.txt "(^|\n)1000\n" 3000 5000
  RUN ${RS} simulate --scene corridor -o ${SHAPES_DIR}/corridor.pcd --gt-shapes ${SHAPES_DIR}/corridor_gt.json
  --gt-shape-labels ${SHAPES_DIR}/corridor_gt_labels.txt -q)
set_tests_properties(cli_shapes_make_corridor PROPERTIES FIXTURES_SETUP shapes_corridor)

# The pillar found: radius within 5 mm, axis within 1 cm and 1 deg of the truth; its points labelled 1000.
roomscan_success(cli_shapes_corridor_pillar WRITES ${SHAPES_DIR}/corridor.json WRITES ${SHAPES_DIR}/corridor_labels.txt
  JSON_LENGTH ${SHAPES_DIR}/corridor.json cylinders 1 1
  JSON_NUMBER ${SHAPES_DIR}/corridor.json cylinders.0.radius 0.195 0.205
  JSON_NUMBER ${SHAPES_DIR}/corridor.json cylinders.0.axis_point.0 2.39 2.41
  JSON_NUMBER ${SHAPES_DIR}/corridor.json cylinders.0.axis_point.1 0.64 0.66
  JSON_NUMBER ${SHAPES_DIR}/corridor.json cylinders.0.axis.2 0.99985 1
  JSON_NUMBER ${SHAPES_DIR}/corridor.json cylinders.0.extent.1 2.5 2.7
  JSON_NUMBER ${SHAPES_DIR}/corridor.json cylinders.0.points 3000 5000
  JSON_NUMBER ${SHAPES_DIR}/corridor.json timing_ms.shapes 0 1000000
  COUNT ${SHAPES_DIR}/corridor_labels.txt "(^|\n)1000\n" 3000 5000
  RUN ${RS} extract ${SHAPES_DIR}/corridor.pcd --shapes --planes ${SHAPES_DIR}/corridor.json
  --shape-labels ${SHAPES_DIR}/corridor_labels.txt -q)
set_tests_properties(cli_shapes_corridor_pillar PROPERTIES FIXTURES_REQUIRED shapes_corridor)

# The office: the dustbin (axis at (3.7, -1.4), radius 0.15 m) and the furniture as cuboids, cupboard1 (x 4.9..5.5,
# y -2.6..-1.6, z -1.4..0.6 in the scanner's frame) among them, as a cupboard.
roomscan_success(cli_shapes_make_office WRITES ${SHAPES_DIR}/office.pcd
  RUN ${RS} simulate --scene office -o ${SHAPES_DIR}/office.pcd -q)
set_tests_properties(cli_shapes_make_office PROPERTIES FIXTURES_SETUP shapes_office)
roomscan_success(cli_shapes_office_bin_and_cuboids WRITES ${SHAPES_DIR}/office.json
  JSON_LENGTH ${SHAPES_DIR}/office.json cylinders 1 1
  JSON_NUMBER ${SHAPES_DIR}/office.json cylinders.0.radius 0.13 0.16
  JSON_NUMBER ${SHAPES_DIR}/office.json cylinders.0.axis_point.0 3.68 3.72
  JSON_NUMBER ${SHAPES_DIR}/office.json cylinders.0.axis_point.1 -1.42 -1.38
  JSON_LENGTH ${SHAPES_DIR}/office.json cuboids 5 9
  MATCHES ${SHAPES_DIR}/office.json "\"center\": \\[\n +5[.]19[0-9]*,\n +-2[.]09[0-9]*,\n +-0[.]40[0-9]*\n +\\],\n +\"class\": \"cupboard\""
  RUN ${RS} extract ${SHAPES_DIR}/office.pcd --shapes --classify --planes ${SHAPES_DIR}/office.json -q)
set_tests_properties(cli_shapes_office_bin_and_cuboids PROPERTIES FIXTURES_REQUIRED shapes_office)

# Nothing left after the planes (an empty box room): empty lists, exit 0.
roomscan_success(cli_shapes_make_box WRITES ${SHAPES_DIR}/box.pcd
  RUN ${RS} simulate --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/empty_box_scene.json -o ${SHAPES_DIR}/box.pcd -q)
set_tests_properties(cli_shapes_make_box PROPERTIES FIXTURES_SETUP shapes_box)
roomscan_success(cli_shapes_none_in_an_empty_box WRITES ${SHAPES_DIR}/box.json
  JSON_LENGTH ${SHAPES_DIR}/box.json cylinders 0 0
  JSON_LENGTH ${SHAPES_DIR}/box.json cuboids 0 0
  RUN ${RS} extract ${SHAPES_DIR}/box.pcd --shapes --up 0,0,1 --planes ${SHAPES_DIR}/box.json -q)
set_tests_properties(cli_shapes_none_in_an_empty_box PROPERTIES FIXTURES_REQUIRED shapes_box)

# Bad options: named, exit 2, nothing written.
roomscan_expect_failure(cli_shapes_labels_need_shapes 2 "--shape-labels needs --shapes" extract
  ${SHAPES_DIR}/corridor.pcd --shape-labels ${SHAPES_DIR}/never.txt)
roomscan_expect_failure(cli_shapes_bad_radius 2 "CylinderParams::validate: min_radius = 0[.]0* is invalid" extract
  ${SHAPES_DIR}/corridor.pcd --shapes --cylinder-min-radius 0)
roomscan_expect_failure(cli_shapes_bad_cuboid_tolerance 2 "CuboidParams::validate: perpendicular_tolerance_deg" extract
  ${SHAPES_DIR}/corridor.pcd --shapes --cuboid-perpendicular-tolerance 60)
roomscan_expect_failure(cli_shapes_bad_axis_tilt 2 "CylinderParams::validate: max_axis_tilt_deg = 95[.]0* is invalid"
  extract ${SHAPES_DIR}/corridor.pcd --shapes --cylinder-max-tilt 95)
set_tests_properties(cli_shapes_labels_need_shapes cli_shapes_bad_radius cli_shapes_bad_cuboid_tolerance
  cli_shapes_bad_axis_tilt PROPERTIES FIXTURES_REQUIRED shapes_corridor)

# roomscan render draws the shapes of --planes (the corridor's pillar); a bad cylinder entry is an error naming it.
if(TARGET roomscan_render)
  set_tests_properties(cli_shapes_corridor_pillar PROPERTIES FIXTURES_SETUP shapes_corridor_json)
  roomscan_success(cli_render_shapes_corridor LINES STDOUT 0 PNG ${SHAPES_DIR}/corridor.png 320 240
    RUN ${RS} render ${SHAPES_DIR}/corridor.pcd --planes ${SHAPES_DIR}/corridor.json -o ${SHAPES_DIR}/corridor.png
    --size 320x240)
  set_tests_properties(cli_render_shapes_corridor PROPERTIES FIXTURES_REQUIRED "shapes_corridor;shapes_corridor_json")
  file(WRITE ${SHAPES_DIR}/bad_cylinder.json "{\"planes\": [], \"cylinders\": [{\"id\": 0, \"axis_point\": [0, 0, 0],
    \"axis\": [0, 0, 1], \"radius\": -0.2, \"extent\": [0, 1]}]}\n")
  roomscan_expect_failure(cli_render_shapes_bad_cylinder 1 "bad_cylinder.json': cylinders.0.: radius must be > 0"
    render ${SAMPLE} --planes ${SHAPES_DIR}/bad_cylinder.json -o ${SHAPES_DIR}/bad_cylinder.png)
endif()
