// SPDX-License-Identifier: BSD-3-Clause
// The geometry of a plane for one up direction, and the margins of the classification rules.
#include "geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roomscan::classifier {

/** Linear 0 at `zero`, 1 at `one`, clamped (either direction). */
float
ramp(float x, float zero, float one)
{
  if (zero == one)
    return x >= one ? 1.0f : 0.0f;
  return std::clamp((x - zero) / (one - zero), 0.0f, 1.0f);
}

/** How far inside [lo, hi] x is: 0 at a bound, 1 a quarter of the range inside. */
float
rangeMargin(float x, float lo, float hi)
{
  const float q = 0.25f * (hi - lo);
  return q > 0.0f ? std::clamp(std::min(x - lo, hi - x) / q, 0.0f, 1.0f) : 1.0f;
}

float
confidence(std::initializer_list<float> margins, float cap)
{
  float sum = 0.0f;
  for (float m : margins)
    sum += m;
  const float c = 0.5f + 0.5f * sum / static_cast<float>(std::max<std::size_t>(1, margins.size()));
  return std::min(c, cap);
}

std::vector<Eigen::Vector3f>
planeCorners(const Plane& p)
{
  std::vector<Eigen::Vector3f> c;
  const Eigen::Vector2f e = p.rect_max - p.rect_min;
  if (e.x() > 0.0f && e.y() > 0.0f) {
    for (const auto& k : p.rectangleCorners())
      c.push_back(k);
  } else if ((p.box_max.array() >= p.box_min.array()).all() && p.box_max != p.box_min) {
    for (int k = 0; k < 8; ++k)
      c.emplace_back(k & 1 ? p.box_max.x() : p.box_min.x(), k & 2 ? p.box_max.y() : p.box_min.y(),
                     k & 4 ? p.box_max.z() : p.box_min.z());
  } else {
    c.push_back(p.centroid);
  }
  return c;
}

/** Unit horizontal direction in a plane of normal n: up x n (u when the plane is horizontal). */
Eigen::Vector3f
horizontalAxis(const Eigen::Vector3f& up, const Eigen::Vector3f& n, const Eigen::Vector3f& fallback)
{
  const Eigen::Vector3f a = up.cross(n);
  if (a.norm() > 1e-3f)
    return a.normalized();
  const Eigen::Vector3f f = fallback - fallback.dot(up) * up;
  return f.norm() > 1e-6f ? f.normalized() : up.unitOrthogonal();
}

Geometry
measure(const Plane& p, const Eigen::Vector3f& up, const PlaneClassifier::Params& params)
{
  Geometry g;
  if (!p.normal.allFinite() || !p.centroid.allFinite() || p.normal.norm() < 1e-6f || !p.u.allFinite() ||
      !p.v.allFinite())
    return g;
  g.normal = p.normal.normalized();
  g.centroid = p.centroid;
  g.corners = planeCorners(p);
  for (const auto& c : g.corners)
    if (!c.allFinite())
      return g;
  g.area = p.area();
  if (!std::isfinite(g.area))
    return g;
  g.valid = true;
  g.tilt_deg = std::acos(std::min(1.0f, std::abs(g.normal.dot(up)))) * kRadToDeg;
  g.horizontal = g.tilt_deg <= params.horizontal_max_tilt;
  g.vertical = g.tilt_deg >= 90.0f - params.vertical_max_tilt;
  g.height = up.dot(p.centroid);
  g.along = horizontalAxis(up, g.normal, p.u);
  g.lo = g.a0 = std::numeric_limits<float>::max();
  g.hi = g.a1 = std::numeric_limits<float>::lowest();
  float u0 = g.lo, u1 = g.hi, v0 = g.lo, v1 = g.hi;
  for (const auto& c : g.corners) {
    const float h = up.dot(c), a = g.along.dot(c), cu = p.u.dot(c), cv = p.v.dot(c);
    g.lo = std::min(g.lo, h);
    g.hi = std::max(g.hi, h);
    g.a0 = std::min(g.a0, a);
    g.a1 = std::max(g.a1, a);
    u0 = std::min(u0, cu);
    u1 = std::max(u1, cu);
    v0 = std::min(v0, cv);
    v1 = std::max(v1, cv);
  }
  g.side_min = std::min(u1 - u0, v1 - v0);
  g.side_max = std::max(u1 - u0, v1 - v0);
  return g;
}

/** Relations of a plane to a (wall) plane. */

Relation
relate(const Geometry& wall, const Geometry& g)
{
  Relation r;
  r.angle_deg = std::acos(std::min(1.0f, std::abs(wall.normal.dot(g.normal)))) * kRadToDeg;
  r.offset = wall.normal.dot(g.centroid - wall.centroid);
  float b0 = std::numeric_limits<float>::max(), b1 = std::numeric_limits<float>::lowest();
  for (const auto& c : g.corners) {
    const float a = wall.along.dot(c);
    b0 = std::min(b0, a);
    b1 = std::max(b1, a);
  }
  r.gap = std::max(0.0f, std::max(b0 - wall.a1, wall.a0 - b1));
  return r;
}
std::vector<Family>
normalFamilies(const std::vector<Plane>& planes, float min_area, float max_angle_deg)
{
  std::vector<std::pair<float, Eigen::Vector3f>> large; // (area, unit normal), largest first
  for (const auto& p : planes) {
    const float a = p.area();
    if (std::isfinite(a) && a >= min_area && p.normal.allFinite() && p.normal.norm() > 1e-6f)
      large.emplace_back(a, p.normal.normalized());
  }
  std::stable_sort(large.begin(), large.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  const float cos_parallel = std::cos(max_angle_deg * classifier::kDegToRad);
  std::vector<Family> families;
  for (const auto& [a, n] : large) {
    auto it = std::find_if(families.begin(), families.end(),
                           [&](const Family& f) { return std::abs(f.sum.normalized().dot(n)) >= cos_parallel; });
    if (it == families.end()) {
      families.push_back(Family{Eigen::Vector3f::Zero(), n, 0.0f, a});
      it = families.end() - 1;
    }
    it->sum += a * (n.dot(it->first) >= 0.0f ? n : Eigen::Vector3f(-n));
    it->area += a;
  }
  std::stable_sort(families.begin(), families.end(), [](const Family& x, const Family& y) { return x.area > y.area; });
  return families;
}

} // namespace roomscan::classifier
