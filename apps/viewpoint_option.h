// SPDX-License-Identifier: BSD-3-Clause
// --viewpoint: where the sensor was, for the commands that orient normals towards it (extract).
#pragma once

#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <roomscan/scan_origin.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>

#include <string>

namespace roomscan::apps {

/** \brief The sensor position a cloud is processed with, and where it came from. */
struct SensorPosition
{
  Eigen::Vector3f origin = Eigen::Vector3f::Zero(); ///< [m], in the cloud's frame
  std::string source = "file";                      ///< "file" (VIEWPOINT), "rows" (findScanAxis) or "given"
  std::optional<ScanAxis> axis;                     ///< the axis the rows turned about, when they share one
};

/** \brief Resolves --viewpoint: "auto" (the VIEWPOINT, unless the rows of an organized scan show that the rays
  * left from an axis at least 5 cm away from it: then their beam centre (findBeamCentre()), or when the beams are
  * not evenly spaced in angle the point of the axis closest to it), "file" (the VIEWPOINT as it is) or x,y,z. \param[in] stored the VIEWPOINT origin \throws std::invalid_argument for bad text
  */
SensorPosition resolveViewpoint(const std::string& text, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                const Eigen::Vector3f& stored);

/** \brief A cloud file as the plane commands take it: its blob (every field, for outputs), x, y, z (with (0, 0, 0)
  * invalid unless keep_zero), the stored VIEWPOINT, and the sensor position --viewpoint resolves to, which the
  * cloud's sensor_origin_ is set to (with a note on stderr, unless quiet, when the rows moved it).
  */
struct SensorCloud
{
  pcl::PCLPointCloud2 blob;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  SensorPosition sensor;
};

/** \throws IOError, DataError naming the file, std::invalid_argument for bad --viewpoint text */
SensorCloud loadSensorCloud(const std::string& path, const std::string& viewpoint, bool keep_zero, bool quiet);

/** \brief Checks the text of --viewpoint before any file is read. \throws std::invalid_argument naming the text */
void parseViewpointOption(const std::string& text);

} // namespace roomscan::apps
