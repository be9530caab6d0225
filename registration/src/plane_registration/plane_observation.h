// SPDX-License-Identifier: BSD-3-Clause
// Stage 1 of registerPlanes: each plane as an observation with its size, moments and weight.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/registration/plane_registration.h>

#include <Eigen/Core>

#include <array>
#include <vector>

#include <Eigen/StdVector>

namespace roomscan {
namespace plane_registration {

/** \brief A plane in double precision with what the search and the refinement need. */
struct PlaneObservation
{
  int id = -1;                         ///< Plane::id
  Eigen::Vector3d normal;              ///< unit, towards the sensor
  double d = 0.0;                      ///< <normal, x> = d [m]
  Eigen::Vector3d centroid;            ///< of the inliers [m]
  std::array<Eigen::Vector3d, 3> axes; ///< normal, minor in-plane axis v, major in-plane axis u
  std::array<double, 3> spread{};      ///< inliers' variance along each axis [m^2]
  double points = 0.0;                 ///< inliers (or the equivalent of the area when none are given)
  double sigma = 0.0;                  ///< point-to-plane noise of the inliers, the rms floored at 2 mm [m]
  double weight = 0.0;                 ///< points / sigma^2: the information one unit of residual carries [1/m^2]
  /** \brief Variance of the normal's tilt towards each in-plane axis (v, u): sigma^2 / (points * spread along it);
    * the plane's height at an in-plane offset (a, b) along (v, u) is then uncertain by a^2 tilt[0] + b^2 tilt[1]. */
  std::array<double, 2> tilt_variance{};
  double area = 0.0;                  ///< Plane::area() [m^2]
  Eigen::Vector3d u, v;               ///< in-plane axes (unit)
  Eigen::Vector2d rect_min, rect_max; ///< in-plane rectangle about the centroid along (u, v) [m]
  std::vector<Eigen::Vector2d> hull;  ///< convex hull of the outline (or the rectangle), (u, v) about the centroid [m]
  double radius = 0.0;                ///< largest distance of a hull vertex from the centroid [m]
};

/** \brief Most vertices a PlaneObservation::hull has. */
constexpr std::size_t kMaxHullVertices = 12;

/** \brief The planes large enough to take part (Params::min_plane_points and min_plane_area) with finite
  * coefficients, in input order. The normal's variance about u and v is sigma^2 / (points * spread), which the
  * moments carry implicitly: the refinement's point-to-plane residuals are computed from them. */
std::vector<PlaneObservation> observePlanes(const std::vector<Plane>& planes, const PlaneRegistrationParams& params);

/** \brief Number of normal directions, parallel within min_angle [rad] (sign ignored), that planes span; each
  * direction is counted when some plane has it (greedy in input order, so deterministic). */
int countDirections(const std::vector<PlaneObservation>& planes, double min_angle);

} // namespace plane_registration
} // namespace roomscan
