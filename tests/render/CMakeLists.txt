# SPDX-License-Identifier: BSD-3-Clause
# One executable per tests/render/test_*.cpp, linked against roomscan::render. They open an X display:
# run them under Xvfb (`make test` does: xvfb-run -a ctest; `ctest -R render` picks them by their render. prefix).
# ROOMSCAN_UPDATE_REFERENCES=1 rewrites references/ from the current rendering.
file(GLOB ROOMSCAN_RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/output)
foreach(source ${ROOMSCAN_RENDER_TESTS})
  get_filename_component(name ${source} NAME_WE)
  roomscan_add_test(${name} ${source} LIBS roomscan::render LABELS render PREFIX render.)
endforeach()
