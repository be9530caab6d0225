// SPDX-License-Identifier: BSD-3-Clause
#include "fusion.h"

#include <roomscan/polygon2d.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <cmath>
#include <limits>

namespace roomscan {
namespace plane_map {

namespace {

using VoxelKey = std::array<std::int64_t, 3>;

VoxelKey
voxelOf(const Eigen::Vector3d& p, double edge)
{
  return {static_cast<std::int64_t>(std::floor(p.x() / edge)), static_cast<std::int64_t>(std::floor(p.y() / edge)),
          static_cast<std::int64_t>(std::floor(p.z() / edge))};
}

/** The first of points in each voxel of edge `voxel`, in their order (deterministic thinning). */
std::vector<Eigen::Vector3d>
firstPerVoxel(const std::vector<Eigen::Vector3d>& points, double voxel)
{
  std::set<VoxelKey> seen;
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points)
    if (seen.insert(voxelOf(p, voxel)).second)
      out.push_back(p);
  return out;
}

/** The points with at least `share` of the median number of others within `radius` (and at least one). */
std::vector<Eigen::Vector3d>
denseEnough(const std::vector<Eigen::Vector3d>& points, double radius, double share)
{
  if (points.empty())
    return {};
  std::map<VoxelKey, std::vector<int>> grid;
  for (std::size_t i = 0; i < points.size(); ++i)
    grid[voxelOf(points[i], radius)].push_back(static_cast<int>(i));
  std::vector<int> near(points.size(), -1); // (each point finds itself)
  for (std::size_t i = 0; i < points.size(); ++i) {
    const VoxelKey c = voxelOf(points[i], radius);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it != grid.end())
            for (const int j : it->second)
              near[i] += (points[j] - points[i]).squaredNorm() <= radius * radius ? 1 : 0;
        }
  }
  std::vector<int> sorted = near;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double least = std::max(1.0, share * sorted[sorted.size() / 2]);
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (near[i] >= least)
      kept.push_back(points[i]);
  return kept;
}

// The extractor's rms can be near zero on noise-free clouds; the floor keeps the weights finite (as registration).
constexpr double kSigmaFloor = 0.002;
// Planes read from files may carry no inliers: counted as sampled at 5 cm, as the registration counts them.
constexpr double kPointsPerSquareMetreWithoutInliers = 400.0;

double
shoelace(const std::vector<Eigen::Vector2d>& polygon)
{
  double twice = 0.0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Eigen::Vector2d& a = polygon[k];
    const Eigen::Vector2d& b = polygon[(k + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * std::abs(twice);
}

} // namespace

std::vector<Eigen::Vector2d>
inPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
        const Eigen::Vector3d& v)
{
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const auto& p : points)
    out.emplace_back((p - origin).dot(u), (p - origin).dot(v));
  return out;
}

std::vector<Eigen::Vector3d>
withoutStrays(const std::vector<Eigen::Vector3d>& face_points)
{
  constexpr double kNeighbourRadius = 0.05; // [m]
  constexpr double kDensityShare = 0.3;
  return denseEnough(firstPerVoxel(face_points, kFacePointVoxel), kNeighbourRadius, kDensityShare);
}

std::vector<Eigen::Vector3d>
facePointsOf(const std::vector<Eigen::Vector3d>& inliers)
{
  std::vector<Eigen::Vector3d> out = firstPerVoxel(inliers, kFacePointVoxel);
  for (auto& p : out)
    p = (p * 1000.0).array().round().matrix() / 1000.0;
  return out;
}

