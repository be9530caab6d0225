// SPDX-License-Identifier: BSD-3-Clause
// Loading and saving clouds with clear errors, and plane lists as JSON.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/point_types.h>

#include <nlohmann/json_fwd.hpp>
#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>

#include <string>
#include <vector>

namespace roomscan {

/** \brief Reads a PCD file of any encoding (ascii, binary, binary_compressed).
  * \param[in] path file to read
  * \param[out] blob the cloud with all its fields; sensor origin/orientation in blob-independent form are
  *             returned through origin and orientation when given
  * \throws IOError when the file is missing or unreadable, DataError when it is not a valid PCD
  *         (bad header, truncated data).
  */
void loadPCD(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin = nullptr,
             Eigen::Quaternionf* orientation = nullptr);

/** \brief Reads the x, y, z of a PCD file; keeps width/height (organized clouds stay organized).
  * \param[in] zero_is_invalid points exactly at (0, 0, 0) become NaN (scanners such as the DLUT data
  *            store missing returns that way; a real return never lies exactly on the sensor)
  * \throws IOError, DataError as loadPCD(); DataError when the file has no x, y or z field.
  */
void loadXYZ(const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, bool zero_is_invalid = true);

/** \brief Converts a blob's x, y, z as loadXYZ() does. \throws DataError without x, y, z. */
void blobToXYZ(const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointXYZ>& cloud, bool zero_is_invalid = true);

/** \brief Writes a binary PCD atomically (temporary file + rename: no partial file on failure).
  * \throws IOError
  */
void savePCD(const std::string& path, const pcl::PCLPointCloud2& blob,
             const Eigen::Vector4f& origin = Eigen::Vector4f::Zero(),
             const Eigen::Quaternionf& orientation = Eigen::Quaternionf::Identity());

/** \brief Typed overload of savePCD(); keeps the cloud's sensor origin and orientation (PCD VIEWPOINT). */
template<typename PointT>
void savePCD(const std::string& path, const pcl::PointCloud<PointT>& cloud);

/** \brief Writes text atomically (temporary file + rename). \throws IOError */
void writeFileAtomic(const std::string& path, const std::string& contents);

/** \brief Reads a whole file. \throws IOError */
std::string readFile(const std::string& path);

/** \brief Fixed colour (0xRRGGBB) of plane label l; grey for l < 0. Same label, same colour, everywhere. */
std::uint32_t labelColor(int label);

/** \brief A copy of blob with a `label` field (int32, -1 = no plane) and an `rgb` field (packed float) per point
  * appended; fields of blob named label, rgb or rgba are replaced. The colour of label l is
  * (*label_colors)[l] when given and in range, labelColor(l) otherwise.
  * \throws std::invalid_argument when labels.size() differs from the point count
  */
void withLabelFields(const pcl::PCLPointCloud2& blob, const std::vector<int>& labels, pcl::PCLPointCloud2& out,
                     const std::vector<std::uint32_t>* label_colors = nullptr);

/** \brief Fixed colour (0xRRGGBB) of a room-primitive class (floor brown, ceiling light blue, walls beige, ...). */
std::uint32_t classColor(PlaneClass c);

/** \brief JSON of one plane (id, normal, d, centroid, counts, rms, eigenvalues, rectangle, box, outline, class). */
nlohmann::json toJson(const Plane& plane);

/** \brief Plane from toJson()'s form (inlier indices are not stored in JSON). \throws DataError */
Plane planeFromJson(const nlohmann::json& j);

/** \brief Reads the planes of a PLANES.json file written by `roomscan extract`. \throws IOError, DataError */
std::vector<Plane> loadPlanesJson(const std::string& path);

/** \brief Writes one integer per point, one per line. \throws IOError */
void saveLabels(const std::string& path, const std::vector<int>& labels);

/** \brief Reads one integer per line. \throws IOError, DataError (non-integer line) */
std::vector<int> loadLabels(const std::string& path);

} // namespace roomscan
