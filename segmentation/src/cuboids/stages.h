// SPDX-License-Identifier: BSD-3-Clause
// The stages of cuboid composition (private to the segmentation module).
#pragma once

#include <roomscan/segmentation/cuboid_composer.h>

#include <array>
#include <vector>

namespace roomscan::cuboids {

/** \brief The vertices of a plane's outline, or the four corners of its rectangle when it has no outline [m]. The
  * outline, not the rectangle: the rectangle follows the points' major axis, which need not be a box's edge. */
std::vector<Eigen::Vector3f> faceCorners(const Plane& plane);

/** \brief Whether two planes are perpendicular and their rectangles share an edge (see CuboidParams). */
bool shareEdge(const Plane& a, const Plane& b, const CuboidParams& params);

/** \brief Groups of planes that form one cuboid: connected by shared edges, at most one plane per axis direction
  * (the largest), groups ordered by their smallest plane index. Lone table tops form groups of one. */
std::vector<std::vector<int>> groupFaces(const std::vector<Plane>& planes, const std::vector<bool>& candidate,
                                         const CuboidParams& params);

/** \brief What bounds hidden faces: the floor's height along up (NaN when none), and the walls. */
struct Supports
{
  float floor_height;              ///< <up, x> of the floor [m], NaN when no floor is known
  std::vector<const Plane*> walls; ///< planes labelled wall
};

/** \brief The cuboid of one group of planes (indices into planes), with extents and class; cloud (may be null)
  * holds the points the planes' inliers index. */
Cuboid buildCuboid(const std::vector<Plane>& planes, const std::vector<int>& group, const Supports& supports,
                   const pcl::PointCloud<pcl::PointXYZ>* cloud, const CuboidParams& params);

} // namespace roomscan::cuboids
