// SPDX-License-Identifier: BSD-3-Clause
// Degeneracy: which directions of the motion the matched planes constrain, and the covariance that says so.
#pragma once

#include <roomscan/registration/plane_registration.h>

#include <Eigen/Core>

#include <vector>

namespace roomscan {
namespace plane_registration {

/** \brief The directions the planes leave open and the pose covariance. */
struct Constraints
{
  std::vector<Eigen::Vector3d> free_translation; ///< unit directions (target frame)
  std::vector<Eigen::Vector3d> free_rotation;    ///< unit axes (target frame)
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

/** \brief Eigen-decomposes the translation and rotation blocks of the information matrix, each marginalised over
  * the other (Schur complement), and reports the eigenvectors whose eigenvalue is below
  * Params::translation_information_min or rotation_information_min. The covariance is the inverse of the
  * information with those directions' information replaced by 1 / unconstrained_sigma^2 (and a weak prior of the
  * same size on every direction, so it always exists). Eigenvectors are signed so that their largest component is
  * positive (deterministic output). */
Constraints analyseConstraints(const Eigen::Matrix<double, 6, 6>& information, const PlaneRegistrationParams& params);

} // namespace plane_registration
} // namespace roomscan
