# SPDX-License-Identifier: BSD-3-Clause
# roomscan::sim, the simulator (scenes, ray caster, virtual tilt scanner, device streams): every src/*.cpp of this
# folder. It speaks to the device stack through io's codecs and transports; io never depends on it.
file(GLOB ROOMSCAN_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
roomscan_add_module(sim SOURCES ${ROOMSCAN_SIM_SOURCES} DEPS roomscan::io OpenMP::OpenMP_CXX)
# Scene::builtinPath looks for the built-in scenes in the source tree, then in the installed data directory.
target_compile_definitions(roomscan_sim PRIVATE
  ROOMSCAN_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  ROOMSCAN_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/roomscan")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/roomscan)
