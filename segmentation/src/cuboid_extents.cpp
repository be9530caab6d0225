// SPDX-License-Identifier: BSD-3-Clause
// Cuboid stage 2: axes, extents (hidden faces bounded by the floor and the walls) and class of one group.
#include "cuboids/stages.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace roomscan::cuboids {

namespace {

constexpr float kDeg = static_cast<float>(M_PI / 180.0);

/** The horizontal direction of the smallest rectangle around a level face's corners (one side of it lies along
  * an edge of the corners' hull, so every edge between consecutive corners is tried); zero when there are none. */
Eigen::Vector3f
smallestRectangleDirection(const Plane& face, const Eigen::Vector3f& up)
{
  const std::vector<Eigen::Vector3f> corners = faceCorners(face);
  Eigen::Vector3f best = Eigen::Vector3f::Zero();
  float best_area = INFINITY;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    Eigen::Vector3f d = corners[(k + 1) % corners.size()] - corners[k];
    d -= d.dot(up) * up;
    if (d.norm() < 1e-4f)
      continue;
    d.normalize();
    const Eigen::Vector3f across = up.cross(d);
    float lo_d = INFINITY, hi_d = -INFINITY, lo_a = INFINITY, hi_a = -INFINITY;
    for (const auto& c : corners) {
      lo_d = std::min(lo_d, c.dot(d));
      hi_d = std::max(hi_d, c.dot(d));
      lo_a = std::min(lo_a, c.dot(across));
      hi_a = std::max(hi_a, c.dot(across));
    }
    const float area = (hi_d - lo_d) * (hi_a - lo_a);
    if (area < best_area) {
      best_area = area;
      best = d;
    }
  }
  return best;
}

/** Right-handed unit rows, the last one up: furniture stands upright, so the box does too (a face tilted from it
  * is no cuboid face, see CuboidComposer::compose). The first row is the normal of the largest upright face, made
  * horizontal; a lone top is turned as the smallest rectangle around it, or as the wall within 10 deg of that
  * (furniture stands along walls, and the rectangle of a partly hidden top is turned by what hides it). */
Eigen::Matrix3f
cuboidAxes(const std::vector<Plane>& planes, const std::vector<int>& group, const Supports& supports,
           const Eigen::Vector3f& up)
{
  std::vector<int> by_area = group;
  std::stable_sort(by_area.begin(), by_area.end(), [&](int a, int b) { return planes[a].area() > planes[b].area(); });
  const auto horizontal = [&](const Eigen::Vector3f& v) { return Eigen::Vector3f(v - v.dot(up) * up); };
  Eigen::Vector3f first = Eigen::Vector3f::Zero();
  for (const int i : by_area)
    if (horizontal(planes[i].normal).norm() > 0.7f) {
      first = horizontal(planes[i].normal).normalized();
      break;
    }
  if (first.isZero()) {
    first = smallestRectangleDirection(planes[by_area[0]], up);
    float best = std::cos(10.0f * kDeg);
    for (const Plane* wall : supports.walls) {
      const Eigen::Vector3f n = horizontal(wall->normal);
      if (n.norm() < 0.7f || first.isZero())
        continue;
      const Eigen::Vector3f along = n.normalized(), across = up.cross(along);
      for (const Eigen::Vector3f& d : {along, across})
        if (std::abs(d.dot(first)) > best) {
          best = std::abs(d.dot(first));
          first = d.dot(first) > 0.0f ? d : Eigen::Vector3f(-d);
        }
    }
  }
  for (const Eigen::Vector3f& v :
       {Eigen::Vector3f(Eigen::Vector3f::UnitX()), Eigen::Vector3f(Eigen::Vector3f::UnitY())})
    if (first.isZero() && horizontal(v).norm() > 0.3f)
      first = horizontal(v).normalized();
  Eigen::Matrix3f rows;
  rows.row(0) = first.transpose();
  rows.row(1) = up.cross(first).transpose();
  rows.row(2) = up.transpose();
  return rows;
}

/** Moves a hidden end of axis to the nearest wall parallel to it within `gap` beyond that end.
  * \return whether a wall was reached */
bool
reachWall(const Eigen::Vector3f& axis, float& lo, float& hi, bool lo_seen, bool hi_seen,
          const std::vector<const Plane*>& walls, float gap, float cos_tol)
{
  float best_hi = INFINITY, best_lo = -INFINITY;
  for (const Plane* w : walls) {
    if (std::abs(w->normal.dot(axis)) < cos_tol)
      continue;
    const float t = w->centroid.dot(axis);
    if (!hi_seen && t >= hi - 0.05f && t <= hi + gap)
      best_hi = std::min(best_hi, t);
    if (!lo_seen && t <= lo + 0.05f && t >= lo - gap)
      best_lo = std::max(best_lo, t);
  }
  if (std::isfinite(best_hi))
    hi = best_hi;
  if (std::isfinite(best_lo))
    lo = best_lo;
  return std::isfinite(best_hi) || std::isfinite(best_lo);
}

