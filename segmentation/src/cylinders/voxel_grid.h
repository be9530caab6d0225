// SPDX-License-Identifier: BSD-3-Clause
// Points by cubic voxel with each voxel's occupied neighbours, built once and shared by the cylinder stages.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace roomscan::cylinders {

/** \brief The finite points of a subset (ascending indices, no repeats) by voxel of edge `size`. Voxels are
  * numbered in the order of their first point; each knows its points (ascending) and the occupied voxels of the 27
  * around it (itself included), in the order dx, dy, dz = -1..1, so queries need no lookups. */
class VoxelGrid
{
public:
  VoxelGrid(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& subset, float size);

  /** \brief Number of occupied voxels. */
  std::size_t size() const { return member_begin_.size() - 1; }

  /** \brief The voxel of point i (an index into the points), -1 when it is not in the grid. */
  int voxelOf(int i) const { return voxel_of_[i]; }

  /** \brief The points of voxel v, ascending: [first, last). */
  const int* membersBegin(int v) const { return members_.data() + member_begin_[v]; }
  const int* membersEnd(int v) const { return members_.data() + member_begin_[v + 1]; }
  std::size_t memberCount(int v) const { return member_begin_[v + 1] - member_begin_[v]; }

  /** \brief The occupied voxels around v (v itself included): [first, last). */
  const int* neighboursBegin(int v) const { return neighbours_.data() + neighbour_begin_[v]; }
  const int* neighboursEnd(int v) const { return neighbours_.data() + neighbour_begin_[v + 1]; }

private:
  /** Fills neighbours_ and neighbour_begin_ for the voxels of these cells (by number). */
  void findNeighbours(const std::vector<Eigen::Vector3i>& cells);

  std::vector<int> voxel_of_;
  std::vector<int> members_;
  std::vector<std::size_t> member_begin_;
  std::vector<int> neighbours_;
  std::vector<std::size_t> neighbour_begin_;
};

/** \brief Connected clusters of the grid's voxels (26-neighbourhood): each cluster's points ascending, the
  * clusters in order of their first point; clusters of fewer than min_points are dropped. */
std::vector<std::vector<int>> clusterVoxels(const VoxelGrid& grid, int min_points);

/** \brief The largest connected piece of `subset` (ascending indices of points in the grid): voxels holding a
  * point of the subset, joined when they touch. Of equal pieces the one with the lowest first point. */
std::vector<int> largestConnectedPiece(const VoxelGrid& grid, const std::vector<int>& subset);

} // namespace roomscan::cylinders
