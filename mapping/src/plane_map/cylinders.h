// SPDX-License-Identifier: BSD-3-Clause
// Cylinder landmarks: a sweep's cylinders as observations, their association with the map's, and their fusion.
#pragma once

#include "fusion.h"

#include <roomscan/mapping/plane_map.h>

#include <vector>

namespace roomscan {
namespace plane_map {

/** \brief A cylinder of one sweep and its inliers (indices into the sweep's cloud). */
struct SweepCylinder
{
  MapCylinderObservation observation;
  std::vector<int> inliers;
};

/** \brief The cylinders of one sweep (sensor frame) among the points its planes leave. CylinderParams::up (zero =
  * unknown) is in the map frame and turned into the sweep's frame by pose, its pose in the map frame. */
std::vector<SweepCylinder> observeCylinders(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                            const std::vector<Plane>& planes, const Eigen::Isometry3d& pose,
                                            const CylinderParams& params, int sweep);

/** \brief The observation moved by pose (sensor frame into the map frame). */
MapCylinderObservation moved(const MapCylinderObservation& observation, const Eigen::Isometry3d& pose);

/** \brief Whether an observation (map frame) is the map cylinder: axes within cylinder_join_angle_deg, the axis
  * lines within cylinder_join_distance at the observation's middle, radii within it too, and extents along the
  * axis overlapping or apart by less than it. */
bool sameCylinder(const MapCylinder& cylinder, const MapCylinderObservation& observation, const PlaneMapParams& params);

/** \brief Refits cylinder from its observations under poses (those of sweeps missing from poses are ignored): the
  * inlier-weighted mean axis (signs as the first's), radius and axis middle; the extent is the union of theirs, and
  * axis_point the axis' point at its low end (extent from 0). */
void fuseCylinder(MapCylinder& cylinder, const PoseTable& poses);

} // namespace plane_map
} // namespace roomscan
