// SPDX-License-Identifier: BSD-3-Clause
#include "plane_observation.h"

#include <roomscan/polygon2d.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace roomscan {
namespace plane_registration {

namespace {

// Planes read from files may carry no inliers: count them as sampled at 5 cm, the extractor's typical density.
constexpr double kPointsPerSquareMetreWithoutInliers = 400.0;
// The extractor's rms can be near zero on noise-free clouds; a floor keeps the weights finite and comparable.
constexpr double kSigmaFloor = 0.002;
// A plane narrower than 1 cm (spread 1e-4 m^2 along its minor axis) says nothing of its tilt about its major axis.
constexpr double kSpreadFloor = 1e-4;

/** Drops, one at a time, the vertex whose triangle with its neighbours is smallest (ties: lower index) until at
  * most max_vertices remain: an inner approximation of the hull losing the least area. */
std::vector<Eigen::Vector2d>
simplifyHull(std::vector<Eigen::Vector2d> hull, std::size_t max_vertices)
{
  while (hull.size() > max_vertices) {
    const std::size_t n = hull.size();
    std::size_t drop = 0;
    double smallest = 1e300;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d& a = hull[(k + n - 1) % n];
      const Eigen::Vector2d& b = hull[k];
      const Eigen::Vector2d& c = hull[(k + 1) % n];
      const double area = std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
      if (area < smallest) {
        smallest = area;
        drop = k;
      }
    }
    hull.erase(hull.begin() + static_cast<std::ptrdiff_t>(drop));
  }
  return hull;
}

bool
finite(const Plane& p)
{
  return p.normal.allFinite() && std::isfinite(p.d) && p.centroid.allFinite() && p.eigenvalues.allFinite() &&
         p.u.allFinite() && p.v.allFinite() && p.normal.norm() > 0.5f;
}

} // namespace

std::vector<PlaneObservation>
observePlanes(const std::vector<Plane>& planes, const PlaneRegistrationParams& params)
{
  std::vector<PlaneObservation> out;
  out.reserve(planes.size());
  for (const Plane& p : planes) {
    if (!finite(p))
      continue;
    const double area = p.area();
    const double points =
      p.inliers.empty() ? area * kPointsPerSquareMetreWithoutInliers : static_cast<double>(p.inliers.size());
    if (points < params.min_plane_points || area < params.min_plane_area)
      continue;
    PlaneObservation o;
    o.id = p.id;
    o.normal = p.normal.cast<double>().normalized();
    o.d = p.d;
    o.centroid = p.centroid.cast<double>();
    o.u = (p.u.cast<double>() - o.normal * o.normal.dot(p.u.cast<double>())).normalized();
    o.v = o.normal.cross(o.u);
    o.axes = {o.normal, o.v, o.u};
    o.spread = {std::max(0.0, double(p.eigenvalues[0])), std::max(0.0, double(p.eigenvalues[1])),
                std::max(0.0, double(p.eigenvalues[2]))};
    o.points = points;
    o.sigma = std::max(kSigmaFloor, double(p.rms));
    o.weight = points / (o.sigma * o.sigma);
    o.tilt_variance = {o.sigma * o.sigma / (points * std::max(o.spread[1], kSpreadFloor)),
                       o.sigma * o.sigma / (points * std::max(o.spread[2], kSpreadFloor))};
    o.area = area;
    o.rect_min = p.rect_min.cast<double>();
    o.rect_max = p.rect_max.cast<double>();
    std::vector<Eigen::Vector2d> corners;
    if (p.outline.size() >= 3)
      for (const auto& x : p.outline) {
        const Eigen::Vector3d q = x.cast<double>() - o.centroid;
        corners.emplace_back(q.dot(o.u), q.dot(o.v));
      }
    else
      corners = {o.rect_min, {o.rect_max.x(), o.rect_min.y()}, o.rect_max, {o.rect_min.x(), o.rect_max.y()}};
    // Hulls of thousands of inliers have hundreds of vertices; a dozen keep the shape and the gap tests cheap.
    o.hull = simplifyHull(convexHull2d(std::move(corners)), kMaxHullVertices);
    for (const auto& h : o.hull)
      o.radius = std::max(o.radius, h.norm());
    out.push_back(o);
  }
  return out;
}

int
countDirections(const std::vector<PlaneObservation>& planes, double min_angle)
{
  const double parallel_cos = std::cos(min_angle);
  std::vector<Eigen::Vector3d> directions;
  for (const auto& p : planes) {
    const bool known = std::any_of(directions.begin(), directions.end(),
                                   [&](const Eigen::Vector3d& n) { return std::abs(n.dot(p.normal)) > parallel_cos; });
    if (!known)
      directions.push_back(p.normal);
  }
  // Three directions can still lie in one plane of directions (all walls, no floor): count the span instead.
  if (directions.size() >= 3) {
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& n : directions)
      scatter += n * n.transpose();
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
    return ev[0] > std::pow(std::sin(min_angle), 2) * 0.5 ? static_cast<int>(directions.size()) : 2;
  }
  return static_cast<int>(directions.size());
}

} // namespace plane_registration
} // namespace roomscan
