// SPDX-License-Identifier: BSD-3-Clause
// Point labels from a plane list (target roomscan::core, no VTK): for plane lists read from JSON, which carry no
// inliers, and for colouring by plane.
#pragma once

#include <roomscan/plane.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <vector>

namespace roomscan {

/** \brief Label of a plane for colouring: its id, or its index in the list when the id is negative. */
inline int
planeColorLabel(const Plane& plane, std::size_t index)
{
  return plane.id >= 0 ? plane.id : static_cast<int>(index);
}

/** \brief Labels every point with the nearest plane (planeColorLabel()) that lies within max_distance of it
  * and whose bounding rectangle, grown by rect_margin on each side, contains the point's projection; -1 when
  * there is none or the point is not finite. Of equally near planes the last in the list wins. For plane lists
  * read from JSON, which carry no inliers. A grid over the planes' regions keeps thousands of planes fast (each
  * point tries the few whose region holds it); planes with non-finite numbers or a degenerate frame are tried
  * by every point.
  * \param[in] max_distance [m], > 0
  * \param[in] rect_margin [m], >= 0
  * \throws std::invalid_argument for a bad distance or margin
  */
std::vector<int> labelByNearestPlane(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes,
                                     float max_distance = 0.05f, float rect_margin = 0.05f);

} // namespace roomscan
