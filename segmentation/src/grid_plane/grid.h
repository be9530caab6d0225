// SPDX-License-Identifier: BSD-3-Clause
// Step 1 of the extraction: the grid. The points come grouped by cell (GridCells, filled by the caller); CellGrid
// is what every later step reads of them.
#pragma once

#include "cell_bricks.h"

#include <roomscan/segmentation/grid_plane_core.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace roomscan {
namespace grid_plane {

/** The points in cell order, their cells and the cells' neighbourhoods, the sensor position and the thread count. */
struct CellGrid
{
  CellGrid(const std::vector<Eigen::Vector3f>& sorted_points, const GridCells& cells, const Eigen::Vector3f& sensor,
           int thread_count)
    : points(sorted_points),
      keys(cells.keys()),
      start(cells.start()),
      bricks(cells.keys()),
      viewpoint(sensor),
      cell_size(cells.cellSize()),
      threads(thread_count)
  {}

  int cells() const { return static_cast<int>(keys.size()); }
  /** The points of cell c are points[start[c], start[c + 1]). */
  int count(int c) const { return start[c + 1] - start[c]; }
  const Eigen::Vector3f* cellPoints(int c) const { return points.data() + start[c]; }
  /** The occupied cells of the 3 x 3 x 3 block around cell c (c included); returns how many. */
  int neighbourhood(int c, int out[27]) const { return bricks.neighbourhood(keys[c], out); }
  /** The centre of cell c. */
  Eigen::Vector3f centre(int c) const
  {
    return (unpackKey(keys[c]).cast<float>() + Eigen::Vector3f::Constant(0.5f)) * cell_size;
  }

  const std::vector<Eigen::Vector3f>& points;
  const std::vector<std::uint64_t>& keys;
  const std::vector<int>& start;
  const CellBricks bricks;
  const Eigen::Vector3f viewpoint;
  const float cell_size;
  const int threads;
};

} // namespace grid_plane
} // namespace roomscan
