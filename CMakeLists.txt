# SPDX-License-Identifier: BSD-3-Clause
# roomscan: room primitives from a tilting 2D laser scanner, on PCL.
cmake_minimum_required(VERSION 3.16)
project(roomscan VERSION 0.1.0 LANGUAGES C CXX)  # C: Debian's VTK needs it (MPI::MPI_C)

option(ROOMSCAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROOMSCAN_BUILD_APPS "Build the roomscan command-line tool and examples" ON)
option(ROOMSCAN_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark)" ON)
option(ROOMSCAN_BUILD_RENDER "Build the VTK off-screen renderer" ON)
option(ROOMSCAN_WERROR "Treat warnings as errors" OFF)
option(ROOMSCAN_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(ROOMSCAN_NO_SIMD "Use the scalar twins of the SSE2 kernels of the plane extractor (same output bits)" OFF)
set(ROOMSCAN_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(roomscanWarnings)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(ROOMSCAN_SANITIZE)
  add_compile_options(-fsanitize=${ROOMSCAN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ROOMSCAN_SANITIZE})
endif()

set(ROOMSCAN_PCL_COMPONENTS common io search kdtree octree sample_consensus features filters segmentation registration)
if(ROOMSCAN_BUILD_RENDER)
  list(APPEND ROOMSCAN_PCL_COMPONENTS visualization)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS ${ROOMSCAN_PCL_COMPONENTS})
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# PCL's flags and include directories (incl. Eigen, Boost, FLANN) for every roomscan target.
add_library(roomscan_pcl INTERFACE)
target_include_directories(roomscan_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_compile_definitions(roomscan_pcl INTERFACE ${PCL_DEFINITIONS})
target_link_libraries(roomscan_pcl INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})
install(TARGETS roomscan_pcl EXPORT roomscanTargets)

configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/roomscan/version.h @ONLY)

add_subdirectory(src)
foreach(module filters segmentation registration mapping io sim)
  file(GLOB module_sources ${PROJECT_SOURCE_DIR}/${module}/src/*.cpp)
  if(module_sources)  # modules appear once they have code
    add_subdirectory(${module})
  endif()
endforeach()
if(ROOMSCAN_BUILD_RENDER AND EXISTS ${PROJECT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
if(ROOMSCAN_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)  # the option ROOMSCAN_BUILD_PYTHON is decided inside
endif()
if(ROOMSCAN_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
if(ROOMSCAN_FUZZ)
  add_subdirectory(fuzz)
endif()
if(ROOMSCAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- CMake package ---------------------------------------------------------------------------
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/roomscan/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roomscan)
set(ROOMSCAN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/roomscan)
install(EXPORT roomscanTargets NAMESPACE roomscan:: DESTINATION ${ROOMSCAN_CMAKE_DIR})
if(TARGET roomscan_mapping)
  set(ROOMSCAN_HAS_MAPPING TRUE)
else()
  set(ROOMSCAN_HAS_MAPPING FALSE)
endif()
configure_package_config_file(cmake/roomscanConfig.cmake.in ${PROJECT_BINARY_DIR}/roomscanConfig.cmake
  INSTALL_DESTINATION ${ROOMSCAN_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/roomscanConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/roomscanConfig.cmake ${PROJECT_BINARY_DIR}/roomscanConfigVersion.cmake
  DESTINATION ${ROOMSCAN_CMAKE_DIR})

# --- format check ----------------------------------------------------------------------------
find_program(CLANG_FORMAT_PROGRAM NAMES clang-format clang-format-14)
if(CLANG_FORMAT_PROGRAM)
  file(GLOB_RECURSE ROOMSCAN_FORMAT_FILES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/include/*.h ${PROJECT_SOURCE_DIR}/src/*.cpp
    ${PROJECT_SOURCE_DIR}/*/include/*.h ${PROJECT_SOURCE_DIR}/*/include/*.hpp ${PROJECT_SOURCE_DIR}/*/src/*.cpp
    ${PROJECT_SOURCE_DIR}/apps/*.cpp ${PROJECT_SOURCE_DIR}/apps/*.h ${PROJECT_SOURCE_DIR}/tests/*.cpp
    ${PROJECT_SOURCE_DIR}/tests/*.h ${PROJECT_SOURCE_DIR}/benchmarks/*.cpp ${PROJECT_SOURCE_DIR}/fuzz/*.cpp)
  list(FILTER ROOMSCAN_FORMAT_FILES EXCLUDE REGEX "/build[^/]*/")
  add_custom_target(format COMMAND ${CLANG_FORMAT_PROGRAM} -i ${ROOMSCAN_FORMAT_FILES})
  add_custom_target(format-check COMMAND ${CLANG_FORMAT_PROGRAM} --dry-run --Werror ${ROOMSCAN_FORMAT_FILES})
endif()
