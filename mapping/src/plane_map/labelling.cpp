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

std::vector<int>
nearestUnobservedPlane(const std::vector<Eigen::Vector3f>& points, int sweep, const Eigen::Isometry3d& pose,
                       const std::vector<MapPlane>& planes, double band_sigmas, double margin, int min_points)
{
  struct Candidate
  {
    const MapPlane* plane;
    double band;                          ///< [m]
    std::vector<Eigen::Vector2d> outline; ///< convex, in (u, v) from the centroid
  };
  std::vector<Candidate> unobserved;
  for (const MapPlane& m : planes)
    if (!std::binary_search(m.sweeps.begin(), m.sweeps.end(), sweep) && m.outline.size() >= 3)
      unobserved.push_back({&m, band_sigmas * std::sqrt(std::max(0.0, m.eigenvalues[0])),
                            convexHull2d(inPlane(m.outline, m.centroid, m.u, m.v))});
  std::vector<int> out(points.size(), -1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite())
      continue;
    const Eigen::Vector3d x = pose * points[i].cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const Candidate& c : unobserved) {
      const double e = std::abs(c.plane->normal.dot(x) - c.plane->d);
      if (e > c.band || e >= best)
        continue;
      const Eigen::Vector3d r = x - c.plane->centroid;
      if (convexPolygonDistance(Eigen::Vector2d(r.dot(c.plane->u), r.dot(c.plane->v)), c.outline) > margin)
        continue;
      best = e;
      out[i] = c.plane->id;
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

} // namespace plane_map
} // namespace roomscan
