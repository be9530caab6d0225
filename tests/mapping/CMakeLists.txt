# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/mapping/test_*.cpp, linked against roomscan::mapping (and roomscan::sim: the known-answer
# walks come from the virtual scanner).
file(GLOB ROOMSCAN_MAPPING_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${ROOMSCAN_MAPPING_TESTS})
  get_filename_component(name ${source} NAME_WE)
  roomscan_add_test(${name} ${source} LIBS roomscan::mapping roomscan::sim)
endforeach()
