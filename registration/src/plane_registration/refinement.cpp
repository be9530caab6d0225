// SPDX-License-Identifier: BSD-3-Clause
#include "refinement.h"

#include <Eigen/Cholesky>

#include <cmath>

namespace roomscan {
namespace plane_registration {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/** Normal equations of one pose: H = J^T W J, g = J^T W r, and the source side's squared residual sum. */
struct NormalEquations
{
  Matrix6d h = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double source_cost = 0.0, source_points = 0.0;

  void add(const Vector6d& j, double r, double w)
  {
    h.noalias() += w * j * j.transpose();
    g.noalias() += w * r * j;
  }
};

/** The source plane's inliers on the target plane: rows for the centroid and for the spread along each axis. */
void
addSourceOnTarget(const PlaneObservation& s, const PlaneObservation& t, const Eigen::Isometry3d& pose,
                  NormalEquations& eq)
{
  const double w = 0.5 / (s.sigma * s.sigma);
  const Eigen::Vector3d rc = pose.linear() * s.centroid;
  const double root_n = std::sqrt(s.points);
  Vector6d j;
  j << rc.cross(t.normal), t.normal;
  const double r0 = t.normal.dot(rc + pose.translation()) - t.d;
  eq.add(root_n * j, root_n * r0, w);
  double cost = r0 * r0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d m = pose.linear() * s.axes[k];
    const double root = std::sqrt(s.points * s.spread[k]);
    const double rk = t.normal.dot(m);
    j << m.cross(t.normal), Eigen::Vector3d::Zero();
    eq.add(root * j, root * rk, w);
    cost += s.spread[k] * rk * rk;
  }
  eq.source_cost += s.points * cost;
  eq.source_points += s.points;
}

/** The target plane's inliers on the moved source plane. */
void
addTargetOnSource(const PlaneObservation& s, const PlaneObservation& t, const Eigen::Isometry3d& pose,
                  NormalEquations& eq)
{
  const double w = 0.5 / (t.sigma * t.sigma);
  const Eigen::Vector3d m = pose.linear() * s.normal;
  const Eigen::Vector3d x = t.centroid - pose.translation();
  const double root_n = std::sqrt(t.points);
  Vector6d j;
  j << m.cross(x), -m;
  eq.add(root_n * j, root_n * (m.dot(x) - s.d), w);
  for (int k = 0; k < 3; ++k) {
    const double root = std::sqrt(t.points * t.spread[k]);
    j << m.cross(t.axes[k]), Eigen::Vector3d::Zero();
    eq.add(root * j, root * m.dot(t.axes[k]), w);
  }
}

Eigen::Vector3d
rotationLog(const Eigen::Matrix3d& r)
{
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

NormalEquations
linearise(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
          const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& pose)
{
  NormalEquations eq;
  for (const auto& [s, t] : pairs) {
    addSourceOnTarget(source[s], target[t], pose, eq);
    addTargetOnSource(source[s], target[t], pose, eq);
  }
  return eq;
}

} // namespace

Refinement
refinePose(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
           const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& initial,
           const Eigen::Isometry3d& prior, const Matrix6d& prior_information, int iterations)
{
  Eigen::Isometry3d pose = initial;
  for (int it = 0; it < iterations; ++it) {
    NormalEquations eq = linearise(source, target, pairs, pose);
    Vector6d prior_residual;
    prior_residual << rotationLog(pose.linear() * prior.linear().transpose()), pose.translation() - prior.translation();
    eq.h += prior_information;
    eq.g += prior_information * prior_residual;
    const Vector6d step = -eq.h.ldlt().solve(eq.g);
    const double angle = step.head<3>().norm();
    Eigen::Matrix3d dr = Eigen::Matrix3d::Identity();
    if (angle > 0.0)
      dr = Eigen::AngleAxisd(angle, step.head<3>() / angle).toRotationMatrix();
    pose.linear() = dr * pose.linear();
    pose.translation() += step.tail<3>();
    // Re-orthonormalise: many small left products drift from SO(3) in the last bits.
    pose.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
    if (angle < 1e-10 && step.tail<3>().norm() < 1e-10)
      break;
  }
  const NormalEquations eq = linearise(source, target, pairs, pose);
  Refinement out;
  out.pose = pose;
  out.information = eq.h;
  out.rms = eq.source_points > 0.0 ? std::sqrt(eq.source_cost / eq.source_points) : 0.0;
  return out;
}

} // namespace plane_registration
} // namespace roomscan
