# SPDX-License-Identifier: BSD-3-Clause
# roomscan::io, the device stack (codecs, transports, assembler, grabber): every src/*.cpp of this folder.
file(GLOB ROOMSCAN_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
roomscan_add_module(io SOURCES ${ROOMSCAN_IO_SOURCES} DEPS roomscan::core Threads::Threads)
