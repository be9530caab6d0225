// SPDX-License-Identifier: BSD-3-Clause
// Cuboid stage 1: which planes share an edge, and the groups of planes that make one cuboid.
#include "cuboids/stages.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace roomscan::cuboids {

namespace {

constexpr float kDeg = static_cast<float>(M_PI / 180.0);

int
findRoot(std::vector<int>& parent, int i)
{
  while (parent[i] != i)
    i = parent[i] = parent[parent[i]];
  return i;
}

/** Whether the rectangle's corners all lie on one side of the line (point x0, direction d) in the plane of normal
  * n, with the nearest within `distance` of it. */
bool
touchesLine(const std::vector<Eigen::Vector3f>& corners, const Eigen::Vector3f& n, const Eigen::Vector3f& x0,
            const Eigen::Vector3f& d, float distance)
{
  const Eigen::Vector3f across = d.cross(n);
  float lo = INFINITY, hi = -INFINITY;
  for (const auto& c : corners) {
    const float s = (c - x0).dot(across);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return std::abs(lo) <= distance || std::abs(hi) <= distance;
}

} // namespace

std::vector<Eigen::Vector3f>
faceCorners(const Plane& plane)
{
  if (plane.outline.size() >= 3)
    return plane.outline;
  const auto at = [&](float u, float v) { return Eigen::Vector3f(plane.centroid + u * plane.u + v * plane.v); };
  return {at(plane.rect_min.x(), plane.rect_min.y()), at(plane.rect_max.x(), plane.rect_min.y()),
          at(plane.rect_max.x(), plane.rect_max.y()), at(plane.rect_min.x(), plane.rect_max.y())};
}

bool
shareEdge(const Plane& a, const Plane& b, const CuboidParams& params)
{
  const Eigen::Vector3f cross = a.normal.cross(b.normal);
  if (std::abs(a.normal.dot(b.normal)) > std::sin(params.perpendicular_tolerance_deg * kDeg) || cross.norm() < 1e-3f)
    return false;
  const Eigen::Vector3f d = cross.normalized();
  // The point of the meeting line closest to the planes' centroids' mean: n_a x = d_a, n_b x = d_b, d x = d mid.
  const Eigen::Vector3f mid = 0.5f * (a.centroid + b.centroid);
  Eigen::Matrix3f A;
  A.row(0) = a.normal.transpose();
  A.row(1) = b.normal.transpose();
  A.row(2) = d.transpose();
  const Eigen::Vector3f x0 = A.colPivHouseholderQr().solve(Eigen::Vector3f(a.d, b.d, d.dot(mid)));
  if (!x0.allFinite())
    return false;
  const auto ca = faceCorners(a), cb = faceCorners(b);
  if (!touchesLine(ca, a.normal, x0, d, params.edge_distance) ||
      !touchesLine(cb, b.normal, x0, d, params.edge_distance))
    return false;
  const auto interval = [&](const std::vector<Eigen::Vector3f>& corners) {
    Eigen::Vector2f r(INFINITY, -INFINITY);
    for (const auto& c : corners) {
      r.x() = std::min(r.x(), c.dot(d));
      r.y() = std::max(r.y(), c.dot(d));
    }
    return r;
  };
  const Eigen::Vector2f ia = interval(ca), ib = interval(cb);
  const float overlap = std::min(ia.y(), ib.y()) - std::max(ia.x(), ib.x());
  const float shorter = std::min(ia.y() - ia.x(), ib.y() - ib.x());
  return shorter > 0.0f && overlap >= params.min_edge_overlap * shorter;
}

std::vector<std::vector<int>>
groupFaces(const std::vector<Plane>& planes, const std::vector<bool>& candidate, const CuboidParams& params)
{
  const int n = static_cast<int>(planes.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> paired(n, false);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n && candidate[i]; ++j)
      if (candidate[j] && shareEdge(planes[i], planes[j], params)) {
        parent[findRoot(parent, j)] = findRoot(parent, i);
        paired[i] = paired[j] = true;
      }
  const Eigen::Vector3f up = params.up.normalized();
  const float cos_tol = std::cos(params.perpendicular_tolerance_deg * kDeg);
  const float sin_tol = std::sin(params.perpendicular_tolerance_deg * kDeg);
  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; ++i)
    if (candidate[i]) {
      const bool lone_table = planes[i].label == PlaneClass::table && std::abs(planes[i].normal.dot(up)) > cos_tol;
      const bool lone_front = planes[i].label == PlaneClass::cupboard && std::abs(planes[i].normal.dot(up)) < sin_tol;
      if (paired[i] || lone_table || lone_front)
        members[findRoot(parent, i)].push_back(i);
    }
  std::vector<std::vector<int>> groups;
  for (auto& group : members) {
    if (group.empty())
      continue;
    // One face per axis: the largest plane of each direction, mutually perpendicular.
    std::vector<int> by_area = group;
    std::stable_sort(by_area.begin(), by_area.end(), [&](int a, int b) { return planes[a].area() > planes[b].area(); });
    std::vector<int> faces;
    for (const int i : by_area) {
      const bool fits = std::all_of(faces.begin(), faces.end(),
                                    [&](int f) { return std::abs(planes[f].normal.dot(planes[i].normal)) < sin_tol; });
      if (fits && faces.size() < 3)
        faces.push_back(i);
    }
    std::sort(faces.begin(), faces.end());
    groups.push_back(std::move(faces));
  }
  std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return groups;
}

} // namespace roomscan::cuboids
