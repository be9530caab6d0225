// SPDX-License-Identifier: BSD-3-Clause
// Closed-form motion from matched planes: weighted rotation from normals, least-squares translation from offsets.
#pragma once

#include "plane_observation.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <utility>
#include <vector>

namespace roomscan {
namespace plane_registration {

/** \brief The rotation R minimising sum w_k |n_t,k - R n_s,k|^2 (weighted Kabsch/Horn via SVD, proper rotation). */
Eigen::Matrix3d weightedRotation(const std::vector<Eigen::Vector3d>& source_normals,
                                 const std::vector<Eigen::Vector3d>& target_normals,
                                 const std::vector<double>& weights);

/** \brief The translation t minimising sum w_k (n_k . t - delta_k)^2 + prior_weight |t - prior|^2: the planes fix
  * the directions their normals span, the prior (guess or hypothesis) the rest. */
Eigen::Vector3d offsetTranslation(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& deltas,
                                  const std::vector<double>& weights, const Eigen::Vector3d& prior,
                                  double prior_weight);

/** \brief Closed-form pose of matched (source index, target index) pairs: rotation from the normals, translation
  * from n_t . t = d_t - d_s, each pair weighted by the smaller of the two planes' weights. */
Eigen::Isometry3d closedFormPose(const std::vector<PlaneObservation>& source,
                                 const std::vector<PlaneObservation>& target,
                                 const std::vector<std::pair<int, int>>& pairs, const Eigen::Vector3d& prior);

/** \brief Angle of the rotation a^T b [rad]. */
double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

} // namespace plane_registration
} // namespace roomscan
