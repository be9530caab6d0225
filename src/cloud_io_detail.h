// SPDX-License-Identifier: BSD-3-Clause
// Internals shared by cloud_io.cpp (PCD) and cloud_formats.cpp (PLY, text, format detection, memory checks).
#pragma once

#include <roomscan/cloud_io.h>

#include <string>

namespace roomscan::detail {

/** The header of a PCD file as a blob without data, checked first as loadPCD() checks it (cloud_io.cpp).
  * \throws DataError */
void readPCDHeader(const std::string& path, pcl::PCLPointCloud2& blob);

/** Fields, width, height and point_step from a PCD header that is already validated (cloud_formats.cpp).
  * PCL's PCDReader::readHeader cannot serve: it allocates the points' data. */
void parsePCDHeader(const std::string& path, pcl::PCLPointCloud2& blob);

/** Reads a cloud that detectCloudFormat() found not to be PCD: PLY, text, or throws DataError for unknown. */
void loadNonPCD(const std::string& path, CloudFormat format, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin,
                Eigen::Quaternionf* orientation);

} // namespace roomscan::detail
