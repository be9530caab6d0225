// SPDX-License-Identifier: BSD-3-Clause
// Refinement: symmetric point-to-plane alignment of the matched planes' inliers, computed from their moments.
#pragma once

#include "plane_observation.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <utility>
#include <vector>

namespace roomscan {
namespace plane_registration {

/** \brief The refined pose and what the planes say about it. */
struct Refinement
{
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero(); ///< J^T W J (rotation, translation)
  double rms = 0.0; ///< rms point-to-plane residual of the source inliers on their target planes [m]
};

/** \brief Gauss-Newton on sum over pairs of the squared distances of the source plane's inliers to the target plane
  * and of the target plane's inliers to the moved source plane, each side weighted by 1 / (2 sigma^2) so that every
  * point counts once. The sum over a plane's N inliers of (a . x - b)^2 is N (a . c - b)^2 + N a^T C a with the
  * centroid c and covariance C, so the moments give the exact point-to-plane cost of all inliers.
  * A prior towards `prior` (information prior_information, rotation then translation, [1/rad^2] and [1/m^2]) fills
  * the directions no plane fixes: weak everywhere, strong along the directions found unconstrained.
  * The centroid rows are weighted by the offset's variance instead of each point's: it grows with the distance
  * between the two centroids times the other plane's tilt uncertainty (PlaneObservation::normal_variance times
  * normal_bias).
  * \param[in] pairs (source index, target index) */
Refinement refinePose(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
                      const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& initial,
                      const Eigen::Isometry3d& prior, const Eigen::Matrix<double, 6, 6>& prior_information,
                      int iterations, double normal_bias);

} // namespace plane_registration
} // namespace roomscan
