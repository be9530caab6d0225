// SPDX-License-Identifier: BSD-3-Clause
// Viewpoint settings (auto, file or x,y,z) and cloud files read with the sensor position they resolve to.
#include <roomscan/sensor_position.h>

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/up_direction.h>

#include <memory>

namespace roomscan {

namespace {

constexpr float kMinDisagreement = 0.05f; // closer than this, the stored VIEWPOINT is the sensor [m]

std::optional<Eigen::Vector3f>
parsePoint(const std::string& text)
{
  if (text.empty() || text == "auto" || text == "file")
    return std::nullopt;
  return parseXyz(text, "--viewpoint must be auto, file or x,y,z");
}

} // namespace

void
parseViewpointOption(const std::string& text)
{
  parsePoint(text);
}

SensorPosition
resolveViewpoint(const std::string& text, const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3f& stored)
{
  const auto axis = findScanAxis(cloud, stored);
  if (const auto given = parsePoint(text))
    return {*given, "given", axis};
  if (text != "file" && axis && (axis->point - stored).norm() >= kMinDisagreement) {
    const auto centre = findBeamCentre(cloud, *axis);
    return {centre ? *centre : axis->point, "rows", axis};
  }
  return {stored, "file", axis};
}

SensorCloud
loadSensorCloud(const std::string& path, const std::string& viewpoint, bool keep_zero)
{
  SensorCloud c;
  loadPCD(path, c.blob, &c.origin, &c.orientation);
  c.cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  try {
    blobToXYZ(c.blob, *c.cloud, !keep_zero);
  } catch (const DataError& e) {
    throw DataError("'" + path + "': " + describe(e));
  }
  c.sensor = resolveViewpoint(viewpoint, *c.cloud, c.origin.head<3>());
  c.cloud->sensor_origin_.head<3>() = c.sensor.origin;
  c.cloud->sensor_origin_[3] = 0.0f;
  c.cloud->sensor_orientation_ = c.orientation;
  return c;
}

} // namespace roomscan
