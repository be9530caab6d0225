// SPDX-License-Identifier: BSD-3-Clause
// Step 7 of the extraction, only for points that show a depth camera's quantization (depth_quantization.h): an
// oblique surface that the quantization cut into slabs, one depth level each, joined into one plane again.
#pragma once

#include "depth_quantization.h"
#include "grid.h"

#include <roomscan/plane.h>

#include <vector>

namespace roomscan {
namespace grid_plane {

/** Step 7: joins the planes that are slabs of one surface. A slab faces the camera (its normal within a few degrees
  * of the depth axis); two slabs are neighbours when they lie one depth level apart (half to one and a half of the
  * level spacing at their depth) and have neighbouring support cells. A chain of neighbours becomes one plane, fitted
  * by PCA to all their points, when its rms stays under 0.8 level spacings at the deepest slab: a staircase under a
  * plane has 0.29, and a Kinect's own depth noise at range is about half a spacing (4 cm at 5 m), so 0.8 is the two
  * together with room for the camera's depth distortion. A chain that no plane explains gives up, one at a time,
  * the slab without which the rest fits best (a door leaf recessed behind its wall); the slabs given up are joined
  * among themselves the same way. The planes stay sorted by inlier count with ids renumbered.
  * \param[in,out] planes the planes of step 6 (inliers are positions into grid.points)
  * \param[out] widest_band the widest band [m] a plane keeps its points in: params.inlier_distance, or two level
  *   spacings at the deepest slab of a joined plane when that is wider
  * \return how many slabs were joined to others */
int mergeDepthSlabs(const CellGrid& grid, const DepthQuantization& quant, const GridPlaneParams& params,
                    std::vector<Plane>& planes, float& widest_band);

} // namespace grid_plane
} // namespace roomscan
