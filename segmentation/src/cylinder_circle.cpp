// SPDX-License-Identifier: BSD-3-Clause
// Cylinder helper: the least-squares circle of a cross-section, and the basis of the plane it lies in.
#include "cylinders/stages.h"

#include <Eigen/Dense>

#include <cmath>

namespace roomscan::cylinders {

void
orthonormalBasis(const Eigen::Vector3f& axis, Eigen::Vector3f& e1, Eigen::Vector3f& e2)
{
  // Cross with the coordinate axis least aligned with `axis`, so the product is never small.
  Eigen::Index k = 0;
  axis.cwiseAbs().minCoeff(&k);
  e1 = axis.cross(Eigen::Vector3f::Unit(k)).normalized();
  e2 = axis.cross(e1);
}

double
fitCircle(const std::vector<Eigen::Vector2d>& q, Eigen::Vector2d& centre, double& radius)
{
  const std::size_t n = q.size();
  if (n < 3)
    return -1.0;
  // Algebraic (Kasa) fit about the mean: x^2 + y^2 + D x + E y + F = 0 is linear in D, E, F.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : q)
    mean += p;
  mean /= static_cast<double>(n);
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& p : q) {
    const Eigen::Vector2d d = p - mean;
    const Eigen::Vector3d row(d.x(), d.y(), 1.0);
    A += row * row.transpose();
    b -= row * d.squaredNorm();
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  if (!s.allFinite())
    return -1.0;
  Eigen::Vector2d c = mean + Eigen::Vector2d(-s[0] / 2, -s[1] / 2);
  double r2 = s[0] * s[0] / 4 + s[1] * s[1] / 4 - s[2];
  if (!(r2 > 0.0))
    return -1.0;
  double r = std::sqrt(r2);
  // Gauss-Newton on sum (|p - c| - r)^2: the algebraic fit is biased on short arcs.
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const auto& p : q) {
      const Eigen::Vector2d d = p - c;
      const double dist = d.norm();
      if (dist < 1e-12)
        continue;
      const Eigen::Vector3d J(-d.x() / dist, -d.y() / dist, -1.0);
      const double res = dist - r;
      JtJ += J * J.transpose();
      Jtr += J * res;
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite())
      break;
    c += step.head<2>();
    r += step[2];
    if (step.norm() < 1e-9)
      break;
  }
  if (!(r > 0.0) || !c.allFinite())
    return -1.0;
  double sq = 0.0;
  for (const auto& p : q)
    sq += std::pow((p - c).norm() - r, 2);
  centre = c;
  radius = r;
  return std::sqrt(sq / static_cast<double>(n));
}

} // namespace roomscan::cylinders
