// SPDX-License-Identifier: BSD-3-Clause
// GridCells: numbers the occupied cells of the grid and sorts the points into cell order (step 1).
#include "cell_map.h"
#include "grid_keys.h"

#include <roomscan/segmentation/grid_plane_core.h>
#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace roomscan {

using grid_plane::CellMap;
using grid_plane::kKeyLimit;
using grid_plane::packKey;

/** One stream of points being keyed: its own cells (numbered in the order of first appearance in it) and counts. */
struct GridCells::Stream
{
  Stream(float cell_size, std::size_t expected)
    : inv(1.0f / cell_size), map(expected / 32 + 16) // grows as needed; small enough to stay in cache
  {}
  void assign(const Eigen::Vector3f* points, int n, int* cell);

  float inv;
  CellMap map;
  std::vector<std::uint64_t> keys;
  std::vector<int> count; // points per cell (counted in runs of one cell); in order(): first position
  int outside = 0;        // points outside the key range
  std::uint64_t last_key = ~std::uint64_t(0);
  int last_cell = -1, run_length = 0; // the run of consecutive points in one cell
  int last_x = 0, last_y = 0, last_z = 0;
  bool has_last = false; // last_x.. hold the cell of the point before (a valid one)
};

void
GridCells::Stream::assign(const Eigen::Vector3f* points, int n, int* cell)
{
  // One point: its cell from its integer cell coordinates (valid: within 2^20 cells of the origin); a valid one
  // becomes the point before the next.
  auto keyPoint = [&](int i, bool valid, std::int64_t kx, std::int64_t ky, std::int64_t kz) {
    if (!valid) {
      cell[i] = -1;
      ++outside;
      return;
    }
    last_x = static_cast<int>(kx);
    last_y = static_cast<int>(ky);
    last_z = static_cast<int>(kz);
    has_last = true;
    const std::uint64_t key = packKey(kx, ky, kz);
    if (key != last_key) { // consecutive points of a scan line mostly share a cell
      if (last_cell >= 0)
        count[last_cell] += run_length;
      run_length = 0;
      const int next = static_cast<int>(keys.size());
      last_cell = map.findOrInsert(key, next);
      if (last_cell == next) {
        keys.push_back(key);
        count.push_back(0);
      }
      last_key = key;
    }
    ++run_length;
    cell[i] = last_cell;
  };
  // Four points at a time: when all four are valid and in the cell of the point before, they only extend the run.
  int i = 0;
  const float* f = n > 0 ? points[0].data() : nullptr;
  for (; i + 4 <= n; i += 4) {
    const std::int32_t last[3] = {last_x, last_y, last_z};
    std::int32_t k[3][4];
    int same = 0;
    const int valid = kernels::simd::cellCoords4(f + 3 * i, inv, kKeyLimit, last, k, same);
    const int unchanged = same & (has_last ? 0xF : 0xE); // lane 0 compares with the point before the four
    if (unchanged == 0xF) {
      std::fill(cell + i, cell + i + 4, last_cell);
      run_length += 4;
      continue;
    }
    for (int l = 0; l < 4; ++l) {
      if ((unchanged >> l) & 1) { // in the cell of the (valid) point before it
        ++run_length;
        cell[i + l] = last_cell;
        continue;
      }
      keyPoint(i + l, (valid >> l) & 1, k[0][l], k[1][l], k[2][l]);
    }
  }
  for (; i < n; ++i) {
    const float gx = points[i].x() * inv, gy = points[i].y() * inv, gz = points[i].z() * inv;
    const bool valid = std::abs(gx) < kKeyLimit && std::abs(gy) < kKeyLimit && std::abs(gz) < kKeyLimit;
    keyPoint(i, valid, valid ? kernels::scalar::floorToInt(gx) : 0, valid ? kernels::scalar::floorToInt(gy) : 0,
             valid ? kernels::scalar::floorToInt(gz) : 0);
  }
}

GridCells::GridCells(float cell_size, std::size_t expected_points, int streams) : cell_size_(cell_size)
{
  if (streams < 1)
    throw std::invalid_argument("GridCells: streams must be >= 1, got " + std::to_string(streams));
  for (int j = 0; j < streams; ++j)
    streams_.push_back(std::make_unique<Stream>(cell_size, expected_points / static_cast<std::size_t>(streams)));
}

GridCells::~GridCells() = default;

void
GridCells::assign(int stream, const Eigen::Vector3f* points, int n, int* cell)
{
  if (ordered_ || stream < 0 || stream >= static_cast<int>(streams_.size()))
    throw std::logic_error("GridCells::assign: no stream " + std::to_string(stream) + " (or already ordered)");
  streams_[static_cast<std::size_t>(stream)]->assign(points, n, cell);
}

void
GridCells::order(int* cell, const std::vector<int>& begin, int threads)
{
  const int stream_count = static_cast<int>(streams_.size());
  if (ordered_ || static_cast<int>(begin.size()) != stream_count + 1)
    throw std::logic_error("GridCells::order: needs the begin of every stream and its end, once");
  ordered_ = true;
  (void)threads;
  for (auto& st : streams_)
    if (st->last_cell >= 0)
      st->count[st->last_cell] += st->run_length;
  // Global numbers: the first stream's cells keep theirs, the others' new cells follow in stream order.
  CellMap& map = streams_[0]->map; // (needed only to join the streams; freed with them below)
  keys_ = std::move(streams_[0]->keys);
  std::vector<std::vector<int>> global(stream_count); // cell number of every cell of stream j (j > 0)
  for (int j = 1; j < stream_count; ++j) {
    const Stream& st = *streams_[j];
    global[j].resize(st.keys.size());
    for (std::size_t l = 0; l < st.keys.size(); ++l) {
      const int next = size();
      global[j][l] = map.findOrInsert(st.keys[l], next);
      if (global[j][l] == next)
        keys_.push_back(st.keys[l]);
    }
  }
  auto globalOf = [&](int j, std::size_t l) { return j == 0 ? static_cast<int>(l) : global[j][l]; };
  const int cell_count = size();
  start_.assign(static_cast<std::size_t>(cell_count) + 1, 0);
  for (int j = 0; j < stream_count; ++j)
    for (std::size_t l = 0; l < streams_[j]->count.size(); ++l)
      start_[globalOf(j, l) + 1] += streams_[j]->count[l];
  std::partial_sum(start_.begin(), start_.end(), start_.begin());
  // Counting sort: the first position of each stream's points in each cell, then of its points outside the range.
  std::vector<int> fill(start_.begin(), start_.end() - 1), tail(stream_count);
  int outside = start_[cell_count];
  for (int j = 0; j < stream_count; ++j) {
    Stream& st = *streams_[j];
    for (std::size_t l = 0; l < st.count.size(); ++l) {
      int& f = fill[globalOf(j, l)];
      const int n = st.count[l];
      st.count[l] = f;
      f += n;
    }
    tail[j] = outside;
    outside += st.outside;
  }
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < stream_count; ++j) {
    std::vector<int>& next = streams_[j]->count;
    int t = tail[j];
    for (int i = begin[j]; i < begin[j + 1]; ++i)
      cell[i] = cell[i] >= 0 ? next[cell[i]]++ : t++;
  }
  streams_.clear();
}

} // namespace roomscan
