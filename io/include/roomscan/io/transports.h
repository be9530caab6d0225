// SPDX-License-Identifier: BSD-3-Clause
// All transports: serial port and pty, SocketCAN and socketpair CAN, serial and candump replay.
#pragma once

#include <roomscan/io/can_transports.h>
#include <roomscan/io/replay.h>
#include <roomscan/io/serial_port.h>
#include <roomscan/io/transport.h>
