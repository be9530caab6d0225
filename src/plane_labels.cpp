// SPDX-License-Identifier: BSD-3-Clause
// labelByNearestPlane: every point to the nearest plane whose grown bounding rectangle holds its projection.
//
// Thousands of planes (issue 18) are pruned twice before the exact test: a uniform grid lists, per cell, the
// planes whose region (the points that can pass their test) meets the cell, and a flat copy of each plane's
// numbers rejects most of those quickly. Both only ever let more planes through than the exact test, which is
// the original one (Plane::distance, Plane::toPlane), so the labels do not change.
#include <roomscan/plane_labels.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

// The quick test recomputes the exact test's float sums, perhaps in another order; a 3-term dot product is off by
// at most about 4e-7 of its terms' magnitude, so a slack of 1e-5 of it can only admit more planes.
constexpr float kQuickSlack = 1e-5f;
// The grid's plane regions are grown by 1e-4 of the scene's scale for the same reason (and for the double
// arithmetic that builds them).
constexpr double kRegionSlack = 1e-4;
// Planes whose normal, u and v span less than this volume (1 for an orthonormal frame) get no region: their
// region would be long and thin, and its box too loose to help.
constexpr double kMinFrameVolume = 0.25;
constexpr std::size_t kMaxCells = std::size_t{1} << 18;
constexpr int kMaxCellsPerAxis = 1024;

