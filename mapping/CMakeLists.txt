# SPDX-License-Identifier: BSD-3-Clause
# roomscan::mapping: PlaneMap (src/plane_map.cpp, the orchestrator) and its private stages in src/plane_map/ (not
# installed). The global optimization runs on Ceres (Debian libceres-dev), linked privately.
find_package(Ceres REQUIRED)
file(GLOB ROOMSCAN_MAPPING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/plane_map/*.cpp)
roomscan_add_module(mapping SOURCES ${ROOMSCAN_MAPPING_SOURCES} DEPS roomscan::registration)
target_link_libraries(roomscan_mapping PRIVATE Ceres::ceres)
