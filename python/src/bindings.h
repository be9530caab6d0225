// SPDX-License-Identifier: BSD-3-Clause
// What the binding files share: the point-array conversion, JSON to Python, and one bind function per topic.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace roomscan::python {

namespace py = pybind11;

/** \brief A float32 array in C order. pybind11 passes a float32 C-contiguous numpy array through as it is (no
  * copy); any other array-like (float64, a strided view, a list) is converted into a new one. */
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/** \brief A cloud file as read by read_pcd(): every field (for Cloud.fields), x, y, z as the tool takes them, and
  * the VIEWPOINT. */
struct CloudData
{
  std::string path;                           ///< file it came from ("" when made in memory)
  pcl::PCLPointCloud2 blob;                   ///< every field of the file
  pcl::PointCloud<pcl::PointXYZ>::Ptr points; ///< x, y, z; sensor_origin_ is the VIEWPOINT origin
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
};

/** \brief (N, 3) or organized (H, W, 3) points into a PCL cloud (one copy: PCL's points are 16 bytes, with a pad).
  * A row is finite or all NaN (a missing return, kept so an organized cloud stays organized).
  * \param[in] name what the message calls the array ("points")
  * \throws std::invalid_argument for another shape, no points, no finite point, or a row that is partly NaN or
  *         holds an infinity (naming the row) */
pcl::PointCloud<pcl::PointXYZ>::Ptr toPclCloud(const FloatArray& points, const char* name = "points");

/** \brief The same into cloud, whose memory is reused (fresh memory costs a page fault per 4 KiB when first
  * written, on a VM a large part of the conversion). */
void toPclCloud(const FloatArray& points, pcl::PointCloud<pcl::PointXYZ>& cloud, const char* name = "points");

/** \brief The same from a float32 or a float64 array in C order, rounded to float while copied (a float64 array
  * needs no float32 copy first). \throws std::invalid_argument also for another dtype or layout */
void toPclCloud(const py::array& points, pcl::PointCloud<pcl::PointXYZ>& cloud, const char* name = "points");

/** \brief A 1-D array of integer labels as a vector. \throws std::invalid_argument naming `name` otherwise */
std::vector<int> toLabels(const py::handle& labels, const char* name);

/** \brief An (n) or (rows, cols) numpy array that owns v (moved, not copied). */
template<typename T>
py::array_t<T>
toArray(std::vector<T>&& v, std::vector<py::ssize_t> shape = {})
{
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  if (shape.empty())
    shape = {static_cast<py::ssize_t>(owned->size())};
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

/** \brief The x, y, z of cloud as a new (N, 3) float32 array (or (H, W, 3) when organized is true). */
py::array_t<float> xyzArray(const pcl::PointCloud<pcl::PointXYZ>& cloud, bool organized = false);

/** \brief A JSON value as Python objects (dict, list, str, int, float, bool, None). */
py::object toPython(const nlohmann::json& j);

/** \brief A Python value (dict, list, str, numbers, bool, None; numpy scalars through their Python value) as JSON.
  * \throws std::invalid_argument for anything else */
nlohmann::json toJsonValue(const py::handle& value);

/** \brief Three finite numbers. \throws std::invalid_argument naming what (e.g. "viewpoint") */
Eigen::Vector3f toVector3(const py::handle& value, const char* what);

/** \brief A 4 x 4 rigid motion (rotation orthonormal within 1e-4, last row 0 0 0 1).
  * \throws std::invalid_argument naming what (e.g. "guess") */
Eigen::Isometry3d toIsometry(const py::handle& value, const char* what);

/** \brief pose as a new 4 x 4 float64 array. */
py::array_t<double> poseArray(const Eigen::Isometry3d& pose);

void bindCloudIo(py::module_& m);
void bindExtraction(py::module_& m);
void bindSmoothing(py::module_& m);
void bindSimulation(py::module_& m);
void bindSegcomp(py::module_& m);
void bindRegistration(py::module_& m);
void bindMapping(py::module_& m);

} // namespace roomscan::python
