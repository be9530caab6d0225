// SPDX-License-Identifier: BSD-3-Clause
// A classic CAN frame: the value the CAN transports carry and the tilt unit's codec reads and writes.
#pragma once

// No I/O, no threads, no PCL (the fuzzers compile the codec, which includes this file, alone).
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace roomscan {

constexpr std::uint32_t kCanEffFlag = 0x80000000u; ///< 29-bit identifier (SocketCAN CAN_EFF_FLAG)
constexpr std::uint32_t kCanRtrFlag = 0x40000000u; ///< remote request (CAN_RTR_FLAG)
constexpr std::uint32_t kCanErrFlag = 0x20000000u; ///< error frame (CAN_ERR_FLAG)
constexpr std::uint32_t kCanSffMask = 0x000007FFu; ///< 11-bit identifier mask
constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFu; ///< 29-bit identifier mask

/** \brief A classic CAN frame as SocketCAN's struct can_frame carries it. */
struct CanFrame
{
  std::uint32_t id = 0;               ///< identifier with the kCan*Flag bits, like can_frame::can_id
  std::uint8_t dlc = 0;               ///< payload length 0..8
  std::array<std::uint8_t, 8> data{}; ///< payload; bytes from dlc on are zero in frames the codecs make

  /** \brief Same id, same dlc and the same first dlc payload bytes (bytes past dlc are not compared). */
  bool operator==(const CanFrame& other) const
  {
    if (id != other.id || dlc != other.dlc)
      return false;
    const std::size_t n = std::min<std::size_t>(dlc, 8);
    return std::equal(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(n), other.data.begin());
  }
  bool operator!=(const CanFrame& other) const { return !(*this == other); }
};

} // namespace roomscan
