// SPDX-License-Identifier: BSD-3-Clause
// Step 3 of the extraction: region growing over the 26-neighbourhood (the paper's step 3), seeds in order of
// planarity.
#pragma once

#include "cell_fitting.h"
#include "grid.h"

#include <vector>

namespace roomscan {
namespace grid_plane {

/** Regions of coplanar neighbouring cells. */
struct Regions
{
  std::vector<int> region_of;          ///< region of every cell, -1 for none
  std::vector<std::vector<int>> cells; ///< the cells of every region, in the order they joined it
  int size() const { return static_cast<int>(cells.size()); }
};

/** Grows regions from the planar cells: a neighbour joins when its normal lies within merge_angle_deg of the
  * region's plane and its centroid within merge_distance of it. */
Regions growRegions(const CellGrid& grid, const CellFits& fits);

/** The plane of every region, by PCA over the inliers of its cells (from the cells' moments). */
std::vector<PlaneFit> regionPlanes(const CellFits& fits, const Regions& regions);

} // namespace grid_plane
} // namespace roomscan
