// SPDX-License-Identifier: BSD-3-Clause
// Labelling: the points a sweep left without a plane, against the landmarks of the whole map; and the
// landmarks of one view that a later view sees other surfaces through.
#pragma once

#include <roomscan/mapping/plane_map.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace roomscan {
namespace plane_map {

/** \brief Per point (sensor frame of a sweep at `pose`): the nearest map plane within band_sigmas standard deviations
  * of that plane's points, whose outline its projection lies within margin of; -1 when none. A plane that would take
  * fewer than min_points of them takes none: in the sweep's labels they would show as a stray patch. */
std::vector<int> nearestMapPlane(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& pose,
                                 const std::vector<MapPlane>& planes, double band_sigmas, double margin,
                                 int min_points);

/** \brief The map planes that one earlier sweep alone observed and on whose place this sweep (at `pose`, its points'
  * map ids in `labels`) put points of other planes: at least share times the plane's own point count within
  * band_sigmas standard deviations of it and over its outline. A plane across the edge of a door or a window mixes
  * two surfaces from one viewpoint; the next view sees the two surfaces there. */
std::vector<int> contradictedPlanes(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& labels,
                                    int sweep, const Eigen::Isometry3d& pose, const std::vector<MapPlane>& planes,
                                    double band_sigmas, double share);

} // namespace plane_map
} // namespace roomscan
