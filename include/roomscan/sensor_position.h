// SPDX-License-Identifier: BSD-3-Clause
// Where the sensor of a cloud was: the stored VIEWPOINT, the axis its rows turned about, or a given point; and
// a cloud file read with that position (what the plane commands of the tool and the Python module work on).
#pragma once

#include <roomscan/scan_origin.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace roomscan {

/** \brief The sensor position a cloud is processed with, and where it came from. */
struct SensorPosition
{
  Eigen::Vector3f origin = Eigen::Vector3f::Zero(); ///< [m], in the cloud's frame
  std::string source = "file";                      ///< "file" (VIEWPOINT), "rows" (findScanAxis) or "given"
  std::optional<ScanAxis> axis;                     ///< the axis the rows turned about, when they share one
};

/** \brief Resolves a viewpoint setting (the tool's --viewpoint).
  * \param[in] text "auto" (or ""): the stored VIEWPOINT, unless the rows of an organized scan show that the rays
  *            left from an axis at least 5 cm away from it: then their beam centre (findBeamCentre()), or when
  *            the beams are not evenly spaced in angle the point of the axis closest to it; "file": the stored
  *            VIEWPOINT as it is; "x,y,z": that point [m]
  * \param[in] cloud the points (organized for the rows to tell anything)
  * \param[in] stored the VIEWPOINT origin [m]
  * \throws std::invalid_argument for text that is none of these
  */
SensorPosition resolveViewpoint(const std::string& text, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                const Eigen::Vector3f& stored);

/** \brief Checks a viewpoint setting before any file is read. \throws std::invalid_argument naming the text */
void parseViewpointOption(const std::string& text);

/** \brief A cloud file as the plane commands take it. */
struct SensorCloud
{
  pcl::PCLPointCloud2 blob;                         ///< every field of the file (for outputs that keep them)
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;        ///< x, y, z [m]; sensor_origin_ set to sensor.origin
  Eigen::Vector4f origin = Eigen::Vector4f::Zero(); ///< the stored VIEWPOINT origin [m]
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity(); ///< the stored VIEWPOINT orientation
  SensorPosition sensor; ///< what the viewpoint setting resolved to (resolveViewpoint())
};

/** \brief Reads a cloud file (loadCloud()), its x, y, z, and resolves the sensor position.
  * \param[in] path the file
  * \param[in] viewpoint a viewpoint setting, as resolveViewpoint() takes it
  * \param[in] keep_zero when false, points at (0, 0, 0) are invalid (NaN), as many scanners write a missing return
  * \throws IOError, DataError naming the file; std::invalid_argument for a bad viewpoint setting
  */
SensorCloud loadSensorCloud(const std::string& path, const std::string& viewpoint, bool keep_zero);

} // namespace roomscan
