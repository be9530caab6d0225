// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/polygon2d.h>

#include <algorithm>
#include <limits>

namespace roomscan {

namespace {

/** z of (a - o) x (b - o): positive when o, a, b turn counter-clockwise. */
template<typename Vec>
typename Vec::Scalar
turn(const Vec& o, const Vec& a, const Vec& b)
{
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/** Drops the points well inside the polygon of the extreme points along x, y, x + y and x - y (Akl and Toussaint's
  * heuristic): none of them is a hull vertex, and a plane's inliers are nearly all of them, so the sort that follows
  * sees a few hundred points instead of tens of thousands. "Well inside" keeps a margin (a millionth of the extent
  * squared, as a turn is an area) against rounding, so the hull is the one of all points. */
template<typename Vec>
void
dropInterior(std::vector<Vec>& p)
{
  using S = typename Vec::Scalar;
  if (p.size() < 64)
    return;
  // Extremes along the directions 0, 45, ..., 315 degrees: keys x, x + y, y, y - x and their negations.
  std::size_t at[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  S best[8];
  auto keys = [](const Vec& q, S* k) {
    k[0] = q.x();
    k[1] = q.x() + q.y();
    k[2] = q.y();
    k[3] = q.y() - q.x();
    for (int j = 0; j < 4; ++j)
      k[j + 4] = -k[j];
  };
  keys(p[0], best);
  for (std::size_t i = 1; i < p.size(); ++i) {
    S k[8];
    keys(p[i], k);
    for (int j = 0; j < 8; ++j)
      if (k[j] > best[j]) {
        best[j] = k[j];
        at[j] = i;
      }
  }
  // The extremes in the order of their directions go round counter-clockwise (repeats are fine).
  std::vector<Vec> ring;
  for (std::size_t i : at)
    if (ring.empty() || p[i] != ring.back())
      ring.push_back(p[i]);
  while (ring.size() > 1 && ring.front() == ring.back())
    ring.pop_back();
  if (ring.size() < 3)
    return;
  S extent = 0;
  for (const Vec& q : ring)
    extent = std::max({extent, std::abs(q.x() - ring[0].x()), std::abs(q.y() - ring[0].y())});
  const S margin = extent * extent * S(1e-6);
  // Edge k as a half-plane a x + b y > c (+ margin), so that the test is eight branch-free products per point; the
  // unused slots always hold.
  S ea[8], eb[8], ec[8];
  for (std::size_t k = 0; k < 8; ++k) {
    if (k >= ring.size()) {
      ea[k] = eb[k] = 0;
      ec[k] = -std::numeric_limits<S>::max();
      continue;
    }
    const Vec o = ring[k] - ring[0]; // about ring[0], so that rounding scales with the extent, not the coordinates
    const Vec n = ring[k + 1 < ring.size() ? k + 1 : 0] - ring[0];
    ea[k] = -(n.y() - o.y());
    eb[k] = n.x() - o.x();
    ec[k] = ea[k] * o.x() + eb[k] * o.y() + margin;
  }
  const Vec origin = ring[0];
  auto well_inside = [&](const Vec& q) {
    const S x = q.x() - origin.x(), y = q.y() - origin.y();
    bool inside = true;
    for (int k = 0; k < 8; ++k)
      inside &= ea[k] * x + eb[k] * y > ec[k];
    return inside;
  };
  p.erase(std::remove_if(p.begin(), p.end(), well_inside), p.end());
}

/** Andrew's monotone chain. */
template<typename Vec>
std::vector<Vec>
monotoneChain(std::vector<Vec> p)
{
  dropInterior(p);
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3)
    return p;
  std::vector<Vec> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) { // lower chain
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0)
      --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) { // upper chain
    while (k >= lower && turn(h[k - 2], h[k - 1], p[i]) <= 0)
      --k;
    h[k++] = p[i];
  }
  h.resize(k - 1); // the last point is the first again
  return h;
}

} // namespace

std::vector<Eigen::Vector2d>
convexHull2d(std::vector<Eigen::Vector2d> points)
{
  return monotoneChain(std::move(points));
}

std::vector<Eigen::Vector2f>
convexHull2d(std::vector<Eigen::Vector2f> points)
{
  return monotoneChain(std::move(points));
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
