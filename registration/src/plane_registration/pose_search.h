// SPDX-License-Identifier: BSD-3-Clause
// Translation hypotheses per rotation hypothesis, and the pose that explains the most plane area.
#pragma once

#include "rotation_hypotheses.h"

#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace roomscan {
namespace plane_registration {

/** \brief The winner of the hypothesis search. */
struct PoseSearch
{
  bool found = false;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Matching matching;  ///< of pose, over the candidates agreeing with its rotation
  int hypotheses = 0; ///< translation hypotheses scored
  int rotations = 0;  ///< rotation hypotheses searched
  /** \brief The best score of a finalist that is anotherPlace() than pose (0: none), and its pose: a score near the
    * winner's says the planes fit two places. */
  double rival_score = 0.0;
  Eigen::Isometry3d rival_pose = Eigen::Isometry3d::Identity();
};

/** \brief For each rotation, translations from three agreeing pairs of independent normals (n_t . t = d_t - d_s),
  * or, when the agreeing normals span only two directions, from two pairs and the prior (guess or zero) along the
  * third; with a guess, only translations within the window. Every pose is scored by matchPlanes() without the
  * outline test (an upper bound), the best few again with it; the highest score wins (ties: the first in
  * enumeration order). */
PoseSearch searchPoses(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
                       const std::vector<RotationHypothesis>& rotations, const PlaneRegistrationParams& params,
                       const std::optional<Eigen::Isometry3d>& guess, double source_area, double target_area);

} // namespace plane_registration
} // namespace roomscan
