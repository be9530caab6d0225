// SPDX-License-Identifier: BSD-3-Clause
#include "labelling.h"

#include "fusion.h"

#include <roomscan/polygon2d.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace roomscan {
namespace plane_map {

namespace {

/** Where a map plane lies: its band (band_sigmas of its points' spread along the normal) and its outline. */
struct Footprint
{
  const MapPlane* plane;
  double band;                          ///< [m]
  std::vector<Eigen::Vector2d> outline; ///< convex, in (u, v) from the centroid

  Footprint(const MapPlane& m, double band_sigmas)
    : plane(&m),
      band(band_sigmas * std::sqrt(std::max(0.0, m.eigenvalues[0]))),
      outline(convexHull2d(inPlane(m.outline, m.centroid, m.u, m.v)))
  {}
  /** Distance of x (map frame) from the plane. */
  double offset(const Eigen::Vector3d& x) const { return std::abs(plane->normal.dot(x) - plane->d); }
  /** Whether x projects within margin of the outline. */
  bool over(const Eigen::Vector3d& x, double margin) const
  {
    const Eigen::Vector3d r = x - plane->centroid;
    return convexPolygonDistance(Eigen::Vector2d(r.dot(plane->u), r.dot(plane->v)), outline) <= margin;
  }
};

} // namespace

std::vector<int>
nearestMapPlane(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& pose,
                const std::vector<MapPlane>& planes, double band_sigmas, double margin, int min_points)
{
  std::vector<Footprint> footprints;
  for (const MapPlane& m : planes)
    if (m.outline.size() >= 3)
      footprints.emplace_back(m, band_sigmas);
  std::vector<int> out(points.size(), -1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite())
      continue;
    const Eigen::Vector3d x = pose * points[i].cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const Footprint& f : footprints) {
      const double e = f.offset(x);
      if (e <= f.band && e < best && f.over(x, margin)) {
        best = e;
        out[i] = f.plane->id;
      }
    }
  }
  std::map<int, int> taken;
  for (const int id : out)
    ++taken[id];
  for (int& id : out)
    if (id >= 0 && taken[id] < min_points)
      id = -1;
  return out;
}

std::vector<int>
contradictedPlanes(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& labels, int sweep,
                   const Eigen::Isometry3d& pose, const std::vector<MapPlane>& planes, double band_sigmas, double share)
{
  // The sweep's points that its planes took, in the map frame; only the planes whose outline comes within their
  // reach are tested (in a long run most lie far behind the robot).
  std::vector<Eigen::Vector3d> taken;
  Eigen::AlignedBox3d reach;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (labels[i] >= 0 && cloud[i].getVector3fMap().allFinite()) {
      taken.push_back(pose * cloud[i].getVector3fMap().cast<double>());
      reach.extend(taken.back());
    }
  std::vector<Footprint> single_view;
  for (const MapPlane& m : planes) {
    if (m.sweeps.size() != 1 || m.sweeps[0] >= sweep || m.outline.size() < 3)
      continue;
    Footprint f(m, band_sigmas);
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& x : m.outline)
      box.extend(x);
    box.extend(box.min() - Eigen::Vector3d::Constant(f.band)).extend(box.max() + Eigen::Vector3d::Constant(f.band));
    if (box.intersects(reach))
      single_view.push_back(std::move(f));
  }
  std::vector<double> others(single_view.size(), 0.0);
  for (const Eigen::Vector3d& x : taken)
    for (std::size_t k = 0; k < single_view.size(); ++k)
      if (single_view[k].offset(x) <= single_view[k].band && single_view[k].over(x, 0.0))
        others[k] += 1.0;
  std::vector<int> out;
  for (std::size_t k = 0; k < single_view.size(); ++k)
    if (others[k] >= share * single_view[k].plane->points)
      out.push_back(single_view[k].plane->id);
  return out;
}

} // namespace plane_map
} // namespace roomscan
