# SPDX-License-Identifier: BSD-3-Clause
# roomscan::render: the VTK off-screen renderer, a target of its own so the rest of roomscan never links VTK.
find_package(X11 REQUIRED)  # XOpenDisplay: detect a missing display before VTK would abort
roomscan_add_module(render
  SOURCES src/offscreen_renderer.cpp
  DEPS roomscan::core ${PCL_VISUALIZATION_LIBRARIES})
target_include_directories(roomscan_render SYSTEM PRIVATE ${X11_INCLUDE_DIR})
target_link_libraries(roomscan_render PRIVATE ${X11_X11_LIB})
# Lets the tool and users know the renderer is there (`roomscan render` without it explains how to enable it).
target_compile_definitions(roomscan_render PUBLIC ROOMSCAN_HAVE_RENDER)
