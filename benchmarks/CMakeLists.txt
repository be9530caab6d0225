# SPDX-License-Identifier: BSD-3-Clause
# Every benchmarks/bench_*.cpp is a Google Benchmark program (build/bin/bench_*); roomscan_bench.cpp,
# when present, is the peer-comparison tool that prints a table (build/bin/roomscan_bench).
find_package(benchmark REQUIRED)
set(ROOMSCAN_BENCH_LIBS roomscan::core)
foreach(module filters segmentation io sim)
  if(TARGET roomscan_${module})
    list(APPEND ROOMSCAN_BENCH_LIBS roomscan::${module})
  endif()
endforeach()
file(GLOB ROOMSCAN_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${ROOMSCAN_BENCHES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ROOMSCAN_BENCH_LIBS} benchmark::benchmark benchmark::benchmark_main)
  roomscan_set_warnings(${name})
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/roomscan_bench.cpp)
  # --registration (registration_*.cpp): roomscan's plane registration against PCL's GICP, ICP and NDT.
  find_package(OpenMP)
  add_executable(roomscan_bench roomscan_bench.cpp registration_bench.cpp registration_peers.cpp registration_real.cpp
                 map_bench.cpp shapes_bench.cpp)
  target_link_libraries(roomscan_bench PRIVATE ${ROOMSCAN_BENCH_LIBS} roomscan::registration roomscan::mapping
                        ${PCL_SEGMENTATION_LIBRARIES} ${PCL_FEATURES_LIBRARIES} ${PCL_REGISTRATION_LIBRARIES}
                        ${PCL_FILTERS_LIBRARIES})
  if(OpenMP_CXX_FOUND)
    target_link_libraries(roomscan_bench PRIVATE OpenMP::OpenMP_CXX)
  endif()
  # --shapes' second peer, CGAL's Efficient RANSAC (header-only in CGAL 5.5). shapes_cgal_peer.cpp is the only
  # translation unit that includes CGAL, in an object library of its own so that CGAL's -frounding-math stays
  # there. Without CGAL the bench prints that its rows are skipped.
  find_package(CGAL QUIET)
  if(CGAL_FOUND)
    add_library(roomscan_bench_cgal OBJECT shapes_cgal_peer.cpp)
    target_link_libraries(roomscan_bench_cgal PRIVATE roomscan::segmentation CGAL::CGAL)
    roomscan_set_warnings(roomscan_bench_cgal)
    target_link_libraries(roomscan_bench PRIVATE roomscan_bench_cgal)
    target_compile_definitions(roomscan_bench PRIVATE ROOMSCAN_HAVE_CGAL)
  else()
    message(STATUS "CGAL not found: roomscan_bench --shapes runs without its two CGAL Efficient_RANSAC rows")
  endif()
  roomscan_set_warnings(roomscan_bench)
endif()
