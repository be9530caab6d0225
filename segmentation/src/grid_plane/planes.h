// SPDX-License-Identifier: BSD-3-Clause
// Step 6 of the extraction: planes. The merged groups with at least min_cells support cells (the paper's step 4,
// small-region removal, made after the merge: a wall seen in pieces around a cupboard may consist of pieces that
// are each smaller than min_cells), fitted by PCA over their points, trimmed, bounded and outlined.
#pragma once

#include "grid.h"
#include "refinement.h"
#include "visibility_merge.h"

#include <roomscan/plane.h>

#include <vector>

namespace roomscan {
namespace grid_plane {

/** Step 6: the planes, sorted by inlier count (descending), with ids; their inliers are positions into grid.points.
  * \param[in,out] label the region of every position on entry; the plane of every group on return (-1: none) */
std::vector<Plane> buildPlanes(const CellGrid& grid, const RefinedRegions& refined, const MergedRegions& merged,
                               const GridPlaneParams& params, float noise_sigma, std::vector<int>& label);

} // namespace grid_plane
} // namespace roomscan
