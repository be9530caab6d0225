# SPDX-License-Identifier: BSD-3-Clause
# roomscan::io: every src/*.cpp of this folder (explicit instantiations live there).
file(GLOB ROOMSCAN_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
roomscan_add_module(io SOURCES ${ROOMSCAN_IO_SOURCES} DEPS roomscan::core Threads::Threads OpenMP::OpenMP_CXX)
target_compile_definitions(roomscan_io PRIVATE
  ROOMSCAN_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  ROOMSCAN_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/roomscan")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/roomscan)
