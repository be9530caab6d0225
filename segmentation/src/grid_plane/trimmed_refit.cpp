// SPDX-License-Identifier: BSD-3-Clause
// The trimmed refit of a plane (step 6).
#include "trimmed_refit.h"

#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace roomscan {
namespace grid_plane {

namespace {

constexpr double kMaxRayDrop = 0.4;  ///< the largest share of a plane's points the ray bound may drop
constexpr double kRestartDrop = 0.2; ///< a first pass that drops more starts the tightening bound (see below)
constexpr int kShrinkPasses = 6;     ///< passes over which the tightening bound comes down to its floor

/** The trimming threshold: 3 sigma of the plane's residuals (sigma from the median absolute residual of at most 4096
  * evenly spaced inliers), at least inlier_distance / 4. */
float
trimThreshold(const std::vector<Eigen::Vector3f>& points, const Plane& pl, float inlier_distance)
{
  std::vector<float> sample, scratch;
  const std::size_t stride = (pl.inliers.size() + 4095) / 4096;
  for (std::size_t k = 0; k < pl.inliers.size(); k += stride)
    sample.push_back(std::abs(pl.normal.dot(points[pl.inliers[k]]) - pl.d));
  const float sigma = 1.4826f * detail::kthSmallest(sample, sample.size() / 2, scratch);
  return std::max(3.0f * sigma, 0.25f * inlier_distance);
}

/** Whether the ray bound can fall below the cap anywhere: some support cell seen so obliquely that ray_k |cos| +
  * floor < cap (|cos| lowered by the angle the cell spans; a cell's first point stands for it). */
bool
needsRayBound(const CellGrid& grid, const std::vector<int>& cells, const Eigen::Vector3f& normal, float ray_k,
              float floor, float cap)
{
  if (!(ray_k > 0))
    return false;
  for (int c : cells) {
    const Eigen::Vector3f ray = grid.points[grid.start[c]] - grid.viewpoint;
    const float len = std::max(1e-6f, ray.norm());
    if (ray_k * (std::abs(normal.dot(ray)) / len - 1.8f * grid.cell_size / len) + floor < cap)
      return true;
  }
  return false;
}

struct TrimPass
{
  std::size_t kept = 0;   ///< the kept points are inliers[0, kept)
  std::size_t in_cap = 0; ///< the points within the cap: what the plane keeps without the ray bound
  Moments dropped;
};

/** One pass: the kept points move to the front in their order (swapped, so that none is lost). */
TrimPass
trimPass(const std::vector<Eigen::Vector3f>& points, const kernels::TrimBound& bound, pcl::Indices& inliers)
{
  TrimPass r;
  std::size_t k = 0;
  for (; k + 4 <= inliers.size(); k += 4) {
    const Eigen::Vector3f* const q[4] = {&points[inliers[k]], &points[inliers[k + 1]], &points[inliers[k + 2]],
                                         &points[inliers[k + 3]]};
    const int mask = kernels::simd::trimKeep4(q, bound, r.in_cap);
    // All four kept: nothing moves when none was dropped before, and otherwise the four swaps below touch disjoint
    // places (when four or more were dropped) and are one block swap.
    if (mask == 0xF && (r.kept == k || k - r.kept >= 4)) {
      if (r.kept != k)
        std::swap_ranges(inliers.begin() + static_cast<std::ptrdiff_t>(r.kept),
                         inliers.begin() + static_cast<std::ptrdiff_t>(r.kept + 4),
                         inliers.begin() + static_cast<std::ptrdiff_t>(k));
      r.kept += 4;
      continue;
    }
    for (std::size_t j = 0; j < 4; ++j) {
      if ((mask >> j) & 1)
        std::swap(inliers[r.kept++], inliers[k + j]);
      else
        r.dropped.add(points[inliers[k + j]]);
    }
  }
  for (; k < inliers.size(); ++k) {
    const Eigen::Vector3f& x = points[inliers[k]];
    bool in_cap = false;
    const bool keep = kernels::tail::trimKeep(x, bound, in_cap);
    r.in_cap += in_cap ? 1 : 0;
    if (keep)
      std::swap(inliers[r.kept++], inliers[k]);
    else
      r.dropped.add(x);
  }
  return r;
}

} // namespace

void
trimmedRefit(const CellGrid& grid, const Moments& all, const std::vector<int>& cells, const GridPlaneParams& p,
             float noise_sigma, Plane& pl, std::vector<pcl::index_t>& original)
{
  if (pl.inliers.empty())
    return;
  const Eigen::Vector3f nrm = pl.normal;
  const float d = pl.d;
  const float thr = trimThreshold(grid.points, pl, p.inlier_distance);
  // Range noise moves a point along its ray, so it lies off its plane by at most ray_k |cos| of the angle between
  // ray and normal (plus ray_noise_floor for what does not shrink with the incidence): a plane seen at grazing
  // incidence is thin, and its points much farther off it lie on another surface within the band (the front face
  // of a slab under its top).
  const float ray_k = p.ray_noise_factor * noise_sigma;
  const float cap = std::min(thr, p.inlier_distance);
  const float floor = p.ray_noise_floor;
  bool by_ray = needsRayBound(grid, cells, nrm, ray_k, floor, cap);
  if (thr >= p.inlier_distance && !by_ray)
    return;
  // The first plane is that of all the group's points, tilted and shifted by the points of the other surface that
  // the bound is to drop (the strip of a slab's front face under its top). When the bound at full tightness drops
  // more than kRestartDrop of them against it, it drops the plane's own points too (up to kMaxRayDrop, and the
  // bound is off) and the plane converges to a compromise with the other surface. Then the refit starts again with
  // a bound that tightens over the passes: its floor starts at half the cap and halves with every pass (at most
  // kShrinkPasses times) down to ray_noise_floor, while the refitted plane moves onto the plane's own points.
  original.assign(pl.inliers.begin(), pl.inliers.end()); // (the passes permute them; copied back, not sorted)
  kernels::TrimBound bound{nrm, grid.viewpoint, d, cap, floor, ray_k * ray_k, by_ray};
  PlaneFit f;
  std::size_t n_kept = 0, n_prev = 0;
  int shrink_from = -1, at_floor = 0; // the pass at which the tightening bound started (-1: none)
  auto startOver = [&]() {            // the plane of all the group's points, and its inliers as they were
    bound.normal = nrm;
    bound.d = d;
    pl.inliers.assign(original.begin(), original.end());
  };
  for (int pass = 0;; ++pass) {
    const int shrink = shrink_from >= 0 ? pass - shrink_from : kShrinkPasses;
    bound.floor = shrink < kShrinkPasses ? std::max(floor, std::ldexp(cap, -(shrink + 1))) : floor;
    bound.by_ray = by_ray;
    const TrimPass r = trimPass(grid.points, bound, pl.inliers);
    n_kept = r.kept;
    const double in_cap = static_cast<double>(r.in_cap), kept = static_cast<double>(n_kept);
    if (by_ray && shrink_from < 0 && kept < (1.0 - kRestartDrop) * in_cap) {
      shrink_from = pass + 1; // again from the plane of all the points, with the tightening bound
      startOver();
      continue;
    }
    // A surface whose points the range noise does not explain (a real wall that is not quite flat, a cloud merged
    // from many views, a sensor with other noise) would lose a large part of itself to the bound: the noise model
    // does not hold for it, and the bound is not applied. A slab's front face is a minority.
    if (by_ray && kept < (1.0 - kMaxRayDrop) * in_cap) {
      by_ray = false;
      if (thr >= p.inlier_distance) { // as without the bound: no trimmed refit (the inliers are restored below)
        f = PlaneFit{};
        break;
      }
      startOver();
      continue; // one plain pass
    }
    // The moments of the kept points: those of all the group's points minus those of the few dropped.
    Moments m = all;
    m.subtract(r.dropped);
    f = fitPca(m);
    if (!f.ok)
      break;
    bound.normal = f.normal;
    bound.d = f.d;
    // Again against the refitted plane until the floor has come down and the kept points change by less than
    // 1/256 (at most 4 passes at the floor): the points of another surface tilt the first plane, which then loses
    // some of its own.
    const std::size_t change = n_kept > n_prev ? n_kept - n_prev : n_prev - n_kept;
    at_floor += bound.floor <= floor ? 1 : 0;
    if (!by_ray || (bound.floor <= floor && (change <= n_kept / 256 || at_floor >= 4)))
      break;
    n_prev = n_kept;
  }
  if (!f.ok) { // the refit failed or was not made: the inliers as they were
    pl.inliers.assign(original.begin(), original.end());
    return;
  }
  pl.inliers.resize(n_kept);
  pl.normal = f.normal;
  pl.d = f.d;
  pl.centroid = f.centroid;
  pl.eigenvalues = f.eigenvalues;
  pl.setInPlaneAxes(f.major);
}

} // namespace grid_plane
} // namespace roomscan
