// SPDX-License-Identifier: BSD-3-Clause
// The voxel grid of the cylinder stages, its clusters, and the largest connected piece of a subset.
#include "cylinders/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace roomscan::cylinders {

namespace {

/** 21 bits per axis: +-1M voxels, far beyond any scan at centimetre voxels. */
std::uint64_t
keyOf(const Eigen::Vector3i& c)
{
  const auto part = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFu; };
  return (part(c.x()) << 42) | (part(c.y()) << 21) | part(c.z());
}

Eigen::Vector3i
cellOf(const Eigen::Vector3f& p, float size)
{
  return {static_cast<int>(std::floor(p.x() / size)), static_cast<int>(std::floor(p.y() / size)),
          static_cast<int>(std::floor(p.z() / size))};
}

/** Voxel key to voxel number by linear probing, at most half full: it grows as voxels come, so that it stays as
  * small as the voxels (its probes then hit the cache; the points of a sweep come voxel after voxel). */
class VoxelTable
{
public:
  VoxelTable() { slots_.assign(1024, Slot{}); }

  /** \return the number of key, which becomes `value` when the key is new */
  int insert(std::uint64_t key, int value)
  {
    Slot& slot = slots_[probe(key)];
    if (slot.key == key)
      return slot.value;
    slot = Slot{key, value};
    if (2 * ++used_ > slots_.size())
      grow();
    return value;
  }

private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0}; ///< no key has all 64 bits set (keys use 63)
  struct Slot
  {
    std::uint64_t key = kEmpty;
    int value = -1;
  };

  /** The slot holding key, or the empty one where it would go. */
  std::size_t probe(std::uint64_t key) const
  {
    const std::size_t mask = slots_.size() - 1;
    std::size_t at = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 32) & mask;
    while (slots_[at].key != kEmpty && slots_[at].key != key)
      at = (at + 1) & mask;
    return at;
  }

  void grow()
  {
    std::vector<Slot> old(2 * slots_.size());
    old.swap(slots_);
    for (const Slot& s : old)
      if (s.key != kEmpty)
        slots_[probe(s.key)] = s;
  }

  std::vector<Slot> slots_;
  std::size_t used_ = 0;
};

} // namespace

VoxelGrid::VoxelGrid(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& subset, float size)
  : voxel_of_(points.size(), -1)
{
  // Voxels numbered as their first point comes, through an open-addressing table of keys (a std::unordered_map
  // of point lists cost more than all the stages that use the grid).
  VoxelTable table;
  std::vector<Eigen::Vector3i> cells;
  std::vector<std::size_t> counts;
  for (const int i : subset) {
    if (!points[i].allFinite())
      continue;
    const Eigen::Vector3i c = cellOf(points[i], size);
    const int v = table.insert(keyOf(c), static_cast<int>(cells.size()));
    if (v == static_cast<int>(cells.size())) {
      cells.push_back(c);
      counts.push_back(0);
    }
    voxel_of_[i] = v;
    ++counts[v];
  }
  member_begin_.assign(cells.size() + 1, 0);
  for (std::size_t v = 0; v < cells.size(); ++v)
    member_begin_[v + 1] = member_begin_[v] + counts[v];
  members_.resize(member_begin_.back());
  std::vector<std::size_t> next(member_begin_.begin(), member_begin_.end() - 1);
  for (const int i : subset)
    if (voxel_of_[i] >= 0)
      members_[next[voxel_of_[i]]++] = i;
  findNeighbours(cells);
}

