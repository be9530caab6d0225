# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/sim/test_*.cpp, linked against roomscan::sim.
file(GLOB ROOMSCAN_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${ROOMSCAN_SIM_TESTS})
  get_filename_component(name ${source} NAME_WE)
  roomscan_add_test(${name} ${source} LIBS roomscan::sim)
endforeach()
