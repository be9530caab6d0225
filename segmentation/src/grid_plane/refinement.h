// SPDX-License-Identifier: BSD-3-Clause
// Step 4 of the extraction: refinement. Each point of a region cell or of a cell bordering a region goes to the
// nearest plane among the regions of its cell and its neighbours, when within inlier_distance. Between passes the
// region planes are refitted from their unambiguous points, and regions whose plane explains its points no better
// than their neighbours' planes give them up (see GridPlaneParams::min_plane_gain).
#pragma once

#include "cell_fitting.h"
#include "grid.h"
#include "region_growing.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace roomscan {
namespace grid_plane {

/** The regions after refinement, and what the visibility merge and the planes need of their points. */
struct RefinedRegions
{
  std::vector<PlaneFit> planes;                      ///< plane of every region (not ok: dropped)
  std::vector<Moments> clear;                        ///< moments of its unambiguous points (its plane's)
  std::vector<Moments> all;                          ///< moments of all its points
  std::vector<std::vector<Eigen::Vector3f>> samples; ///< centroid of its points in each cell that holds some
  std::vector<std::vector<int>> support;             ///< the cells where it holds at least half a cell's minimum
  std::size_t weak_regions = 0;                      ///< regions given up between passes
};

/** Step 4: labels every point with its region (label[position], -1 for none) and sums the regions' points.
  * \param[in] planes the regions' planes from their cells (regionPlanes())
  * \param[in] cells the cell planes; read only without refinement (params.refine false), when a point belongs to its
  *   cell's region if it is an inlier of the cell's plane
  * \param[in] params the parameters of step 2 (widened to the noise) */
RefinedRegions refineRegions(const CellGrid& grid, const Regions& regions, std::vector<PlaneFit> planes,
                             const std::vector<CellResult>& cells, const GridPlaneParams& params, float noise_sigma,
                             std::vector<int>& label);

} // namespace grid_plane
} // namespace roomscan
