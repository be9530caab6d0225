// SPDX-License-Identifier: BSD-3-Clause
// Association: which map planes each sweep plane is the same surface as.
#pragma once

#include <roomscan/mapping/plane_map.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace roomscan {
namespace plane_map {

/** \brief Per observation the ids of the map planes it may join, closest outline first (ties: lower id); empty: a new
  * plane. */
struct Association
{
  std::vector<std::vector<int>> matches;
};

/** \brief A sweep plane (moved into the map frame by pose) joins a map plane when their normals, same orientation,
  * are within association_angle_deg, its centroid lies within association_offset plus association_sigmas standard
  * deviations of the map plane's offset there, and the convex hulls of their outlines, on the map plane, overlap or
  * are at most max_outline_gap apart. Two coplanar desks with floor between them stay apart; a sweep plane joining
  * two map planes (a wall once seen in pieces) tells the caller to merge them. */
Association associate(const std::vector<MapObservation>& observations, const Eigen::Isometry3d& pose,
                      const std::vector<MapPlane>& planes, const PlaneMapParams& params);

/** \brief Distance between two convex polygons (counter-clockwise), 0 when they overlap; infinite when one is empty. */
double convexGap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

/** \brief The area the convex hulls of two map planes' outlines (projected on the first's plane) share, as a share of
  * the smaller one's, in [0, 1]. */
double outlineOverlap(const MapPlane& a, const MapPlane& b);

} // namespace plane_map
} // namespace roomscan
