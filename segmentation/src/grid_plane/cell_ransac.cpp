// SPDX-License-Identifier: BSD-3-Clause
// RANSAC and PCA in one cell (the paper's step 2), and the noise the cells measure.
#include "cell_fitting.h"
#include "grid_keys.h"

#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace roomscan {
namespace grid_plane {

Moments
cellMoments(const CellResult& c)
{
  Moments m;
  const PlaneFit& f = c.fit;
  m.n = c.inliers;
  const Eigen::Vector3d mean = f.centroid.cast<double>(), e0 = f.normal.cast<double>(), e2 = f.major.cast<double>();
  const Eigen::Vector3d e1 = e0.cross(e2);
  const Eigen::Vector3d ev = f.eigenvalues.cast<double>();
  m.s = m.n * mean;
  const Eigen::Matrix3d ss = m.n * (mean * mean.transpose() + ev[0] * e0 * e0.transpose() +
                                    ev[1] * e1 * e1.transpose() + ev[2] * e2 * e2.transpose());
  m.xx = ss(0, 0);
  m.xy = ss(0, 1);
  m.xz = ss(0, 2);
  m.yy = ss(1, 1);
  m.yz = ss(1, 2);
  m.zz = ss(2, 2);
  return m;
}

CellResult
fitCell(const Eigen::Vector3f* pts, int n, const GridPlaneParams& p, std::uint64_t stream)
{
  CellResult r;
  std::uint64_t state = stream;
  auto next = [&state]() {
    state += 0x9E3779B97F4A7C15ULL;
    return mix64(state);
  };
  const float t = p.inlier_distance;
  // Hypotheses are scored on an evenly spaced subset of a large cell (the samples come from all its points).
  kernels::ScoreSet subset;
  subset.n = std::min(n, kernels::kScorePoints);
  Eigen::Vector3f ref = Eigen::Vector3f::Zero(); // the subset's mean: the inlier moments are summed about it
  for (int k = 0; k < subset.n; ++k) {
    const Eigen::Vector3f& q =
      pts[n > kernels::kScorePoints ? static_cast<std::int64_t>(k) * n / kernels::kScorePoints : k];
    subset.x[k] = q.x();
    subset.y[k] = q.y();
    subset.z[k] = q.z();
    ref += q;
  }
  ref /= static_cast<float>(subset.n);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3f best_n = Eigen::Vector3f::Zero();
  float best_d = 0;
  int iterations = p.ransac_iterations, done = 0, attempts = 0;
  const int max_attempts = 3 * p.ransac_iterations + 16;
  const double log_fail = p.ransac_confidence > 0 ? std::log(1.0 - std::min(p.ransac_confidence, 0.999999)) : 0.0;
  while (done < iterations && attempts < max_attempts) {
    ++attempts;
    const int i0 = static_cast<int>(next() % n), i1 = static_cast<int>(next() % n), i2 = static_cast<int>(next() % n);
    if (i0 == i1 || i1 == i2 || i0 == i2)
      continue;
    const Eigen::Vector3f e1 = pts[i1] - pts[i0], e2 = pts[i2] - pts[i0];
    Eigen::Vector3f nrm = e1.cross(e2);
    const float len = nrm.norm();
    // Collinear or duplicate samples: the triangle must have a real area relative to its edges.
    if (!(len > 1e-3f * std::max(e1.squaredNorm(), e2.squaredNorm())) || !(len > 1e-12f))
      continue;
    ++done;
    nrm /= len;
    const float dd = nrm.dot(pts[i0]);
    // Scored on at most kernels::kScorePoints evenly spaced points of the cell, in float (a cell's score needs no more).
    int inl = 0;
    const double score = kernels::simd::scoreHypothesis(subset, nrm, dd, t, p.score == RansacScore::msac, inl);
    if (score < best) {
      best = score;
      best_n = nrm;
      best_d = dd;
      if (p.ransac_confidence > 0) {
        const double w = static_cast<double>(inl) / subset.n;
        const double w3 = w * w * w;
        if (w3 >= 1.0 - 1e-12) {
          iterations = done;
        } else if (w3 > 0) {
          const double need = log_fail / std::log(1.0 - w3);
          if (need < iterations)
            iterations = std::max(1, static_cast<int>(std::ceil(need)));
        }
      }
    }
  }
  if (done == 0)
    return r; // every sample degenerate: collinear or duplicate points
  const Moments m = bandMoments(pts, n, best_n, best_d, t, ref);
  r.inliers = static_cast<int>(m.n);
  if (r.inliers < 3)
    return r;
  r.fit = fitPca(m);
  // A cell whose inliers are (nearly) one scan line has no defined plane: the orientation around the line
  // would be noise. Require a real spread across the line and a clearly smallest direction.
  const float min_spread = std::max(0.5f * p.inlier_distance, 0.1f * p.cell_size);
  if (r.fit.ok && r.fit.eigenvalues[1] < min_spread * min_spread) {
    r.fit.ok = false;
    r.narrow = true;
  }
  if (r.fit.ok && r.fit.eigenvalues[0] > 0.25f * r.fit.eigenvalues[1])
    r.fit.ok = false;
  return r;
}

/** Range noise sigma of the sensor [m]: the median, over planar cells facing the viewpoint (incidence below
  * 60 deg), of 1.4826 x the median absolute residual of the cell's points to its plane, divided by the cosine
  * of the incidence angle (range noise acts along the ray). 0 when no cell qualifies. */
float
estimateNoise(const CellGrid& grid, const std::vector<CellResult>& cells)
{
  const std::vector<Eigen::Vector3f>& sorted = grid.points;
  const std::vector<int>& start = grid.start;
  const Eigen::Vector3f& viewpoint = grid.viewpoint;
  const int threads = grid.threads;
  (void)threads; // (without OpenMP)
  const int cell_count = static_cast<int>(cells.size());
  std::vector<float> cell_sigma(cell_count, -1.0f); // -1: the cell does not take part
#pragma omp parallel num_threads(threads)
  {
    std::vector<float> r, scratch;
#pragma omp for schedule(dynamic, 64)
    for (int c = 0; c < cell_count; ++c) {
      const PlaneFit& f = cells[c].fit;
      if (!f.ok)
        continue;
      const Eigen::Vector3f ray = f.centroid - viewpoint;
      const float cos_incidence = std::abs(f.normal.dot(ray)) / std::max(1e-6f, ray.norm());
      if (cos_incidence < 0.5f)
        continue;
      r.clear();
      const int stride = (start[c + 1] - start[c] + 63) / 64; // 64 evenly spaced points are enough for a median
      for (int k = start[c]; k < start[c + 1]; k += stride)
        r.push_back(std::abs(f.normal.dot(sorted[k]) - f.d));
      cell_sigma[c] = 1.4826f * detail::kthSmallest(r, r.size() / 2, scratch) / cos_incidence;
    }
  }
  std::vector<float> sigma;
  for (float v : cell_sigma)
    if (v >= 0)
      sigma.push_back(v);
  if (sigma.empty())
    return 0.0f;
  std::vector<float> scratch;
  return detail::kthSmallest(sigma, sigma.size() / 2, scratch);
}

} // namespace grid_plane
} // namespace roomscan