bool
finite(const pcl::PointXYZ& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

/// The exact test, as it always was: the distance of p to the plane if it is within best and p's projection lies
/// in the grown rectangle; NaN otherwise.
float
exactDistance(const Plane& plane, const Eigen::Vector3f& p, float best, float rect_margin)
{
  const float dist = plane.distance(p);
  if (!(dist <= best))
    return std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector2f ab = plane.toPlane(p);
  if ((ab.array() < plane.rect_min.array() - rect_margin).any() ||
      (ab.array() > plane.rect_max.array() + rect_margin).any())
    return std::numeric_limits<float>::quiet_NaN();
  return dist;
}

/// One plane's numbers for a quick, inlined test that rejects only planes the exact test rejects too.
struct QuickTest
{
  Eigen::Vector3f normal, centroid, u, v;
  float d = 0.0f;
  Eigen::Vector2f lo, hi;                    ///< the rectangle grown by the margin, as the exact test computes it
  float normal_l1 = 0.0f, abs_d = 0.0f;      ///< scales of the distance's rounding error
  float axes_l1 = 0.0f, centroid_inf = 0.0f; ///< scales of the in-plane coordinates' rounding error

  QuickTest(const Plane& plane, float rect_margin)
    : normal(plane.normal),
      centroid(plane.centroid),
      u(plane.u),
      v(plane.v),
      d(plane.d),
      lo((plane.rect_min.array() - rect_margin).matrix()),
      hi((plane.rect_max.array() + rect_margin).matrix()),
      normal_l1(plane.normal.lpNorm<1>()),
      abs_d(std::abs(plane.d)),
      axes_l1(std::max(plane.u.lpNorm<1>(), plane.v.lpNorm<1>())),
      centroid_inf(plane.centroid.lpNorm<Eigen::Infinity>())
  {}

  /// False only when the exact test fails for certain; p_inf is p's largest absolute coordinate.
  bool mayPass(const Eigen::Vector3f& p, float p_inf, float max_distance) const
  {
    if (std::abs(normal.dot(p) - d) > max_distance + kQuickSlack * (normal_l1 * p_inf + abs_d))
      return false;
    const Eigen::Vector3f q = p - centroid;
    const float a = q.dot(u), b = q.dot(v), slack = kQuickSlack * axes_l1 * (p_inf + centroid_inf);
    // Written as rejections, like the exact test, so that NaN coordinates are not rejected here either.
    return !(a < lo.x() - slack || a > hi.x() + slack || b < lo.y() - slack || b > hi.y() + slack);
  }
};

struct Box3d
{
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  bool empty() const { return !(lo.array() <= hi.array()).all(); }
  void extend(const Eigen::Vector3d& p)
  {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

/// Axis-aligned box around every point that can pass the plane's exact test: the parallelepiped
/// |<n, p> - d| <= max_distance, (a, b) in the grown rectangle, slightly grown. None when the plane has a
/// non-finite number or a nearly degenerate frame: then every point must try it.
std::optional<Box3d>
planeRegion(const Plane& plane, float max_distance, float rect_margin)
{
  Eigen::Matrix3d frame;
  frame.row(0) = plane.normal.cast<double>();
  frame.row(1) = plane.u.cast<double>();
  frame.row(2) = plane.v.cast<double>();
  const bool all_finite = frame.allFinite() && plane.centroid.allFinite() && std::isfinite(plane.d) &&
                          plane.rect_min.allFinite() && plane.rect_max.allFinite();
  if (!all_finite || !(std::abs(frame.determinant()) >=
                       kMinFrameVolume * frame.row(0).norm() * frame.row(1).norm() * frame.row(2).norm()))
    return std::nullopt;
  const Eigen::Vector3d centroid = plane.centroid.cast<double>();
  const double scale = 1.0 + std::abs(plane.d) + centroid.lpNorm<Eigen::Infinity>() +
                       std::max(plane.rect_min.lpNorm<Eigen::Infinity>(), plane.rect_max.lpNorm<Eigen::Infinity>()) +
                       rect_margin + max_distance;
  const double slack = kRegionSlack * scale;
  // <n, p>, <u, p>, <v, p> of the region's corners, and p = frame^-1 of them.
  const Eigen::Vector3d base(plane.d, frame.row(1).dot(centroid), frame.row(2).dot(centroid));
  const double s[2] = {-(max_distance + slack), max_distance + slack};
  const double a[2] = {plane.rect_min.x() - rect_margin - slack, plane.rect_max.x() + rect_margin + slack};
  const double b[2] = {plane.rect_min.y() - rect_margin - slack, plane.rect_max.y() + rect_margin + slack};
  const Eigen::Matrix3d inverse = frame.inverse();
  Box3d box;
  for (int corner = 0; corner < 8; ++corner)
    box.extend(inverse * (base + Eigen::Vector3d(s[corner & 1], a[(corner >> 1) & 1], b[(corner >> 2) & 1])));
  return box;
}

/// Uniform grid over the planes' regions: each cell lists (ascending) the planes whose region box meets it;
/// planes without a region are listed apart and concern every point.
class PlaneGrid
{
public:
  PlaneGrid(const std::vector<std::optional<Box3d>>& regions, const Box3d& cloud_box);

  /// The planes whose region may hold p (a cloud point), or none; those without a region are in everywhere().
  std::pair<const int*, const int*> candidates(const Eigen::Vector3f& p) const
  {
    std::size_t cell = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const std::int64_t i = cellIndex(p[axis], axis);
      if (i < 0 || i >= dims_[axis])
        return {nullptr, nullptr};
      cell = cell * static_cast<std::size_t>(dims_[axis]) + static_cast<std::size_t>(i);
    }
    return {planes_.data() + offsets_[cell], planes_.data() + offsets_[cell + 1]};
  }
  const std::vector<int>& everywhere() const { return everywhere_; }

private:
  std::int64_t cellIndex(double x, int axis) const
  {
    return static_cast<std::int64_t>(std::floor((x - bounds_.lo[axis]) / cell_size_));
  }
  /// Cell ranges [first, last] per axis of a box, clipped to the grid; false when it misses the grid.
  bool cellRange(const Box3d& box, Eigen::Array<std::int64_t, 3, 1>& first,
                 Eigen::Array<std::int64_t, 3, 1>& last) const;
  std::size_t entryCount(const std::vector<std::optional<Box3d>>& regions) const;

  Box3d bounds_;
  double cell_size_ = 1.0;
  std::int64_t dims_[3] = {0, 0, 0};
  std::vector<std::size_t> offsets_; ///< CSR: cell c lists planes_[offsets_[c], offsets_[c + 1])
  std::vector<int> planes_;
  std::vector<int> everywhere_;
};

PlaneGrid::PlaneGrid(const std::vector<std::optional<Box3d>>& regions, const Box3d& cloud_box)
{
  Box3d all;
  std::size_t boxed = 0;
  for (std::size_t k = 0; k < regions.size(); ++k) {
    if (!regions[k]) {
      everywhere_.push_back(static_cast<int>(k));
      continue;
    }
    all.extend(regions[k]->lo);
    all.extend(regions[k]->hi);
    ++boxed;
  }
  // A point outside every region or outside the cloud's box needs no cell.
  bounds_.lo = all.lo.cwiseMax(cloud_box.lo);
  bounds_.hi = all.hi.cwiseMin(cloud_box.hi);
  if (boxed == 0 || bounds_.empty()) {
    offsets_.assign(1, 0);
    return;
  }
  // About 8 cells per plane: a plane meets few cells beyond its own, and a cell holds few planes it does not meet.
  const Eigen::Vector3d extent = (bounds_.hi - bounds_.lo).cwiseMax(1e-6);
  const double cells = static_cast<double>(std::clamp<std::size_t>(8 * boxed, 64, kMaxCells / 2));
  cell_size_ = std::max(std::cbrt(extent.prod() / cells), extent.maxCoeff() / kMaxCellsPerAxis);
  for (;;) { // coarser while the planes' lists would hold far more entries than the planes
    for (int axis = 0; axis < 3; ++axis)
      dims_[axis] = cellIndex(bounds_.hi[axis], axis) + 1;
    if (static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]) <= kMaxCells &&
        entryCount(regions) <= 64 * boxed + kMaxCells)
      break;
    cell_size_ *= 1.5;
  }
  const auto cell_count = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  std::vector<std::size_t> counts(cell_count + 1, 0);
  for (int pass = 0; pass < 2; ++pass) { // count, then fill in plane order
    for (std::size_t k = 0; k < regions.size(); ++k) {
      Eigen::Array<std::int64_t, 3, 1> first, last;
      if (!regions[k] || !cellRange(*regions[k], first, last))
        continue;
      for (std::int64_t x = first[0]; x <= last[0]; ++x)
        for (std::int64_t y = first[1]; y <= last[1]; ++y)
          for (std::int64_t z = first[2]; z <= last[2]; ++z) {
            const auto cell = static_cast<std::size_t>((x * dims_[1] + y) * dims_[2] + z);
            if (pass == 0)
              ++counts[cell + 1];
            else
              planes_[counts[cell]++] = static_cast<int>(k);
          }
    }
    if (pass == 0) {
      for (std::size_t c = 0; c < cell_count; ++c)
        counts[c + 1] += counts[c];
      offsets_ = counts;
      planes_.resize(offsets_.back());
    }
  }
}

