// SPDX-License-Identifier: BSD-3-Clause
// Which source planes a motion maps onto which target planes: candidates, agreement and the score of a motion.
#pragma once

#include "plane_observation.h"

#include <Eigen/Geometry>

#include <optional>
#include <utility>
#include <vector>

namespace roomscan {
namespace plane_registration {

/** \brief A source and a target plane that may be the same surface (indices into the observation vectors). */
struct CandidatePair
{
  int s = -1, t = -1;
  double weight = 0.0; ///< the smaller of the two areas [m^2]: what matching them explains
};

/** \brief Pairs with compatible areas (Params::max_area_ratio) and, with a guess, that the guessed motion maps
  * onto each other within the search window; by source then target index. */
std::vector<CandidatePair> candidatePairs(const std::vector<PlaneObservation>& source,
                                          const std::vector<PlaneObservation>& target,
                                          const PlaneRegistrationParams& params,
                                          const std::optional<Eigen::Isometry3d>& guess);

/** \brief Distance between the source plane's outline hull, moved by pose and projected onto the target plane, and
  * the target's outline hull, in the target's (u, v); 0 when they overlap [m]. Planes that agree in n and d but lie
  * apart (two desks at one height) have a gap. Exact up to stop_beyond [m]; beyond, some value above it (the bounding
  * circles' gap, which is cheaper). */
double outlineGap(const PlaneObservation& source, const PlaneObservation& target, const Eigen::Isometry3d& pose,
                  double stop_beyond);

/** \brief The matched pairs of a motion and what they explain. */
struct Matching
{
  std::vector<std::pair<int, int>> pairs; ///< (source index, target index), in candidate order
  double score = 0.0;                     ///< area of the planes matched, of both sweeps, each plane once [m^2]
  double explained = 0.0;                 ///< smaller of the two sweeps' shares of area matched, in [0, 1]
};

/** \brief Every candidate pair the motion maps onto each other: normals within the angle tolerance, offsets within
  * the offset tolerance, outline hulls within max_outline_gap. A plane may match several (a wall split by an occluder
  * in one sweep and not in the other): all are the same surface.
  * \param[in] source_area, target_area the sweeps' total plane areas [m^2]
  * \param[in] check_outlines false skips the outline test (a cheap upper bound of the score) */
Matching matchPlanes(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
                     const std::vector<CandidatePair>& candidates, const Eigen::Isometry3d& pose,
                     const PlaneRegistrationParams& params, double source_area, double target_area,
                     bool check_outlines = true);

} // namespace plane_registration
} // namespace roomscan
