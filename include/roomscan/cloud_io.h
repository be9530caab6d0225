// SPDX-License-Identifier: BSD-3-Clause
// Loading and saving clouds with clear errors, and plane lists as JSON.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/point_types.h>

#include <nlohmann/json_fwd.hpp>
#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace roomscan {

/** \brief The formats loadCloud() reads. */
enum class CloudFormat
{
  pcd,     ///< PCD, any encoding (ascii, binary, binary_compressed)
  ply,     ///< PLY, ascii or binary of either byte order; the vertex element (faces are skipped)
  text,    ///< rows of numbers: x y z [more columns] (.xyz, .txt, .csv, .pts)
  unknown, ///< none of these
};

/** \brief The format of a file, told by its first bytes, not by its suffix: PCD starts with a "# .PCD" comment
  * or a VERSION or FIELDS line, PLY with "ply", text with rows of numbers (after an optional names or count line).
  * \throws IOError when the file is missing, a directory or not readable
  */
CloudFormat detectCloudFormat(const std::string& path);

/** \brief Reads a point cloud: PCD, PLY or text, chosen by detectCloudFormat().
  * PCD: every field, sensor origin and orientation (VIEWPOINT). PLY (through pcl::PLYReader): the vertex
  * element's properties as fields (red, green, blue become a packed rgb), other elements are skipped. Text: x, y, z
  * and every further column as float32 fields, named from a header line when there is one, c3, c4, ... otherwise.
  * The memory a cloud needs is checked before it is allocated.
  * \param[in] path file to read
  * \param[out] blob the cloud with all its fields
  * \param[out] origin, orientation the sensor pose when given (zero and identity for text)
  * \throws IOError when the file is missing, a directory or unreadable; DataError when it is no valid cloud of
  *         these formats (bad header, truncated data, a row that is no numbers: the message names the line), or
  *         when it needs more memory than is available ("'<file>': needs N.N GB, have M.M GB").
  */
void loadCloud(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin = nullptr,
               Eigen::Quaternionf* orientation = nullptr);

/** \brief The same as loadCloud() (its first name, from when PCD was the only format). */
void loadPCD(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin = nullptr,
             Eigen::Quaternionf* orientation = nullptr);

/** \brief What a cloud file declares without reading its points: fields, width, height, point_step (blob.data
  * stays empty). PCD: the header, checked as loadCloud() checks it (an ascii PCD's rows are streamed through, not
  * stored). PLY: the vertex element's properties as declared (no rgb packing). Text has no header: the whole cloud
  * is read and blob.data holds it.
  * \throws IOError, DataError as loadCloud()
  */
void loadCloudHeader(const std::string& path, pcl::PCLPointCloud2& blob);

/** \brief Reads a PLY file through pcl::PLYReader, after checking its header, its size and (ascii) its rows,
  * which PCL 1.13 does not (it crashes without a vertex element, reads words as NaN). \throws IOError, DataError */
void loadPLY(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin = nullptr,
             Eigen::Quaternionf* orientation = nullptr);

/** \brief Reads a text cloud (see loadCloud()). \throws IOError, DataError naming the line of a bad row */
void loadTextCloud(const std::string& path, pcl::PCLPointCloud2& blob);

/** \brief Bytes of memory this process can allocate now: MemAvailable of /proc/meminfo (sysconf's available
  * pages without it), no more than the cgroup's memory.max allows or the address-space limit (ulimit -v). */
std::uint64_t availableMemory();

/** \brief Throws DataError("'<path>': needs N.N GB, have M.M GB ...") when bytes > available.
  * \param[in] bytes what reading the cloud will allocate
  * \param[in] available what can be allocated (default: availableMemory())
  */
void requireMemory(const std::string& path, std::uint64_t bytes, std::uint64_t available = availableMemory());

/** \brief Reads the x, y, z of a cloud file (any format loadCloud() reads); keeps width/height (organized clouds stay organized).
  * \param[in] zero_is_invalid points exactly at (0, 0, 0) become NaN (scanners such as the DLUT data
  *            store missing returns that way; a real return never lies exactly on the sensor)
  * \throws IOError, DataError as loadPCD(); DataError when the file has no x, y or z field.
  */
void loadXYZ(const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, bool zero_is_invalid = true);

/** \brief Converts a blob's x, y, z as loadXYZ() does. \throws DataError without x, y, z. */
void blobToXYZ(const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointXYZ>& cloud, bool zero_is_invalid = true);

/** \brief Writes a binary PCD through writeOutput() (output_file.h: no partial file on failure, links followed,
  * devices written in place, "-" for standard output). The file holds
  * exactly what its header declares: the fields of blob except PCL's padding (named "_"), packed one after the
  * other (point_step = the sum of their sizes), and nothing after the last point; the organized layout (width,
  * height) is kept.
  * \throws IOError; std::invalid_argument when a field does not fit in blob's points or the data is short
  */
