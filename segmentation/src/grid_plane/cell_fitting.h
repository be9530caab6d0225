// SPDX-License-Identifier: BSD-3-Clause
// Step 2 of the extraction: a plane per cell. RANSAC and PCA in every cell (the paper's step 2), then three
// additions that the measured sensor noise drives: the thresholds widened to the noise, the cell planes refitted
// from the points within the noise, and a plane from the neighbourhood for cells too narrow for their own.
#pragma once

#include "grid.h"
#include "moments.h"

#include <roomscan/segmentation/grid_plane_core.h>

#include <cstdint>
#include <vector>

namespace roomscan {
namespace grid_plane {

/** The plane of one cell. */
struct CellResult
{
  PlaneFit fit;
  int inliers = 0;
  bool narrow = false; ///< no plane: the inliers spread too little across their major axis
};

/** What step 2 gives the later steps. */
struct CellFits
{
  std::vector<CellResult> cells; ///< one per grid cell
  GridPlaneParams params;        ///< the parameters from here on: inlier_distance and merge_angle_deg widened
  float noise_sigma = 0;         ///< measured range noise sigma [m]; 0 when no cell allowed a measurement
};

/** RANSAC (adaptive termination, scored on at most kernels::kScorePoints points) and PCA of the inliers of the
  * points pts[0, n); the random stream is seeded by `stream`. Not ok when the cell is no plane. */
CellResult fitCell(const Eigen::Vector3f* pts, int n, const GridPlaneParams& p, std::uint64_t stream);

/** The moments of a cell's inliers, rebuilt from its fit. */
Moments cellMoments(const CellResult& c);

/** Range noise sigma of the sensor [m], measured on the planar cells facing the viewpoint (0 when none does). */
float estimateNoise(const CellGrid& grid, const std::vector<CellResult>& cells);

/** Step 2: the plane of every cell. params are validated, their cell_size the grid's. */
CellFits fitCells(const CellGrid& grid, const GridPlaneParams& params);

} // namespace grid_plane
} // namespace roomscan
