// SPDX-License-Identifier: BSD-3-Clause
// Plane figures shared by the modules: convex hulls and distances to segments and convex polygons.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace roomscan {

/** \brief Convex hull, counter-clockwise, collinear points dropped (Andrew's monotone chain); fewer than three
  * distinct points are returned as they are (sorted, duplicates removed).
  */
std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points);
/** \brief The same in float arithmetic (the plane extractor's outlines). */
std::vector<Eigen::Vector2f> convexHull2d(std::vector<Eigen::Vector2f> points);

/** \brief Distance from p to the segment a-b (a point when a = b). */
double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

/** \brief Distance from p to a counter-clockwise convex polygon, 0 inside; a 1- or 2-point "polygon" is a point or a
  * segment. Infinite for an empty one.
  */
double convexPolygonDistance(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);

} // namespace roomscan
