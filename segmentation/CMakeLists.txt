# SPDX-License-Identifier: BSD-3-Clause
# roomscan::segmentation: every src/*.cpp of this folder (explicit instantiations live there).
file(GLOB ROOMSCAN_SEGMENTATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
roomscan_add_module(segmentation SOURCES ${ROOMSCAN_SEGMENTATION_SOURCES} DEPS roomscan::core ${PCL_SEARCH_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES} OpenMP::OpenMP_CXX)
