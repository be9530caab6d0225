# SPDX-License-Identifier: BSD-3-Clause
# roomscan::segmentation: every src/*.cpp of this folder (explicit instantiations live there) and the stages of the
# grid plane extractor in src/grid_plane/ (private: not installed).
file(GLOB ROOMSCAN_SEGMENTATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/grid_plane/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/classifier/*.cpp)
roomscan_add_module(segmentation SOURCES ${ROOMSCAN_SEGMENTATION_SOURCES} DEPS roomscan::core ${PCL_SEARCH_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES} OpenMP::OpenMP_CXX)
if(ROOMSCAN_NO_SIMD)
  # PUBLIC: the kernels are inline in impl/grid_plane_kernels.h, which the template bodies include too.
  target_compile_definitions(roomscan_segmentation PUBLIC ROOMSCAN_NO_SIMD)
endif()
