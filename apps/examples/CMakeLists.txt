# SPDX-License-Identifier: BSD-3-Clause
# Numbered example programs: plain PCL pipeline code to copy. Built here and run by the tests.
foreach(example 01_extract_planes 02_smooth_then_extract 03_grabber_pipeline 04_render)
  if(example STREQUAL "04_render" AND NOT TARGET roomscan_render)
    continue()
  endif()
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE roomscan::segmentation roomscan::filters roomscan::io)
  if(example STREQUAL "04_render")
    target_link_libraries(example_${example} PRIVATE roomscan::render)
  endif()
  roomscan_set_warnings(example_${example})
endforeach()
