# SPDX-License-Identifier: BSD-3-Clause
# One place for roomscan's compiler warnings; applied PRIVATE to every roomscan target.
function(roomscan_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor
    -Wno-unused-parameter)  # PCL headers trip -Wunused-parameter in inline code
  if(ROOMSCAN_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12's -Wmaybe-uninitialized gives false positives inside std::regex and boost::signals2 once the
    # sanitizers instrument them; the same code is warning-free in the plain build.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(ROOMSCAN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# Adds a roomscan module library: roomscan_add_module(NAME sources... DEPS deps...)
function(roomscan_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(roomscan_${name} ${ARG_SOURCES})
  add_library(roomscan::${name} ALIAS roomscan_${name})
  set_target_properties(roomscan_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME roomscan_${name})
  target_compile_features(roomscan_${name} PUBLIC cxx_std_17)
  target_include_directories(roomscan_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(roomscan_${name} PUBLIC ${ARG_DEPS})
  roomscan_set_warnings(roomscan_${name})
  install(TARGETS roomscan_${name} EXPORT roomscanTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include AND NOT CMAKE_CURRENT_SOURCE_DIR STREQUAL "${PROJECT_SOURCE_DIR}/src")
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()
