# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/segmentation/test_*.cpp, linked against roomscan::segmentation (and roomscan::io:
# the known-answer scenes come from the virtual scanner).
file(GLOB ROOMSCAN_SEGMENTATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${ROOMSCAN_SEGMENTATION_TESTS})
  get_filename_component(name ${source} NAME_WE)
  roomscan_add_test(${name} ${source} LIBS roomscan::segmentation roomscan::io ${PCL_SEGMENTATION_LIBRARIES})
endforeach()
