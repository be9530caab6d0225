// SPDX-License-Identifier: BSD-3-Clause
#include "constraints.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace roomscan {
namespace plane_registration {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

Eigen::Vector3d
canonicalSign(Eigen::Vector3d v)
{
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return v[k] < 0 ? Eigen::Vector3d(-v) : v;
}

/** The eigenvectors of the marginal information of block `first` (0 rotation, 3 translation) below threshold. */
std::vector<Eigen::Vector3d>
freeDirections(const Matrix6d& info, int first, double threshold, double prior)
{
  const int other = 3 - first;
  const Eigen::Matrix3d a = info.block<3, 3>(first, first);
  const Eigen::Matrix3d b = info.block<3, 3>(first, other);
  const Eigen::Matrix3d c = info.block<3, 3>(other, other) + prior * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d marginal = a - b * c.ldlt().solve(b.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (marginal + marginal.transpose()));
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < 3; ++k)
    if (eig.eigenvalues()[k] < threshold)
      out.push_back(canonicalSign(eig.eigenvectors().col(k)));
  return out;
}

} // namespace

Constraints
analyseConstraints(const Matrix6d& information, const PlaneRegistrationParams& params)
{
  const double prior = 1.0 / (params.unconstrained_sigma * params.unconstrained_sigma);
  Constraints out;
  out.free_rotation = freeDirections(information, 0, params.rotation_information_min, prior);
  out.free_translation = freeDirections(information, 3, params.translation_information_min, prior);
  // Remove what the data say along the free directions (a little, below the threshold) and put the prior there.
  Matrix6d info = information + prior * Matrix6d::Identity();
  auto release = [&](const Eigen::Vector3d& dir, int first) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e.segment<3>(first) = dir;
    // Project the direction out of the information (keeping it symmetric), then give it the prior alone.
    const Matrix6d p = Matrix6d::Identity() - e * e.transpose();
    info = p * info * p + prior * e * e.transpose();
  };
  for (const auto& d : out.free_rotation)
    release(d, 0);
  for (const auto& d : out.free_translation)
    release(d, 3);
  out.covariance = info.ldlt().solve(Matrix6d::Identity());
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose());
  return out;
}

} // namespace plane_registration
} // namespace roomscan
