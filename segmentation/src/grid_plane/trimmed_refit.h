// SPDX-License-Identifier: BSD-3-Clause
// Part of step 6 (planes): the trimmed refit of a plane from its own points.
#pragma once

#include "grid.h"
#include "moments.h"

#include <roomscan/plane.h>

#include <vector>

namespace roomscan {
namespace grid_plane {

/** Drops the points farther than max(3 sigma, inlier_distance / 4) from the plane (sigma from the median absolute
  * residual), and, where the plane is seen at grazing incidence, those farther off it than the range noise allows
  * (GridPlaneParams::ray_noise_factor), and fits the plane again, so that the rims of thin slabs (the edges of a desk
  * top lie within inlier_distance of it) and stray border points do not tilt or shift it.
  * \param[in] all the moments of all of pl's points
  * \param[in] cells pl's support cells
  * \param[in,out] pl its inliers are positions into grid.points; on return the kept ones, and the refitted plane
  * \param original scratch */
void trimmedRefit(const CellGrid& grid, const Moments& all, const std::vector<int>& cells, const GridPlaneParams& p,
                  float noise_sigma, Plane& pl, std::vector<pcl::index_t>& original);

} // namespace grid_plane
} // namespace roomscan
