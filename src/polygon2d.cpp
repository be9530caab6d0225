// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/polygon2d.h>

#include <algorithm>
#include <limits>

namespace roomscan {

namespace {

/** z of (a - o) x (b - o): positive when o, a, b turn counter-clockwise. */
double
turn(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b)
{
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

} // namespace

std::vector<Eigen::Vector2d>
convexHull2d(std::vector<Eigen::Vector2d> p)
{
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3)
    return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) { // lower chain
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0.0)
      --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) { // upper chain
    while (k >= lower && turn(h[k - 2], h[k - 1], p[i]) <= 0.0)
      --k;
    h[k++] = p[i];
  }
  h.resize(k - 1); // the last point is the first again
  return h;
}

double
segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b)
{
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double
convexPolygonDistance(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon)
{
  if (polygon.size() == 1)
    return (p - polygon[0]).norm();
  bool inside = polygon.size() >= 3;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    inside = inside && turn(a, b, p) >= 0.0;
    d = std::min(d, segmentDistance(p, a, b));
  }
  return inside ? 0.0 : d;
}

} // namespace roomscan
