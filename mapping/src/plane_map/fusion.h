// SPDX-License-Identifier: BSD-3-Clause
// Fusion: sweep planes as observations, and a map plane as the information-weighted fit to all its observations.
#pragma once

#include <roomscan/mapping/plane_map.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <map>
#include <optional>
#include <vector>

namespace roomscan {
namespace plane_map {

/** \brief Poses by sweep index. */
using PoseTable = std::map<int, Eigen::Isometry3d>;

/** \brief The observation of an extracted plane (sensor frame), none when its geometry is not finite. */
std::optional<MapObservation> observe(const Plane& plane, int sweep);

/** \brief Refits plane from its observations under poses: the weighted mean and scatter of all inliers (each point
  * weighted 1 / sigma^2 of its observation) give normal (oriented like the observations' normals), d, centroid,
  * axes and eigenvalues; the information of (a, b, d) is summed exactly from the moments and inverted, times
  * inflation (the registration's covariance_inflation); the outline is the convex hull of all outlines projected
  * on the plane. Observations of sweeps missing from poses are ignored. */
void fusePlane(MapPlane& plane, const PoseTable& poses, double inflation);

/** \brief Splits an observation that spans map planes a sweep saw apart (two desks a viewpoint saw as one, the
  * floor between them hidden): each inlier goes to the plane whose outline (convex hull, on that plane, map frame)
  * is nearest. \param[in] points the observation's inliers (sensor frame) \param[out] part per point: index into
  * planes \return one observation per plane (points = 0 when none went to it), moments and hull of its part, and
  * its part of the face points when the observation keeps them. */
std::vector<MapObservation> splitObservation(const MapObservation& observation,
                                             const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& pose,
                                             const std::vector<const MapPlane*>& planes, std::vector<int>& part);

/** \brief MapObservation::face_points of a plane's inliers: one per kFacePointVoxel voxel, rounded to whole
  * millimetres (as map.json stores them, so that a loaded map composes the same cuboids). */
std::vector<Eigen::Vector3d> facePointsOf(const std::vector<Eigen::Vector3d>& inliers);

/** \brief The face points of one map plane from all its sweeps (map frame), thinned again to one per
  * kFacePointVoxel voxel (what counts is where the face was seen, not how often), without those that have fewer
  * than 30 % of the median number of others within 5 cm: a face's stray inliers (noise, mixed returns at its
  * edges), a few from each sweep, would each widen its cuboid (on the objects walk that took the mean IoU of the
  * map's cuboids from 0.66 to 0.95 at 1 cm; 20 % gave 0.93, 10 % 0.93). */
std::vector<Eigen::Vector3d> withoutStrays(const std::vector<Eigen::Vector3d>& face_points);

/** \brief In-plane coordinates (along u, v from origin) of points. */
std::vector<Eigen::Vector2d> inPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& u, const Eigen::Vector3d& v);

/** \brief The map plane as a registration target (roomscan::Plane in the map frame, id = map id, inliers sized to the
  * point count, rms from the smallest eigenvalue). */
Plane toPlane(const MapPlane& plane);

} // namespace plane_map
} // namespace roomscan
