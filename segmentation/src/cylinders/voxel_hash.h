// SPDX-License-Identifier: BSD-3-Clause
// A hash of the finite points by cubic voxel, for neighbour queries of the cylinder stages.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace roomscan::cylinders {

/** \brief Points by voxel of edge `size`; lookups only, so the map's order never reaches an output. */
class VoxelHash
{
public:
  VoxelHash(const std::vector<Eigen::Vector3f>& points, float size) : size_(size)
  {
    for (std::size_t i = 0; i < points.size(); ++i)
      if (points[i].allFinite())
        cells_[key(cellOf(points[i]))].push_back(static_cast<int>(i));
  }

  /** \brief Only the points of subset (indices into points, kept as such). */
  VoxelHash(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& subset, float size) : size_(size)
  {
    for (const int i : subset)
      if (points[i].allFinite())
        cells_[key(cellOf(points[i]))].push_back(i);
  }

  Eigen::Vector3i cellOf(const Eigen::Vector3f& p) const
  {
    return {static_cast<int>(std::floor(p.x() / size_)), static_cast<int>(std::floor(p.y() / size_)),
            static_cast<int>(std::floor(p.z() / size_))};
  }

  /** \brief The points of a voxel, nullptr when it holds none. */
  const std::vector<int>* find(const Eigen::Vector3i& cell) const
  {
    const auto it = cells_.find(key(cell));
    return it == cells_.end() ? nullptr : &it->second;
  }

  /** \brief Calls f(index) for the points of the 27 voxels around p's; of a voxel holding more than
    * per_voxel points only every k-th, evenly (dense voxels near the sensor then cost no more than far ones). */
  template<typename F>
  void forNeighbours(const Eigen::Vector3f& p, F&& f, std::size_t per_voxel = SIZE_MAX) const
  {
    const Eigen::Vector3i c = cellOf(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (const auto* list = find(c + Eigen::Vector3i(dx, dy, dz))) {
            const std::size_t step = (list->size() + per_voxel - 1) / per_voxel;
            for (std::size_t k = 0; k < list->size(); k += std::max<std::size_t>(1, step))
              f((*list)[k]);
          }
  }

private:
  static std::uint64_t key(const Eigen::Vector3i& c)
  {
    // 21 bits per axis: +-1M voxels, far beyond any scan at centimetre voxels.
    const auto part = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFu; };
    return (part(c.x()) << 42) | (part(c.y()) << 21) | part(c.z());
  }

  float size_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

} // namespace roomscan::cylinders