std::optional<MapObservation>
observe(const Plane& plane, int sweep)
{
  if (!plane.normal.allFinite() || !std::isfinite(plane.d) || !plane.centroid.allFinite() ||
      !plane.eigenvalues.allFinite() || !plane.u.allFinite() || plane.normal.norm() < 0.5f)
    return std::nullopt;
  MapObservation o;
  o.sweep = sweep;
  o.plane = plane.id;
  o.area = plane.area();
  o.points = plane.inliers.empty() ? o.area * kPointsPerSquareMetreWithoutInliers : double(plane.inliers.size());
  o.sigma = std::max(kSigmaFloor, double(plane.rms));
  o.normal = plane.normal.cast<double>().normalized();
  o.d = plane.d;
  o.centroid = plane.centroid.cast<double>();
  const Eigen::Vector3d u = (plane.u.cast<double>() - o.normal * o.normal.dot(plane.u.cast<double>())).normalized();
  const Eigen::Vector3d v = o.normal.cross(u);
  const Eigen::Vector3d ev = plane.eigenvalues.cast<double>().cwiseMax(0.0);
  // The extractor keeps the eigen-decomposition of the inliers' covariance: normal, minor and major axis.
  o.scatter = ev[0] * o.normal * o.normal.transpose() + ev[1] * v * v.transpose() + ev[2] * u * u.transpose();
  std::vector<Eigen::Vector3d> corners;
  if (plane.outline.size() >= 3)
    for (const auto& x : plane.outline)
      corners.push_back(x.cast<double>());
  else
    for (const auto& x : plane.rectangleCorners())
      corners.push_back(x.cast<double>());
  // Only the convex hull is kept: the map's outlines are convex, and a hull is a few dozen vertices at most.
  for (const auto& h : convexHull2d(inPlane(corners, o.centroid, u, v)))
    o.outline.push_back(o.centroid + h.x() * u + h.y() * v);
  return o;
}

void
fusePlane(MapPlane& plane, const PoseTable& poses, double inflation)
{
  double total = 0.0, points = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero(), normal_sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> corners;
  plane.sweeps.clear();
  for (const MapObservation& o : plane.observations) {
    const auto it = poses.find(o.sweep);
    if (it == poses.end())
      continue;
    const Eigen::Matrix3d R = it->second.linear();
    const Eigen::Vector3d c = it->second * o.centroid;
    const double w = o.points / (o.sigma * o.sigma);
    total += w;
    points += o.points;
    first += w * c;
    second += w * (R * o.scatter * R.transpose() + c * c.transpose());
    normal_sum += w * (R * o.normal);
    for (const auto& x : o.outline)
      corners.push_back(it->second * x);
    plane.sweeps.push_back(o.sweep);
  }
  std::sort(plane.sweeps.begin(), plane.sweeps.end());
  plane.sweeps.erase(std::unique(plane.sweeps.begin(), plane.sweeps.end()), plane.sweeps.end());
  if (total <= 0.0)
    return;
  const Eigen::Vector3d mean = first / total;
  const Eigen::Matrix3d scatter = second / total - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.dot(normal_sum) < 0)
    n = -n;
  plane.normal = n;
  plane.u = eig.eigenvectors().col(2);
  plane.v = n.cross(plane.u);
  plane.u = plane.v.cross(n); // exactly orthonormal and right-handed
  plane.centroid = mean;
  plane.d = n.dot(mean);
  plane.eigenvalues = eig.eigenvalues().cwiseMax(0.0);
  plane.points = points;
  // The residual n'.x - d' with n' = n + a u + b v has the gradient (u.x, v.x, -1); its outer product summed over
  // every weighted inlier is the information of (a, b, d), exact from the first and second moments.
  Eigen::Matrix3d info;
  const Eigen::Vector3d& u = plane.u;
  const Eigen::Vector3d& v = plane.v;
  info << u.dot(second * u), u.dot(second * v), -u.dot(first), v.dot(second * u), v.dot(second * v), -v.dot(first),
    -u.dot(first), -v.dot(first), total;
  plane.covariance = inflation * info.inverse();
  const auto hull = convexHull2d(inPlane(corners, mean, u, v));
  plane.outline.clear();
  for (const auto& h : hull)
    plane.outline.push_back(mean + h.x() * u + h.y() * v);
  plane.area = hull.size() >= 3 ? shoelace(hull) : 0.0;
}

