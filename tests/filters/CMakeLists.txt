# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/filters/test_*.cpp, linked against roomscan::filters.
file(GLOB ROOMSCAN_FILTERS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${ROOMSCAN_FILTERS_TESTS})
  get_filename_component(name ${source} NAME_WE)
  roomscan_add_test(${name} ${source} LIBS roomscan::filters)
endforeach()
