// SPDX-License-Identifier: BSD-3-Clause
#include "association.h"

#include "fusion.h"

#include <roomscan/polygon2d.h>

// GCC 12 warns of a variable "maybe used uninitialized" inside Boost.Geometry's rescale policy (Boost 1.74), a false
// positive in its own code: silenced for its headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <limits>

namespace roomscan {
namespace plane_map {

namespace {

double
cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b)
{
  return a.x() * b.y() - a.y() * b.x();
}

/** Proper or touching intersection of segments p0-p1 and q0-q1. */
bool
segmentsIntersect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& q0,
                  const Eigen::Vector2d& q1)
{
  // Near-collinear edges (two wall pieces' bottoms along the floor) make the cross products tiny and their signs
  // noise: segments whose bounding boxes are apart never intersect.
  if (std::max(p0.x(), p1.x()) < std::min(q0.x(), q1.x()) || std::max(q0.x(), q1.x()) < std::min(p0.x(), p1.x()) ||
      std::max(p0.y(), p1.y()) < std::min(q0.y(), q1.y()) || std::max(q0.y(), q1.y()) < std::min(p0.y(), p1.y()))
    return false;
  const double d1 = cross(p1 - p0, q0 - p0), d2 = cross(p1 - p0, q1 - p0);
  const double d3 = cross(q1 - q0, p0 - q0), d4 = cross(q1 - q0, p1 - q0);
  return d1 * d2 <= 0 && d3 * d4 <= 0;
}

} // namespace

double
convexGap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b)
{
  if (a.empty() || b.empty())
    return std::numeric_limits<double>::infinity();
  // Two crossing rectangles contain no vertex of each other: test the edges too.
  if (a.size() >= 2 && b.size() >= 2)
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = 0; j < b.size(); ++j)
        if (segmentsIntersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()]))
          return 0.0;
  // Disjoint (or nested) convex polygons: the closest points include a vertex of one of them.
  double gap = std::numeric_limits<double>::infinity();
  for (const auto& p : a)
    gap = std::min(gap, convexPolygonDistance(p, b));
  for (const auto& p : b)
    gap = std::min(gap, convexPolygonDistance(p, a));
  return gap;
}

double
outlineOverlap(const MapPlane& a, const MapPlane& b)
{
  namespace bg = boost::geometry;
  using Point = bg::model::d2::point_xy<double>;
  using Polygon = bg::model::polygon<Point, false, false>; // counter-clockwise, open: as convexHull2d gives them
  auto polygon = [&](const MapPlane& m) {
    Polygon out;
    for (const Eigen::Vector2d& x : convexHull2d(inPlane(m.outline, a.centroid, a.u, a.v)))
      bg::append(out.outer(), Point(x.x(), x.y()));
    bg::correct(out);
    return out;
  };
  const Polygon pa = polygon(a), pb = polygon(b);
  const double smaller = std::min(bg::area(pa), bg::area(pb));
  if (!(smaller > 0.0))
    return 0.0;
  std::vector<Polygon> common;
  bg::intersection(pa, pb, common);
  double shared = 0.0;
  for (const Polygon& p : common)
    shared += bg::area(p);
  return shared / smaller;
}

Association
associate(const std::vector<MapObservation>& observations, const Eigen::Isometry3d& pose,
          const std::vector<MapPlane>& planes, const PlaneMapParams& params)
{
  const double min_cos = std::cos(params.association_angle_deg * M_PI / 180.0);
  Association out;
  out.matches.resize(observations.size());
  std::vector<std::pair<double, int>> candidates; // (gap, map id)
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const MapObservation& o = observations[k];
    const Eigen::Vector3d n = pose.linear() * o.normal;
    const Eigen::Vector3d c = pose * o.centroid;
    std::vector<Eigen::Vector3d> outline;
    for (const auto& x : o.outline)
      outline.push_back(pose * x);
    for (const MapPlane& m : planes) {
      if (n.dot(m.normal) < min_cos)
        continue;
      // The map plane's offset uncertainty at c: gradient (u.c, v.c, -1) through the (a, b, d) covariance.
      const Eigen::Vector3d j(m.u.dot(c), m.v.dot(c), -1.0);
      const double sigma = std::sqrt(std::max(0.0, j.dot(m.covariance * j)));
      if (std::abs(m.normal.dot(c) - m.d) > params.association_offset + params.association_sigmas * sigma)
        continue;
      const auto mine = convexHull2d(inPlane(outline, m.centroid, m.u, m.v));
      const auto theirs = convexHull2d(inPlane(m.outline, m.centroid, m.u, m.v));
      const double gap = convexGap(mine, theirs);
      if (gap <= params.max_outline_gap)
        candidates.emplace_back(gap, m.id);
    }
    std::sort(candidates.begin(), candidates.end());
    for (const auto& [gap, id] : candidates)
      out.matches[k].push_back(id);
    candidates.clear();
  }
  return out;
}

} // namespace plane_map
} // namespace roomscan
