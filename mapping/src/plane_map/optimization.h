// SPDX-License-Identifier: BSD-3-Clause
// Global optimization: poses and plane landmarks together (Kaess, "Simultaneous localization and mapping with
// infinite planes", ICRA 2015), on Ceres.
#pragma once

#include "fusion.h"

#include <roomscan/mapping/plane_map.h>

#include <vector>

namespace roomscan {
namespace plane_map {

/** \brief What the optimization did. */
struct Optimization
{
  PoseTable poses;                             ///< every pose, optimized or as it was
  bool ran = false;                            ///< false when no plane was seen by two sweeps
  int iterations = 0;                          ///< Levenberg-Marquardt iterations
  double initial_cost = 0.0, final_cost = 0.0; ///< Ceres' costs (half the weighted squared residuals)
};

/** \brief Optimizes the poses and the planes seen by at least two sweeps. Each observation's residual is the
  * point-to-plane distance of its inliers to the map plane, weighted 1 / sigma, summed exactly from the moments:
  * sum (n.(R x + t) - d)^2 = N (n.(R c + t) - d)^2 + N (R^T n)^T C (R^T n), written as 4 residuals
  * sqrt(N) / sigma (n.(R c + t) - d, L^T R^T n) with C = L L^T. Normals live on the unit sphere (Ceres'
  * SphereManifold), rotations on EigenQuaternionManifold. The first pose of `poses` (the map frame) is fixed, every
  * other gets a weak prior (pose_prior_sigma) towards its start so that directions no plane fixes stay put.
  * Deterministic: one thread, Ceres' ordering depends on the problem only. */
Optimization optimizeMap(const std::vector<MapPlane>& planes, const std::vector<MapPose>& poses,
                         const PlaneMapParams& params);

} // namespace plane_map
} // namespace roomscan
