# SPDX-License-Identifier: BSD-3-Clause
# The Python module `roomscan` (pybind11) over the library's classes, its pytest suite and its install rule.
# Included by the top-level CMakeLists.txt after the modules and apps, so roomscan::* targets exist here.

# Debian's /usr/bin/python3 holds numpy, pytest and dask (a pyenv python3 first on PATH may have none of them):
# build and test against it unless the caller chose an interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the roomscan module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development QUIET)
if(Python3_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pybind11; print(pybind11.get_cmake_dir())"
                  OUTPUT_VARIABLE ROOMSCAN_PYBIND11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  find_package(pybind11 CONFIG QUIET HINTS ${ROOMSCAN_PYBIND11_DIR})
endif()

# An extension built with ASan cannot be loaded by a python3 that is not: off under ROOMSCAN_SANITIZE.
if(Python3_FOUND AND pybind11_FOUND AND NOT ROOMSCAN_SANITIZE AND TARGET roomscan_segmentation
   AND TARGET roomscan_filters AND TARGET roomscan_sim AND TARGET roomscan_registration
   AND TARGET roomscan_mapping)
  set(ROOMSCAN_PYTHON_DEFAULT ON)
else()
  set(ROOMSCAN_PYTHON_DEFAULT OFF)
endif()
option(ROOMSCAN_BUILD_PYTHON "Build the Python module roomscan (pybind11)" ${ROOMSCAN_PYTHON_DEFAULT})
if(NOT ROOMSCAN_BUILD_PYTHON)
  return()
endif()
if(ROOMSCAN_SANITIZE)
  message(STATUS "roomscan: the Python module is not built with ROOMSCAN_SANITIZE (a sanitized extension does not "
                 "load into a plain python3)")
  return()
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "ROOMSCAN_BUILD_PYTHON needs Python3 (Interpreter, Development) and pybind11 "
                      "(Debian: python3-dev pybind11-dev python3-pybind11)")
endif()

set(ROOMSCAN_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/roomscan)

# The bindings only: the planes document, the viewpoint resolution and the up settings are the library's, the same
# functions `roomscan extract --planes` calls, so the module writes what the tool writes.
file(GLOB ROOMSCAN_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(roomscan_python MODULE NO_EXTRAS ${ROOMSCAN_PYTHON_SOURCES})
target_include_directories(roomscan_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(roomscan_python PRIVATE roomscan::core roomscan::segmentation roomscan::filters roomscan::sim
                                              roomscan::registration roomscan::mapping)
set_target_properties(roomscan_python PROPERTIES OUTPUT_NAME _roomscan LIBRARY_OUTPUT_DIRECTORY
                                                 ${ROOMSCAN_PYTHON_PACKAGE_DIR})
roomscan_set_warnings(roomscan_python)

# The pure-Python part of the package next to the extension, so PYTHONPATH=build/python finds both.
file(GLOB ROOMSCAN_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/roomscan/*.py)
foreach(file ${ROOMSCAN_PYTHON_FILES})
  get_filename_component(name ${file} NAME)
  add_custom_command(TARGET roomscan_python POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${file} ${ROOMSCAN_PYTHON_PACKAGE_DIR}/${name})
endforeach()

# Installed under the prefix where that interpreter looks for packages: lib/python3.X/dist-packages on Debian (its
# python3 searches /usr/local/lib/python3.X/dist-packages and /usr/lib/python3.X/dist-packages), else the
# posix_prefix scheme's lib/python3.X/site-packages.
execute_process(COMMAND ${Python3_EXECUTABLE} -c
                        "import sysconfig; v = sysconfig.get_python_version(); \
print(f'lib/python{v}/dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else \
sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '.', 'base': '.'}))"
                OUTPUT_VARIABLE ROOMSCAN_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(ROOMSCAN_PYTHON_INSTALL_DIR ${ROOMSCAN_PYTHON_SITE} CACHE PATH
    "Where cmake --install puts the roomscan package, relative to CMAKE_INSTALL_PREFIX")
# (component python: `cmake --install BUILD --component python` installs the package alone; it links the roomscan
# libraries statically and needs only PCL's shared libraries at run time.)
install(TARGETS roomscan_python LIBRARY DESTINATION ${ROOMSCAN_PYTHON_INSTALL_DIR}/roomscan COMPONENT python)
install(FILES ${ROOMSCAN_PYTHON_FILES} DESTINATION ${ROOMSCAN_PYTHON_INSTALL_DIR}/roomscan COMPONENT python)

if(ROOMSCAN_BUILD_TESTS AND TARGET roomscan)
  enable_testing() # (the top level enables it only after this folder)
  # One ctest entry per test file, so a failure names its topic; the tool's path comes from here.
  file(GLOB ROOMSCAN_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${ROOMSCAN_PYTHON_TESTS})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python_${test_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python_${test_name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ROOMSCAN_TOOL=$<TARGET_FILE:roomscan>;ROOMSCAN_SOURCE_DIR=${PROJECT_SOURCE_DIR};ROOMSCAN_BUILD_DIR=${PROJECT_BINARY_DIR};ROOMSCAN_PYTHON_INSTALL_DIR=${ROOMSCAN_PYTHON_INSTALL_DIR};CMAKE_COMMAND=${CMAKE_COMMAND};OMP_NUM_THREADS=1"
      TIMEOUT 120)
  endforeach()
endif()
