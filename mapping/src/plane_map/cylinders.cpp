// SPDX-License-Identifier: BSD-3-Clause
#include "cylinders.h"

#include <roomscan/segmentation/cylinder_segmentation.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace roomscan {
namespace plane_map {

namespace {

/** The middle of the observation's extent on its axis. */
Eigen::Vector3d
middle(const MapCylinderObservation& o)
{
  return o.axis_point + 0.5 * (o.extent.x() + o.extent.y()) * o.axis;
}

} // namespace

std::vector<SweepCylinder>
observeCylinders(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes,
                 const Eigen::Isometry3d& pose, const CylinderParams& params, int sweep)
{
  CylinderParams in_sweep = params;
  if (!params.up.isZero())
    in_sweep.up = (pose.rotation().transpose() * params.up.cast<double>()).cast<float>();
  CylinderSegmentation<pcl::PointXYZ> segmentation;
  segmentation.setParams(in_sweep);
  segmentation.setInputCloud(std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(cloud));
  segmentation.setPlanes(planes);
  std::vector<Cylinder> found;
  segmentation.segment(found);
  std::vector<SweepCylinder> out;
  for (const Cylinder& c : found)
    out.push_back({{sweep, c.axis_point.cast<double>(), c.axis.cast<double>().normalized(), c.radius,
                    c.extent.cast<double>(), static_cast<int>(c.inliers.size()), c.rms},
                   std::vector<int>(c.inliers.begin(), c.inliers.end())});
  return out;
}

MapCylinderObservation
moved(const MapCylinderObservation& observation, const Eigen::Isometry3d& pose)
{
  MapCylinderObservation m = observation;
  m.axis_point = pose * observation.axis_point;
  m.axis = pose.rotation() * observation.axis;
  return m;
}

bool
sameCylinder(const MapCylinder& cylinder, const MapCylinderObservation& observation, const PlaneMapParams& params)
{
  const double cos_angle = std::abs(cylinder.axis.dot(observation.axis));
  if (cos_angle < std::cos(params.cylinder_join_angle_deg * M_PI / 180.0))
    return false;
  const Eigen::Vector3d mid = middle(observation) - cylinder.axis_point;
  const double along = mid.dot(cylinder.axis);
  if ((mid - along * cylinder.axis).norm() > params.cylinder_join_distance ||
      std::abs(cylinder.radius - observation.radius) > params.cylinder_join_distance)
    return false;
  // The observation's extent on the map cylinder's axis.
  const double
    a = (observation.axis_point + observation.extent.x() * observation.axis - cylinder.axis_point).dot(cylinder.axis),
    b = (observation.axis_point + observation.extent.y() * observation.axis - cylinder.axis_point).dot(cylinder.axis);
  return std::max(a, b) >= cylinder.extent.x() - params.cylinder_join_distance &&
         std::min(a, b) <= cylinder.extent.y() + params.cylinder_join_distance;
}

void
fuseCylinder(MapCylinder& cylinder, const PoseTable& poses)
{
  std::vector<MapCylinderObservation> seen;
  for (const MapCylinderObservation& o : cylinder.observations)
    if (const auto pose = poses.find(o.sweep); pose != poses.end())
      seen.push_back(moved(o, pose->second));
  if (seen.empty())
    return;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero(), mid = Eigen::Vector3d::Zero();
  double radius = 0.0, weight = 0.0;
  for (const MapCylinderObservation& o : seen) {
    const double w = std::max(1, o.points);
    axis += w * (o.axis.dot(seen.front().axis) < 0.0 ? -o.axis : o.axis);
    mid += w * middle(o);
    radius += w * o.radius;
    weight += w;
  }
  axis.normalize();
  mid /= weight;
  double lo = INFINITY, hi = -INFINITY;
  for (const MapCylinderObservation& o : seen)
    for (const double t : {o.extent.x(), o.extent.y()}) {
      const double along = (o.axis_point + t * o.axis - mid).dot(axis);
      lo = std::min(lo, along);
      hi = std::max(hi, along);
    }
  cylinder.axis = axis;
  cylinder.radius = radius / weight;
  cylinder.axis_point = mid + lo * axis;
  cylinder.extent = Eigen::Vector2d(0.0, hi - lo);
  cylinder.points = 0;
  cylinder.sweeps.clear();
  for (const MapCylinderObservation& o : seen) {
    cylinder.points += o.points;
    cylinder.sweeps.push_back(o.sweep);
  }
  std::sort(cylinder.sweeps.begin(), cylinder.sweeps.end());
  cylinder.sweeps.erase(std::unique(cylinder.sweeps.begin(), cylinder.sweeps.end()), cylinder.sweeps.end());
}

} // namespace plane_map
} // namespace roomscan
