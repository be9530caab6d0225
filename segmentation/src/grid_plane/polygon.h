// SPDX-License-Identifier: BSD-3-Clause
// 2D polygons in a plane's frame: convex polygons as half-planes (the visibility merge's hulls) and the outline of
// a plane's occupied in-plane cells.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace roomscan {
namespace grid_plane {

/** A counter-clockwise convex polygon as half-planes (unit inward normal n, offset c: inside when
  * n.q >= c), with its bounding box for a cheap first test. The half-planes are stored by coordinate, padded to a
  * multiple of four with ones that hold everywhere (n = 0, c = -FLT_MAX), so that four are tested at once. */
struct ConvexPolygon
{
  std::vector<float> nx, ny, c;
  int edges = 0; // (the half-planes before the padding)
  Eigen::Vector2f lo = Eigen::Vector2f::Zero(), hi = Eigen::Vector2f::Zero();
  explicit ConvexPolygon(const std::vector<Eigen::Vector2f>& v);
};

/** q inside the polygon by at least margin (a negative margin grows the polygon). */
bool insideConvex(const ConvexPolygon& poly, const Eigen::Vector2f& q, float margin);

/** Boundary of the largest 4-connected set of occupied cells (edge res) of a 2D grid, as a polygon of cell corners;
  * empty when the grid would exceed 4M cells. */
std::vector<Eigen::Vector2f> cellOutline(const std::vector<Eigen::Vector2f>& pts, float res);

} // namespace grid_plane
} // namespace roomscan
