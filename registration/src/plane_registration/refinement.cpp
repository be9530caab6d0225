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

/** Information of the offset residual between a plane's moved centroid and the other plane: both centroids' noise,
  * and the other plane's tilt uncertainty times the lever between the centroids (two parts of one floor seen from two
  * stops lie metres apart, where a tenth of a degree is millimetres). other_v, other_u: its in-plane axes in the frame
  * of the lever. */
double
offsetInformation(const PlaneObservation& moved, const PlaneObservation& other, const Eigen::Vector3d& other_v,
                  const Eigen::Vector3d& other_u, const Eigen::Vector3d& lever, double bias)
{
  const double a = other_v.dot(lever), b = other_u.dot(lever);
  const double variance = moved.sigma * moved.sigma / moved.points + other.sigma * other.sigma / other.points +
                          bias * (a * a * other.tilt_variance[0] + b * b * other.tilt_variance[1]);
  return 1.0 / variance;
}

/** The source plane's inliers on the target plane: rows for the centroid and for the spread along each axis. */
void
addSourceOnTarget(const PlaneObservation& s, const PlaneObservation& t, const Eigen::Isometry3d& pose, double bias,
                  NormalEquations& eq)
{
  const double w = 0.5 / (s.sigma * s.sigma);
  const Eigen::Vector3d rc = pose.linear() * s.centroid;
  Vector6d j;
  j << rc.cross(t.normal), t.normal;
  const double r0 = t.normal.dot(rc + pose.translation()) - t.d;
  eq.add(j, r0, 0.5 * offsetInformation(s, t, t.v, t.u, rc + pose.translation() - t.centroid, bias));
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
addTargetOnSource(const PlaneObservation& s, const PlaneObservation& t, const Eigen::Isometry3d& pose, double bias,
                  NormalEquations& eq)
{
  const double w = 0.5 / (t.sigma * t.sigma);
  const Eigen::Vector3d m = pose.linear() * s.normal;
  const Eigen::Vector3d x = t.centroid - pose.translation();
  Vector6d j;
  j << m.cross(x), -m;
  eq.add(j, m.dot(x) - s.d,
         0.5 * offsetInformation(t, s, pose.linear() * s.v, pose.linear() * s.u, x - pose.linear() * s.centroid, bias));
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
          const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& pose, double bias)
{
  NormalEquations eq;
  for (const auto& [s, t] : pairs) {
    addSourceOnTarget(source[s], target[t], pose, bias, eq);
    addTargetOnSource(source[s], target[t], pose, bias, eq);
  }
  return eq;
}

} // namespace

Refinement
refinePose(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
           const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& initial,
           const Eigen::Isometry3d& prior, const Matrix6d& prior_information, int iterations, double normal_bias)
{
  Eigen::Isometry3d pose = initial;
  for (int it = 0; it < iterations; ++it) {
    NormalEquations eq = linearise(source, target, pairs, pose, normal_bias);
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
  const NormalEquations eq = linearise(source, target, pairs, pose, normal_bias);
  Refinement out;
  out.pose = pose;
  out.information = eq.h;
  out.rms = eq.source_points > 0.0 ? std::sqrt(eq.source_cost / eq.source_points) : 0.0;
  return out;
}

} // namespace plane_registration
} // namespace roomscan
