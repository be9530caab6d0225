// SPDX-License-Identifier: BSD-3-Clause
#include "refinement.h"

#include <Eigen/Cholesky>

#include <array>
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

/** The source plane's centroid on the target plane (one row), and the squared point-to-plane residual of its
  * inliers, computed from their moments, for the rms. */
void
addSourceOnTarget(const PlaneObservation& s, const PlaneObservation& t, const Eigen::Isometry3d& pose, double bias,
                  NormalEquations& eq)
{
  const Eigen::Vector3d rc = pose.linear() * s.centroid;
  Vector6d j;
  j << rc.cross(t.normal), t.normal;
  const double r0 = t.normal.dot(rc + pose.translation()) - t.d;
  eq.add(j, r0, 0.5 * offsetInformation(s, t, t.v, t.u, rc + pose.translation() - t.centroid, bias));
  double cost = r0 * r0;
  for (int k = 0; k < 3; ++k) {
    const double rk = t.normal.dot(pose.linear() * s.axes[k]);
    cost += s.spread[k] * rk * rk;
  }
  eq.source_cost += s.points * cost;
  eq.source_points += s.points;
}

/** The target plane's centroid on the moved source plane (one row). */
void
addTargetOnSource(const PlaneObservation& s, const PlaneObservation& t, const Eigen::Isometry3d& pose, double bias,
                  NormalEquations& eq)
{
  const Eigen::Vector3d m = pose.linear() * s.normal;
  const Eigen::Vector3d x = t.centroid - pose.translation();
  Vector6d j;
  j << m.cross(x), -m;
  eq.add(j, m.dot(x) - s.d,
         0.5 * offsetInformation(t, s, pose.linear() * s.v, pose.linear() * s.u, x - pose.linear() * s.centroid, bias));
}

/** The moved source normal against the target normal: one row per in-plane axis of the target, weighted by the
  * tilt variance of both normals along it. Each normal's own tilt variance (sigma^2 / (points * spread)) counts, so
  * a floor seen far off in a few hundred points, whose normal range noise tilts by a degree or more, cannot claim
  * the precision of the large floor it is matched with. */
void
addNormalOnNormal(const PlaneObservation& s, const PlaneObservation& t, const Eigen::Isometry3d& pose, double bias,
                  NormalEquations& eq)
{
  const Eigen::Vector3d m = pose.linear() * s.normal;
  const Eigen::Vector3d sv = pose.linear() * s.v, su = pose.linear() * s.u;
  const std::array<Eigen::Vector3d, 2> axes = {t.v, t.u};
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d& a = axes[std::size_t(k)];
    const double variance = t.tilt_variance[std::size_t(k)] + std::pow(a.dot(sv), 2) * s.tilt_variance[0] +
                            std::pow(a.dot(su), 2) * s.tilt_variance[1];
    Vector6d j;
    j << m.cross(a), Eigen::Vector3d::Zero();
    eq.add(j, a.dot(m), 1.0 / (bias * variance));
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
    addNormalOnNormal(source[s], target[t], pose, bias, eq);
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