void
VoxelGrid::findNeighbours(const std::vector<Eigen::Vector3i>& cells)
{
  // In key order (x, then y, then z) the voxels at an offset (dx, dy, -1..1) from each voxel come in key order too,
  // so one cursor per (dx, dy) walks the sorted keys once: no lookups, sequential memory.
  std::vector<std::uint64_t> keys(cells.size());
  std::vector<int> by_key(cells.size());
  for (std::size_t v = 0; v < cells.size(); ++v) {
    keys[v] = keyOf(cells[v]);
    by_key[v] = static_cast<int>(v);
  }
  std::sort(by_key.begin(), by_key.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  constexpr int kMost = 27;
  std::vector<int> found(cells.size() * kMost);
  std::vector<int> count(cells.size(), 0);
  std::size_t cursor[9] = {};
  for (const int v : by_key) {
    for (int dx = -1, slot = 0; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy, ++slot) {
        const std::uint64_t lowest = keyOf(cells[v] + Eigen::Vector3i(dx, dy, -1));
        std::size_t& at = cursor[slot];
        while (at < by_key.size() && keys[by_key[at]] < lowest)
          ++at;
        for (std::size_t k = at; k < by_key.size() && keys[by_key[k]] <= lowest + 2; ++k)
          found[v * kMost + count[v]++] = by_key[k];
      }
  }
  neighbour_begin_.assign(cells.size() + 1, 0);
  for (std::size_t v = 0; v < cells.size(); ++v)
    neighbour_begin_[v + 1] = neighbour_begin_[v] + static_cast<std::size_t>(count[v]);
  neighbours_.resize(neighbour_begin_.back());
  for (std::size_t v = 0; v < cells.size(); ++v)
    std::copy(found.begin() + v * kMost, found.begin() + v * kMost + count[v],
              neighbours_.begin() + neighbour_begin_[v]);
}

std::vector<std::vector<int>>
clusterVoxels(const VoxelGrid& grid, int min_points)
{
  std::vector<char> visited(grid.size(), 0);
  std::vector<std::vector<int>> clusters;
  std::vector<int> queue;
  for (std::size_t seed = 0; seed < grid.size(); ++seed) {
    if (visited[seed])
      continue;
    std::vector<int> cluster;
    queue.assign(1, static_cast<int>(seed));
    visited[seed] = 1;
    while (!queue.empty()) {
      const int v = queue.back();
      queue.pop_back();
      cluster.insert(cluster.end(), grid.membersBegin(v), grid.membersEnd(v));
      for (const int* n = grid.neighboursBegin(v); n != grid.neighboursEnd(v); ++n)
        if (!visited[*n]) {
          visited[*n] = 1;
          queue.push_back(*n);
        }
    }
    if (static_cast<int>(cluster.size()) < min_points)
      continue;
    std::sort(cluster.begin(), cluster.end());
    clusters.push_back(std::move(cluster));
  }
  return clusters;
}

std::vector<int>
largestConnectedPiece(const VoxelGrid& grid, const std::vector<int>& subset)
{
  // Per occupied voxel: how many subset points it holds; then the pieces, numbered by their first point.
  std::vector<int> count(grid.size(), 0);
  for (const int i : subset)
    ++count[grid.voxelOf(i)];
  std::vector<int> piece_of(grid.size(), -1);
  std::vector<int> queue;
  int best = -1, pieces = 0;
  std::size_t best_size = 0;
  for (const int i : subset) {
    const int start = grid.voxelOf(i);
    if (piece_of[start] >= 0)
      continue;
    const int id = pieces++;
    std::size_t size = 0;
    queue.assign(1, start);
    piece_of[start] = id;
    while (!queue.empty()) {
      const int v = queue.back();
      queue.pop_back();
      size += static_cast<std::size_t>(count[v]);
      for (const int* n = grid.neighboursBegin(v); n != grid.neighboursEnd(v); ++n)
        if (count[*n] > 0 && piece_of[*n] < 0) {
          piece_of[*n] = id;
          queue.push_back(*n);
        }
    }
    if (size > best_size) {
      best_size = size;
      best = id;
    }
  }
  std::vector<int> piece;
  piece.reserve(best_size);
  for (const int i : subset)
    if (piece_of[grid.voxelOf(i)] == best)
      piece.push_back(i);
  return piece;
}

} // namespace roomscan::cylinders
