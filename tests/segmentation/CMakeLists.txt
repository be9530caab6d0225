# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/segmentation/test_*.cpp, linked against roomscan::segmentation (and roomscan::sim:
# the known-answer scenes come from the virtual scanner).
file(GLOB ROOMSCAN_SEGMENTATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${ROOMSCAN_SEGMENTATION_TESTS})
  get_filename_component(name ${source} NAME_WE)
  set(labels "")
  if(name STREQUAL "test_accuracy")
    set(labels accuracy) # `ctest -L accuracy`: the floors of the evaluation set
  elseif(name STREQUAL "test_auto_up")
    set(labels accuracy)
  endif()
  roomscan_add_test(${name} ${source} LIBS roomscan::segmentation roomscan::io roomscan::sim ${PCL_SEGMENTATION_LIBRARIES}
                    LABELS ${labels})
endforeach()
# The accuracy test shares its sweeps with roomscan_bench.
target_include_directories(test_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
target_include_directories(test_auto_up PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
target_include_directories(test_room_primitives PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
# The cylinder and cuboid tests share the shapes bench's sweeps and scores (benchmarks/shapes_bench.h).
target_include_directories(test_cylinder_segmentation PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
target_include_directories(test_cylinder_golden PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
target_include_directories(test_cuboid_composer PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
# The stages' numerics are tested on their private header.
target_include_directories(test_cylinder_stages PRIVATE ${PROJECT_SOURCE_DIR}/segmentation/src)
