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

/** The rectangle, box, rms and outline of pl from its inliers within params.inlier_distance of it (the others are
  * dropped), and its normal oriented towards the sensor. pl's normal, d, centroid and axes are set. */
void boundPlane(const CellGrid& grid, const GridPlaneParams& params, Plane& pl);

} // namespace grid_plane
} // namespace roomscan