void savePCD(const std::string& path, const pcl::PCLPointCloud2& blob,
             const Eigen::Vector4f& origin = Eigen::Vector4f::Zero(),
             const Eigen::Quaternionf& orientation = Eigen::Quaternionf::Identity());

/** \brief Typed overload of savePCD(); keeps the cloud's sensor origin and orientation (PCD VIEWPOINT). */
template<typename PointT>
void savePCD(const std::string& path, const pcl::PointCloud<PointT>& cloud);

/** \brief Writes text through writeOutput() (output_file.h). \throws IOError */
void writeFileAtomic(const std::string& path, const std::string& contents);

/** \brief Reads a whole file. \throws IOError */
std::string readFile(const std::string& path);

/** \brief Fixed colour (0xRRGGBB) of plane label l; grey for l < 0. Same label, same colour, everywhere. */
std::uint32_t labelColor(int label);

/** \brief The `label` of a point on no plane in labelled PCDs: 4294967295, the uint32 of -1 (cast to int32 it is -1
  * again, the "no plane" of label text files). */
constexpr std::uint32_t kNoPlaneLabel = 0xFFFFFFFFu;

/** \brief A copy of blob with a `label` field (uint32, TYPE U SIZE 4, as pcl::PointXYZL and pcl::PointXYZRGBL hold
  * it; a negative label, no plane, is stored as kNoPlaneLabel) and an `rgb` field (packed float) per point
  * appended; fields of blob named label, rgb or rgba are replaced, and PCL's padding fields (named "_") dropped.
  * The colour of label l is (*label_colors)[l] when given and in range, labelColor(l) otherwise.
  * \throws std::invalid_argument when labels.size() differs from the point count
  */
void withLabelFields(const pcl::PCLPointCloud2& blob, const std::vector<int>& labels, pcl::PCLPointCloud2& out,
                     const std::vector<std::uint32_t>* label_colors = nullptr);

/** \brief A copy of blob with one int32 field (TYPE I SIZE 4) named name appended, values[i] for point i; a field of
  * blob with that name is replaced and PCL's padding fields ("_") dropped. For labels beside `label`, such as the
  * cylinder a point lies on (-1 none).
  * \throws std::invalid_argument when values.size() differs from the point count, or name is empty
  */
void withIntField(const pcl::PCLPointCloud2& blob, const std::string& name, const std::vector<int>& values,
                  pcl::PCLPointCloud2& out);

/** \brief Fixed colour (0xRRGGBB) of a room-primitive class (floor brown, ceiling light blue, walls beige, ...). */
std::uint32_t classColor(PlaneClass c);

/** \brief JSON of one plane (id, normal, d, centroid, counts, rms, eigenvalues, rectangle, box, outline, class). */
nlohmann::json toJson(const Plane& plane);

/** \brief Plane from toJson()'s form (inlier indices are not stored in JSON). \throws DataError */
Plane planeFromJson(const nlohmann::json& j);

/** \brief A cylinder as `roomscan extract --shapes` writes it: what drawing and reading it back need. */
struct CylinderShape
{
  int id = -1;
  Eigen::Vector3f axis_point = Eigen::Vector3f::Zero(); ///< a point on the axis [m]
  Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();      ///< unit axis direction
  float radius = 0.0f;                                  ///< [m]
  Eigen::Vector2f extent = Eigen::Vector2f::Zero();     ///< min and max along the axis from axis_point [m]
};

/** \brief A cuboid as `roomscan extract --shapes` writes it. */
struct CuboidShape
{
  int id = -1;
  Eigen::Vector3f center = Eigen::Vector3f::Zero();   ///< [m]
  Eigen::Vector3f size = Eigen::Vector3f::Zero();     ///< edge lengths along the rows of axes [m]
  Eigen::Matrix3f axes = Eigen::Matrix3f::Identity(); ///< rows: the unit axes
  PlaneClass label = PlaneClass::other;               ///< table, cupboard or other
};

/** \brief What a PLANES.json file of `roomscan extract` holds for the commands that read it back. */
struct PlanesFile
{
  std::vector<Plane> planes;
  std::optional<Eigen::Vector3f> up;    ///< unit; the up `extract --classify` found, when it was sure of it
  std::vector<CylinderShape> cylinders; ///< `extract --shapes` only
  std::vector<CuboidShape> cuboids;     ///< `extract --shapes` only
};

/** \brief Reads a PLANES.json file written by `roomscan extract` (or a bare array of planes).
  * \throws IOError, DataError
  */
PlanesFile loadPlanesFile(const std::string& path);

/** \brief The planes of loadPlanesFile(). \throws IOError, DataError */
std::vector<Plane> loadPlanesJson(const std::string& path);

/** \brief Writes one integer per point, one per line. \throws IOError */
void saveLabels(const std::string& path, const std::vector<int>& labels);

/** \brief Reads one integer per line. \throws IOError, DataError (non-integer line) */
std::vector<int> loadLabels(const std::string& path);

} // namespace roomscan
