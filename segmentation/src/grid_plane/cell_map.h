// SPDX-License-Identifier: BSD-3-Clause
// CellMap: the hash map from cell key to cell number that the grid and its bricks use.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace roomscan {
namespace grid_plane {

/** Open-addressing hash map from cell key to cell index (linear probing, power-of-two capacity). */
class CellMap
{
public:
  explicit CellMap(std::size_t expected)
  {
    std::size_t cap = 64;
    while (cap < 2 * expected)
      cap <<= 1;
    keys_.assign(cap, kEmpty);
    vals_.assign(cap, -1);
    mask_ = cap - 1;
    shift_ = 64 - bits(cap);
  }
  /** Index of key, inserting next_index when absent. */
  int findOrInsert(std::uint64_t key, int next_index)
  {
    if (2 * (size_ + 1) > keys_.size())
      grow();
    std::size_t h = slot(key);
    while (true) {
      if (keys_[h] == key)
        return vals_[h];
      if (keys_[h] == kEmpty) {
        keys_[h] = key;
        vals_[h] = next_index;
        ++size_;
        return next_index;
      }
      h = (h + 1) & mask_;
    }
  }
  int find(std::uint64_t key) const
  {
    std::size_t h = slot(key);
    while (true) {
      if (keys_[h] == key)
        return vals_[h];
      if (keys_[h] == kEmpty)
        return -1;
      h = (h + 1) & mask_;
    }
  }

private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  static int bits(std::size_t cap) // log2 of a power of two
  {
    int b = 0;
    while ((std::size_t(1) << b) < cap)
      ++b;
    return b;
  }
  /** Fibonacci hashing: the top bits of key times 2^64 / golden ratio (one multiplication). */
  std::size_t slot(std::uint64_t key) const
  {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void grow()
  {
    std::vector<std::uint64_t> k = std::move(keys_);
    std::vector<int> v = std::move(vals_);
    keys_.assign(k.size() * 2, kEmpty);
    vals_.assign(k.size() * 2, -1);
    mask_ = keys_.size() - 1;
    shift_ = 64 - bits(keys_.size());
    size_ = 0;
    for (std::size_t i = 0; i < k.size(); ++i)
      if (k[i] != kEmpty)
        findOrInsert(k[i], v[i]);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<int> vals_;
  std::size_t mask_ = 0, size_ = 0;
  int shift_ = 64;
};

} // namespace grid_plane
} // namespace roomscan