bool
PlaneGrid::cellRange(const Box3d& box, Eigen::Array<std::int64_t, 3, 1>& first,
                     Eigen::Array<std::int64_t, 3, 1>& last) const
{
  for (int axis = 0; axis < 3; ++axis) {
    // The same rounding as for the points: a point inside the box gets a cell inside the range.
    first[axis] = std::max<std::int64_t>(cellIndex(box.lo[axis], axis), 0);
    last[axis] = std::min<std::int64_t>(cellIndex(box.hi[axis], axis), dims_[axis] - 1);
    if (first[axis] > last[axis])
      return false;
  }
  return true;
}

std::size_t
PlaneGrid::entryCount(const std::vector<std::optional<Box3d>>& regions) const
{
  std::size_t n = 0;
  for (const auto& region : regions) {
    Eigen::Array<std::int64_t, 3, 1> first, last;
    if (region && cellRange(*region, first, last))
      n += static_cast<std::size_t>((last - first + 1).prod());
  }
  return n;
}

Box3d
finiteBounds(const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  Box3d box;
  for (const auto& pt : cloud)
    if (finite(pt))
      box.extend(pt.getVector3fMap().cast<double>());
  return box;
}

} // namespace

std::vector<int>
labelByNearestPlane(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes, float max_distance,
                    float rect_margin)
{
  if (!(max_distance > 0.0f))
    throw std::invalid_argument("roomscan::labelByNearestPlane: max_distance = " + std::to_string(max_distance) +
                                " m; valid: > 0");
  if (!(rect_margin >= 0.0f))
    throw std::invalid_argument("roomscan::labelByNearestPlane: rect_margin = " + std::to_string(rect_margin) +
                                " m; valid: >= 0");
  std::vector<int> labels(cloud.size(), -1);
  if (planes.empty())
    return labels;
  std::vector<QuickTest> quick;
  std::vector<std::optional<Box3d>> regions;
  quick.reserve(planes.size());
  regions.reserve(planes.size());
  for (const Plane& plane : planes) {
    quick.emplace_back(plane, rect_margin);
    regions.push_back(planeRegion(plane, max_distance, rect_margin));
  }
  const PlaneGrid grid(regions, finiteBounds(cloud));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!finite(cloud[i]))
      continue;
    const Eigen::Vector3f p = cloud[i].getVector3fMap();
    const float p_inf = p.lpNorm<Eigen::Infinity>();
    // Scanning all planes in order kept the last of the nearest: the nearest, and among equals the highest index.
    float best = max_distance;
    int best_k = -1;
    const auto consider = [&](int k, bool quick_first) {
      if (quick_first && !quick[k].mayPass(p, p_inf, max_distance))
        return;
      const float dist = exactDistance(planes[k], p, best, rect_margin);
      if (dist < best || (dist == best && k > best_k)) {
        best = dist;
        best_k = k;
      }
    };
    for (const int k : grid.everywhere())
      consider(k, false); // (NaN numbers would defeat the quick test's slack)
    const auto [first, last] = grid.candidates(p);
    for (const int* k = first; k != last; ++k)
      consider(*k, true);
    if (best_k >= 0)
      labels[i] = planeColorLabel(planes[best_k], static_cast<std::size_t>(best_k));
  }
  return labels;
}

} // namespace roomscan
