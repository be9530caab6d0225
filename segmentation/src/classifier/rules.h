// SPDX-License-Identifier: BSD-3-Clause
// PlaneClassifier's rules (its class comment lists them) for one up direction.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace roomscan::classifier {

/** \brief The classes the rules give every plane for one up direction. */
struct RuleResult
{
  std::vector<PlaneClass> label;       ///< per plane
  std::vector<float> confidence;       ///< per plane, in [0.5, 1]
  std::vector<int> host;               ///< per plane: the wall a door, window, cupboard or wall piece belongs to
  std::optional<float> floor_height;   ///< <up, x> of the floor [m]
  std::optional<float> ceiling_height; ///< <up, x> of the ceiling [m]
};

/** \brief Applies rules 1 to 10 of PlaneClassifier with up (unit) and the sensor at sensor_origin.
  * \param[in] patches_below_floor rule 1 passes over a patch just below a much larger horizontal plane. The up
  *            search scores its readings without it: it changes which plane a wrong reading takes for the floor,
  *            and with it 69 % of the simulated faces of the auto-up test came out right instead of 87 %.
  */
RuleResult applyRules(const std::vector<Plane>& planes, const Eigen::Vector3f& up, const Eigen::Vector3f& sensor_origin,
                      const PlaneClassifier::Params& params, bool patches_below_floor = true);

} // namespace roomscan::classifier
