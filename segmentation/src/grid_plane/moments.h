// SPDX-License-Identifier: BSD-3-Clause
// Moments of point sets and the plane they define (PCA): what every step of the extraction fits planes with.
#pragma once

#include <Eigen/Core>

namespace roomscan {
namespace grid_plane {

/** First and second moments of a point set, accumulated in double. */
struct Moments
{
  double n = 0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0; // the second moments (symmetric)
  void add(const Eigen::Vector3f& p) { add(p.cast<double>(), 1.0); }
  /** Adds point q with weight w. */
  void add(const Eigen::Vector3d& q, double w)
  {
    const Eigen::Vector3d wq = w * q;
    n += w;
    s += wq;
    xx += wq.x() * q.x();
    xy += wq.x() * q.y();
    xz += wq.x() * q.z();
    yy += wq.y() * q.y();
    yz += wq.y() * q.z();
    zz += wq.z() * q.z();
  }
  void add(const Moments& o)
  {
    n += o.n;
    s += o.s;
    xx += o.xx;
    xy += o.xy;
    xz += o.xz;
    yy += o.yy;
    yz += o.yz;
    zz += o.zz;
  }
  void subtract(const Moments& o)
  {
    n -= o.n;
    s -= o.s;
    xx -= o.xx;
    xy -= o.xy;
    xz -= o.xz;
    yy -= o.yy;
    yz -= o.yz;
    zz -= o.zz;
  }
  Eigen::Matrix3d secondMoments() const
  {
    Eigen::Matrix3d m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
};

/** A plane fitted by PCA, with its spread. */
struct PlaneFit
{
  bool ok = false;
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float d = 0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f eigenvalues = Eigen::Vector3f::Zero(); // ascending
  Eigen::Vector3f major = Eigen::Vector3f::UnitX();
};

/** The plane of the points whose moments are m: through their mean, normal to the direction of least spread.
  * Not ok for fewer than three points or (nearly) collinear ones. */
PlaneFit fitPca(const Moments& m);

/** Moments of the points pts[0, n) within band of the plane (nrm, d), |nrm.x - d| < band. Summed in float about ref
  * (a point near them: a cell's points lie within a cell of it, so float loses nothing that matters), returned in
  * double about the origin. sum_e2 (when given) gets the sum of their squared residuals; with mark given, mark[i]
  * becomes `value` for the points within the band and -1 for the others. */
Moments bandMoments(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& nrm, float d, float band,
                    const Eigen::Vector3f& ref, float* sum_e2 = nullptr, int* mark = nullptr, int value = 0);

/** How many points bandMoments() with the same arguments sums (the same arithmetic, without the sums). */
int bandCount(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& nrm, float d, float band,
              const Eigen::Vector3f& ref);

/** Moments of the points pts[0, n) with labels[i] == want, summed in float about ref. */
Moments labelMoments(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const int* labels, int want);

} // namespace grid_plane
} // namespace roomscan
