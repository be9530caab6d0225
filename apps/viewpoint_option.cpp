// SPDX-License-Identifier: BSD-3-Clause
// --viewpoint: auto, file or x,y,z.
#include "viewpoint_option.h"

#include "up_options.h"

#include <roomscan/scan_origin.h>

#include <optional>

namespace roomscan::apps {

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

} // namespace roomscan::apps