/** A face's point and its coordinate along one axis of the box. */
struct Projected
{
  float t;
  Eigen::Vector3f point;
};

/** Whether the points [begin, end) all lie on one of the surfaces: within `distance` of its plane and of the box
  * of its points (a plane's far extension is no surface). */
bool
onOneSurface(const std::vector<Projected>& points, std::size_t begin, std::size_t end,
             const std::vector<const Plane*>& surfaces, float distance)
{
  return std::any_of(surfaces.begin(), surfaces.end(), [&](const Plane* surface) {
    const Eigen::Vector3f lo = surface->box_min.array() - distance, hi = surface->box_max.array() + distance;
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f& p = points[i].point;
      if (std::abs(surface->normal.dot(p) - surface->d) > distance || (p.array() < lo.array()).any() ||
          (p.array() > hi.array()).any())
        return false;
    }
    return true;
  });
}

/** The range of a face's points sorted along one in-plane axis, without another surface's points it took in at an
  * end: the run beyond the widest gap near an end (holding under detached_share of the points) goes when it lies on
  * one of `across` (planes across the face) and the gap is wider than detached_gap, than three times every gap of
  * the rest and than the run itself. (A desk top's plane takes in the points of the wall or the cupboard behind it
  * at the desk's height, a thin line beyond the gap between them; a far surface whose points lie in scan lines has
  * gaps of one size.) */
std::pair<float, float>
withoutOtherSurfaces(const std::vector<Projected>& sorted, const std::vector<const Plane*>& across,
                     const CuboidParams& params)
{
  const std::size_t n = sorted.size();
  const auto end_run = static_cast<std::size_t>(params.detached_share * static_cast<float>(n));
  std::size_t lo_cut = 0, hi_cut = n; // the kept points: [lo_cut, hi_cut)
  float lo_gap = 0.0f, hi_gap = 0.0f;
  for (std::size_t i = 1; i <= end_run && i < n; ++i) {
    if (sorted[i].t - sorted[i - 1].t > lo_gap) {
      lo_gap = sorted[i].t - sorted[i - 1].t;
      lo_cut = i;
    }
    if (sorted[n - i].t - sorted[n - i - 1].t > hi_gap) {
      hi_gap = sorted[n - i].t - sorted[n - i - 1].t;
      hi_cut = n - i;
    }
  }
  float inside = 0.0f; // the widest gap of the rest
  for (std::size_t i = lo_cut + 1; i < hi_cut; ++i)
    inside = std::max(inside, sorted[i].t - sorted[i - 1].t);
  const auto detached = [&](float gap, float run, std::size_t begin, std::size_t end) {
    return gap > params.detached_gap && gap > 3.0f * inside && run < gap &&
           onOneSurface(sorted, begin, end, across, params.detached_gap);
  };
  const bool lo_detached = lo_cut > 0 && detached(lo_gap, sorted[lo_cut - 1].t - sorted[0].t, 0, lo_cut);
  const bool hi_detached = hi_cut < n && detached(hi_gap, sorted[n - 1].t - sorted[hi_cut].t, hi_cut, n);
  return {sorted[lo_detached ? lo_cut : 0].t, sorted[hi_detached ? hi_cut - 1 : n - 1].t};
}

/** The extent of a face's inliers along the rows of axes, without other surfaces' points at the ends of its in-plane
  * axes (along its normal: all of them). \return false when it has no finite inlier */
bool
inlierExtent(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Plane& face, const std::vector<Plane>& planes,
             const Eigen::Matrix3f& axes, const CuboidParams& params, Eigen::Vector3f& lo, Eigen::Vector3f& hi)
{
  std::vector<const Plane*> across; // more than 45 deg from the face (a coplanar neighbour's points are the face's)
  for (const Plane& p : planes)
    if (&p != &face && p.normal.allFinite() && std::abs(p.normal.dot(face.normal)) < std::cos(45.0f * kDeg))
      across.push_back(&p);
  std::vector<Projected> points;
  points.reserve(face.inliers.size());
  for (const auto i : face.inliers)
    if (i >= 0 && static_cast<std::size_t>(i) < cloud.size() && std::isfinite(cloud[i].x))
      points.push_back({0.0f, cloud[i].getVector3fMap()});
  if (points.empty())
    return false;
  const auto by_t = [](const Projected& a, const Projected& b) { return a.t < b.t; };
  for (int k = 0; k < 3; ++k) {
    for (auto& p : points)
      p.t = axes.row(k).dot(p.point);
    if (std::abs(face.normal.dot(axes.row(k))) < 0.5f) { // an in-plane axis: the ends are looked at in order
      std::sort(points.begin(), points.end(), by_t);
      std::tie(lo[k], hi[k]) = withoutOtherSurfaces(points, across, params);
    } else {
      const auto [first, last] = std::minmax_element(points.begin(), points.end(), by_t);
      lo[k] = first->t;
      hi[k] = last->t;
    }
  }
  return true;
}

} // namespace

