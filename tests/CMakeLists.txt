# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)
include(GoogleTest)

set(ROOMSCAN_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Real scans used by some tests (skipped when absent)")

# roomscan_add_test(<name> <source> [LIBS libs...] [LABELS labels...] [PREFIX test-name-prefix])
function(roomscan_add_test name source)
  cmake_parse_arguments(ARG "" "PREFIX" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROOMSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROOMSCAN_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ROOMSCAN_SHARED_DATA_DIR="${ROOMSCAN_SHARED_DATA_DIR}"
    ROOMSCAN_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/output)
  roomscan_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${ARG_PREFIX}" PROPERTIES LABELS "${ARG_LABELS}")
endfunction()
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/output)

roomscan_add_test(test_point_types core/test_point_types.cpp LIBS roomscan::core)
roomscan_add_test(test_plane core/test_plane.cpp LIBS roomscan::core)
roomscan_add_test(test_plane_labels core/test_plane_labels.cpp LIBS roomscan::core)
roomscan_add_test(test_cloud_io core/test_cloud_io.cpp LIBS roomscan::core)
roomscan_add_test(test_exceptions core/test_exceptions.cpp LIBS roomscan::core)
roomscan_add_test(test_cloud_formats core/test_cloud_formats.cpp LIBS roomscan::core)
roomscan_add_test(test_scan_origin core/test_scan_origin.cpp LIBS roomscan::core)
roomscan_add_test(test_polygon2d core/test_polygon2d.cpp LIBS roomscan::core)
roomscan_add_test(test_up_direction core/test_up_direction.cpp LIBS roomscan::core)
roomscan_add_test(test_sensor_position core/test_sensor_position.cpp LIBS roomscan::core)

foreach(dir filters segmentation registration mapping io sim render)
  if(TARGET roomscan_${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(ROOMSCAN_BUILD_APPS)
  add_subdirectory(apps)
endif()

# The installed package works for a consumer: install to a temporary prefix, build tests/consumer against it.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND} -DROOMSCAN_BINARY_DIR=${PROJECT_BINARY_DIR}
          -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600 LABELS package)
