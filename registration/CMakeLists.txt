# SPDX-License-Identifier: BSD-3-Clause
# roomscan::registration: every src/*.cpp of this folder (explicit instantiations live there) and the stages of the
# plane registration in src/plane_registration/ (private: not installed).
file(GLOB ROOMSCAN_REGISTRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/plane_registration/*.cpp)
roomscan_add_module(registration SOURCES ${ROOMSCAN_REGISTRATION_SOURCES}
                    DEPS roomscan::segmentation ${PCL_REGISTRATION_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES})
# FLANN's headers, compiled here for the kd-tree pcl::Registration keeps of roomscan::PointScan, call LZ4.
find_library(ROOMSCAN_LZ4_LIBRARY NAMES lz4)
if(ROOMSCAN_LZ4_LIBRARY)
  target_link_libraries(roomscan_registration PUBLIC ${ROOMSCAN_LZ4_LIBRARY})
endif()