Cuboid
buildCuboid(const std::vector<Plane>& planes, const std::vector<int>& group, const Supports& supports,
            const pcl::PointCloud<pcl::PointXYZ>* cloud, const CuboidParams& params)
{
  const Eigen::Vector3f up = params.up.normalized();
  const float cos_tol = std::cos(params.perpendicular_tolerance_deg * kDeg);
  Cuboid c;
  c.axes = cuboidAxes(planes, group, supports, up);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = Eigen::Vector3f::Constant(-INFINITY);
  for (const int i : group) {
    // Bounds of the face's points, its outline (or rectangle), its axis-aligned box and with the cloud its points
    // without other surfaces' at their ends: the tightest holds.
    Eigen::Vector3f outline_lo = Eigen::Vector3f::Constant(INFINITY), outline_hi = -outline_lo;
    for (const auto& corner : faceCorners(planes[i])) {
      outline_lo = outline_lo.cwiseMin(c.axes * corner);
      outline_hi = outline_hi.cwiseMax(c.axes * corner);
    }
    Eigen::Vector3f box_lo = Eigen::Vector3f::Constant(INFINITY), box_hi = -box_lo;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3f p((corner & 1) ? planes[i].box_max.x() : planes[i].box_min.x(),
                              (corner & 2) ? planes[i].box_max.y() : planes[i].box_min.y(),
                              (corner & 4) ? planes[i].box_max.z() : planes[i].box_min.z());
      box_lo = box_lo.cwiseMin(c.axes * p);
      box_hi = box_hi.cwiseMax(c.axes * p);
    }
    Eigen::Vector3f face_lo = outline_lo.cwiseMax(box_lo), face_hi = outline_hi.cwiseMin(box_hi);
    Eigen::Vector3f points_lo, points_hi;
    if (cloud != nullptr && inlierExtent(*cloud, planes[i], planes, c.axes, params, points_lo, points_hi)) {
      face_lo = face_lo.cwiseMax(points_lo);
      face_hi = face_hi.cwiseMin(points_hi);
    }
    lo = lo.cwiseMin(face_lo);
    hi = hi.cwiseMax(face_hi);
  }
  // Which ends are faces the sensor saw: a face's normal points out of the box, towards the sensor.
  bool lo_seen[3] = {false, false, false}, hi_seen[3] = {false, false, false};
  const Plane* top = nullptr;
  for (const int i : group)
    for (int k = 0; k < 3; ++k) {
      const float along = planes[i].normal.dot(c.axes.row(k));
      if (std::abs(along) < cos_tol)
        continue;
      (along > 0.0f ? hi_seen[k] : lo_seen[k]) = true;
      if (k == 2 && along > 0.0f)
        top = &planes[i];
    }
  const bool lone = group.size() == 1;
  const bool table_top = top != nullptr && top->label == PlaneClass::table;
  const float floor = supports.floor_height;
  if (std::isfinite(floor) && !lo_seen[2] && (table_top || std::abs(lo.z() - floor) <= params.support_gap))
    lo.z() = floor;
  if (std::isfinite(floor))
    lo.z() = std::max(lo.z(), floor); // nothing stands below the floor (a face's outline may overshoot it)
  if (!lone) {
    for (int k = 0; k < 2; ++k)
      reachWall(c.axes.row(k), lo[k], hi[k], lo_seen[k], hi_seen[k], supports.walls, params.support_gap, cos_tol);
  } else if (!table_top) {
    // A lone front: its depth is the way back to the wall behind it, or there is no cuboid.
    const int k = lo_seen[0] || hi_seen[0] ? 0 : 1;
    if (!reachWall(c.axes.row(k), lo[k], hi[k], lo_seen[k], hi_seen[k], supports.walls, params.lone_front_max_depth,
                   cos_tol))
      hi[k] = lo[k];
  }
  const Eigen::Vector3f mid = 0.5f * (lo + hi);
  c.center = c.axes.transpose() * mid;
  c.size = hi - lo;
  for (const int i : group)
    c.planes.push_back(planes[i].id);
  const bool cupboard_face =
    std::any_of(group.begin(), group.end(), [&](int i) { return planes[i].label == PlaneClass::cupboard; });
  const float top_height = hi.z() - (std::isfinite(floor) ? floor : lo.z());
  if (cupboard_face || c.size.z() >= params.cupboard_min_height)
    c.label = PlaneClass::cupboard;
  else if (table_top || (top != nullptr && top_height >= params.table_min_height &&
                         top_height <= params.table_max_height && std::isfinite(floor)))
    c.label = PlaneClass::table;
  else
    c.label = PlaneClass::other;
  return c;
}

} // namespace roomscan::cuboids
