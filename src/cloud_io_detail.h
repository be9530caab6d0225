// SPDX-License-Identifier: BSD-3-Clause
// Internals shared by cloud_io.cpp (PCD) and cloud_formats.cpp (PLY, text, format detection, memory checks).
#pragma once

#include <roomscan/cloud_io.h>

#include <string>
#include <vector>

namespace roomscan::detail {

/** The header of a PCD file as validatePCD() (cloud_io.cpp) reads and checks it: one entry per field in each of
  * fields, sizes, types and counts. */
struct PcdHeader
{
  std::vector<std::string> fields;
  std::vector<int> sizes;  ///< [bytes] per value: 1, 2, 4 or 8
  std::vector<char> types; ///< 'F' (floating point), 'I' (signed) or 'U' (unsigned integer)
  std::vector<int> counts; ///< values per point (1 each where the header has no COUNT)
  long long width = -1, height = -1;
  long long points = -1; ///< WIDTH x HEIGHT (POINTS, where given, must say the same)
  std::string data;      ///< the encoding: "ascii", "binary" or "binary_compressed"
  int lines = 0;         ///< lines of the header, the DATA line included
};

/** The header of a PCD file as a blob without data, checked first as loadPCD() checks it (cloud_io.cpp).
  * \throws DataError */
void readPCDHeader(const std::string& path, pcl::PCLPointCloud2& blob);

/** Fields, width, height and point_step of a checked PCD header, no data (cloud_formats.cpp). PCL's
  * PCDReader::readHeader cannot serve: it allocates the points' data. */
pcl::PCLPointCloud2 pcdHeaderBlob(const PcdHeader& header);

/** Reads a cloud that detectCloudFormat() found not to be PCD: PLY, text, or throws DataError for unknown. */
void loadNonPCD(const std::string& path, CloudFormat format, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin,
                Eigen::Quaternionf* orientation);

} // namespace roomscan::detail
