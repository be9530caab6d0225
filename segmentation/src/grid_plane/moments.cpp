// SPDX-License-Identifier: BSD-3-Clause
// Moments and PCA planes; the sums themselves are kernels (grid_plane_kernels.h).
#include "moments.h"

#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <Eigen/Eigenvalues>

#include <algorithm>

namespace roomscan {
namespace grid_plane {

namespace {

/** Moments about the origin from float sums about ref (count, x, y, z, xx, xy, xz, yy, yz, zz):
  * sum (q + r)(q + r)^T = sum q q^T + r s^T + s r^T + n r r^T. */
Moments
fromRaw(const float* acc, const Eigen::Vector3f& ref)
{
  Moments m;
  m.n = acc[0];
  const Eigen::Vector3d r = ref.cast<double>(), sq(acc[1], acc[2], acc[3]);
  m.s = sq + m.n * r;
  m.xx = acc[4] + 2 * r.x() * sq.x() + m.n * r.x() * r.x();
  m.xy = acc[5] + r.x() * sq.y() + r.y() * sq.x() + m.n * r.x() * r.y();
  m.xz = acc[6] + r.x() * sq.z() + r.z() * sq.x() + m.n * r.x() * r.z();
  m.yy = acc[7] + 2 * r.y() * sq.y() + m.n * r.y() * r.y();
  m.yz = acc[8] + r.y() * sq.z() + r.z() * sq.y() + m.n * r.y() * r.z();
  m.zz = acc[9] + 2 * r.z() * sq.z() + m.n * r.z() * r.z();
  return m;
}

} // namespace

PlaneFit
fitPca(const Moments& m)
{
  PlaneFit f;
  if (m.n < 3)
    return f;
  const Eigen::Vector3d mean = m.s / m.n;
  const Eigen::Matrix3d cov = m.secondMoments() / m.n - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  // Degenerate (collinear or coincident points): the second eigenvalue vanishes.
  if (!(ev[1] > 1e-12 * std::max(1.0, ev[2])) || !es.eigenvectors().allFinite())
    return f;
  f.ok = true;
  f.normal = es.eigenvectors().col(0).normalized().cast<float>();
  f.major = es.eigenvectors().col(2).normalized().cast<float>();
  f.centroid = mean.cast<float>();
  f.d = f.normal.dot(f.centroid);
  f.eigenvalues = ev.cast<float>();
  return f;
}

Moments
bandMoments(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& nrm, float d, float band,
            const Eigen::Vector3f& ref, float* sum_e2, int* mark, int value)
{
  const kernels::RawSums s = kernels::simd::bandSums(pts, n, ref, nrm, d - nrm.dot(ref), band, mark, value);
  if (sum_e2)
    *sum_e2 = s.v[10];
  return fromRaw(s.v, ref);
}

int
bandCount(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& nrm, float d, float band,
          const Eigen::Vector3f& ref)
{
  return kernels::simd::bandCount(pts, n, ref, nrm, d - nrm.dot(ref), band);
}

Moments
labelMoments(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const int* labels, int want)
{
  return fromRaw(kernels::simd::labelSums(pts, n, ref, labels, want).v, ref);
}

} // namespace grid_plane
} // namespace roomscan
