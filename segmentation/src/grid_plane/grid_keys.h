// SPDX-License-Identifier: BSD-3-Clause
// Integer cell coordinates packed into one 64-bit key (21 bits per axis), and the hash that seeds per-cell
// random streams.
#pragma once

#include <Eigen/Core>

#include <cstdint>

namespace roomscan {
namespace grid_plane {

constexpr int kKeyBits = 21;
constexpr std::int64_t kKeyBias = std::int64_t(1) << (kKeyBits - 1);
constexpr float kKeyLimit = static_cast<float>(kKeyBias - 1); ///< |cell coordinate| must stay below

inline std::uint64_t
packKey(std::int64_t x, std::int64_t y, std::int64_t z)
{
  return (static_cast<std::uint64_t>(x + kKeyBias) << (2 * kKeyBits)) |
         (static_cast<std::uint64_t>(y + kKeyBias) << kKeyBits) | static_cast<std::uint64_t>(z + kKeyBias);
}

inline Eigen::Vector3i
unpackKey(std::uint64_t k)
{
  const std::uint64_t m = (std::uint64_t(1) << kKeyBits) - 1;
  return {static_cast<int>(static_cast<std::int64_t>((k >> (2 * kKeyBits)) & m) - kKeyBias),
          static_cast<int>(static_cast<std::int64_t>((k >> kKeyBits) & m) - kKeyBias),
          static_cast<int>(static_cast<std::int64_t>(k & m) - kKeyBias)};
}

/** SplitMix64's finalizer: a well-mixed 64-bit hash of z. */
inline std::uint64_t
mix64(std::uint64_t z)
{
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

} // namespace grid_plane
} // namespace roomscan
