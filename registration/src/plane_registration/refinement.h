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

/** \brief Gauss-Newton over the matched pairs on three kinds of rows, each weighted by its own variance:
  * - each plane's centroid on the other plane (source on target and target on the moved source); the variance is
  *   both centroids' noise plus the other plane's tilt variance times the lever between the centroids squared;
  * - the moved source normal against the target normal, along each in-plane axis of the target; the variance is
  *   both normals' tilt variances along that axis.
  * Tilt variances are PlaneObservation::tilt_variance times normal_bias. Weighing a pair by both normals' errors
  * (rather than each plane's inliers on the other plane, as if that plane were exact) keeps a small plane seen far
  * off, whose normal range noise tilts by a degree, from claiming the precision of its large partner.
  * A prior towards `prior` (information prior_information, rotation then translation, [1/rad^2] and [1/m^2]) fills
  * the directions no plane fixes: weak everywhere, strong along the directions found unconstrained.
  * Refinement::rms is the point-to-plane rms of the source inliers on their target planes, from their moments.
  * \param[in] pairs (source index, target index) */
Refinement refinePose(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
                      const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& initial,
                      const Eigen::Isometry3d& prior, const Eigen::Matrix<double, 6, 6>& prior_information,
                      int iterations, double normal_bias);

} // namespace plane_registration
} // namespace roomscan
