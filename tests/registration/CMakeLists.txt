# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/registration/test_*.cpp, linked against roomscan::registration (and roomscan::sim: the
# known-answer sweeps come from the virtual scanner).
file(GLOB ROOMSCAN_REGISTRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${ROOMSCAN_REGISTRATION_TESTS})
  get_filename_component(name ${source} NAME_WE)
  roomscan_add_test(${name} ${source} LIBS roomscan::registration roomscan::sim)
endforeach()