std::vector<MapObservation>
splitObservation(const MapObservation& o, const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& pose,
                 const std::vector<const MapPlane*>& planes, std::vector<int>& part)
{
  std::vector<std::vector<Eigen::Vector2d>> hulls;
  for (const MapPlane* m : planes)
    hulls.push_back(convexHull2d(inPlane(m->outline, m->centroid, m->u, m->v)));
  part.assign(points.size(), 0);
  std::vector<Eigen::Vector3d> sum(planes.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> square(planes.size(), Eigen::Matrix3d::Zero());
  std::vector<std::vector<Eigen::Vector3d>> members(planes.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d x = pose * points[i];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < planes.size(); ++k) {
      const MapPlane& m = *planes[k];
      const Eigen::Vector2d ab((x - m.centroid).dot(m.u), (x - m.centroid).dot(m.v));
      const double distance = convexPolygonDistance(ab, hulls[k]);
      if (distance < best) {
        best = distance;
        part[i] = static_cast<int>(k);
      }
    }
    const int k = part[i];
    sum[k] += points[i];
    square[k] += points[i] * points[i].transpose();
    members[k].push_back(points[i]);
  }
  const Eigen::Vector3d u =
    o.outline.size() >= 2 ? (o.outline[1] - o.outline[0]).normalized() : o.normal.unitOrthogonal();
  const Eigen::Vector3d w = (u - o.normal * o.normal.dot(u)).normalized();
  const Eigen::Vector3d v = o.normal.cross(w);
  std::vector<MapObservation> out(planes.size(), o);
  for (auto& p : out)
    p.face_points.clear();
  for (std::size_t k = 0; k < planes.size(); ++k) {
    MapObservation& p = out[k];
    const double n = static_cast<double>(members[k].size());
    p.points = n;
    p.outline.clear();
    if (members[k].empty())
      continue;
    p.centroid = sum[k] / n;
    p.scatter = square[k] / n - p.centroid * p.centroid.transpose();
    p.d = o.normal.dot(p.centroid); // the same plane, through the part's centroid
    const auto hull = convexHull2d(inPlane(members[k], p.centroid, w, v));
    for (const auto& h : hull)
      p.outline.push_back(p.centroid + h.x() * w + h.y() * v);
    p.area = hull.size() >= 3 ? shoelace(hull) : 0.0;
    if (!o.face_points.empty())
      p.face_points = facePointsOf(members[k]);
  }
  return out;
}

Plane
toPlane(const MapPlane& m)
{
  Plane p;
  p.id = m.id;
  p.normal = m.normal.cast<float>();
  p.d = static_cast<float>(m.d);
  p.centroid = m.centroid.cast<float>();
  p.eigenvalues = m.eigenvalues.cast<float>();
  p.u = m.u.cast<float>();
  p.v = m.v.cast<float>();
  // registerPlanes reads only the number of a target's inliers (its weight), never their indices.
  p.inliers.resize(static_cast<std::size_t>(std::max(0.0, m.points)));
  p.rms = static_cast<float>(std::sqrt(m.eigenvalues[0]));
  p.label = m.label;
  p.label_confidence = m.label_confidence;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
  Eigen::Vector3d box_lo = Eigen::Vector3d::Constant(1e300), box_hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& x : m.outline) {
    p.outline.push_back(x.cast<float>());
    const Eigen::Vector2d ab((x - m.centroid).dot(m.u), (x - m.centroid).dot(m.v));
    lo = lo.cwiseMin(ab);
    hi = hi.cwiseMax(ab);
    box_lo = box_lo.cwiseMin(x);
    box_hi = box_hi.cwiseMax(x);
  }
  if (!m.outline.empty()) {
    p.rect_min = lo.cast<float>();
    p.rect_max = hi.cast<float>();
    p.box_min = box_lo.cast<float>();
    p.box_max = box_hi.cast<float>();
  }
  return p;
}

} // namespace plane_map
} // namespace roomscan
