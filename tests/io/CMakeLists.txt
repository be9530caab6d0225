# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/io/test_*.cpp, linked against roomscan::io and roomscan::sim: the simulator's device
# streams feed the real parsers, assembler and grabber.
file(GLOB ROOMSCAN_IO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${ROOMSCAN_IO_TESTS})
  get_filename_component(name ${source} NAME_WE)
  roomscan_add_test(${name} ${source} LIBS roomscan::io roomscan::sim)
endforeach()
