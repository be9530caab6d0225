# SPDX-License-Identifier: BSD-3-Clause
# roomscan::filters: every src/*.cpp of this folder (explicit instantiations live there).
file(GLOB ROOMSCAN_FILTERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
roomscan_add_module(filters SOURCES ${ROOMSCAN_FILTERS_SOURCES} DEPS roomscan::core ${PCL_FILTERS_LIBRARIES})
