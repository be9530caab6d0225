// SPDX-License-Identifier: BSD-3-Clause
// smooth: ScanSmoothing of an organized sweep (rows = scan lines), each point moved along its ray.
#include "bindings.h"

#include <roomscan/filters/scan_smoothing.h>
#include <roomscan/point_types.h>

#include <pcl/common/io.h>
#include <pcl/conversions.h>

#include <optional>
#include <stdexcept>

namespace roomscan::python {

namespace {

/** Whether blob holds the range and tilt of a PointScan sweep (float32 fields), which the tool smooths instead. */
bool
hasScanFields(const pcl::PCLPointCloud2& blob)
{
  int found = 0;
  for (const auto& f : blob.fields)
    found += (f.name == "range" || f.name == "tilt") && f.datatype == pcl::PCLPointField::FLOAT32 && f.count == 1;
  return found == 2;
}

template<typename PointT>
void
smoothInPlace(pcl::PointCloud<PointT>& cloud, const ScanSmoothingParams& params)
{
  auto input = std::make_shared<pcl::PointCloud<PointT>>();
  input->swap(cloud);
  ScanSmoothing<PointT> smoothing(params);
  smoothing.setInputCloud(input);
  smoothing.filter(cloud);
}

/** An (H, W, 3) array, rays from viewpoint (default the origin). \return (H, W, 3) */
py::array_t<float>
smoothArray(const FloatArray& array, const py::handle& viewpoint, const ScanSmoothingParams& params)
{
  const auto cloud = toPclCloud(array);
  if (!cloud->isOrganized())
    throw std::invalid_argument("smoothing needs an organized sweep: points of shape (height, width, 3) with "
                                "height > 1 (rows = scan lines, columns = beams), got " +
                                std::to_string(cloud->size()) + " points in one row");
  if (!viewpoint.is_none())
    cloud->sensor_origin_.head<3>() = toVector3(viewpoint, "viewpoint");
  {
    py::gil_scoped_release unlocked;
    smoothInPlace(*cloud, params);
  }
  return xyzArray(*cloud, true);
}

/** A Cloud as `roomscan smooth` takes the file: a PointScan sweep (range, tilt) by its stored ranges from the mirror
  * centre, any other by the distance to the VIEWPOINT; with a viewpoint given, x, y, z by the distance to it.
  * \return x, y, z, (N, 3) */
py::array_t<float>
smoothCloud(const CloudData& c, const std::optional<Eigen::Vector3f>& viewpoint, const ScanSmoothingParams& params)
{
  if (!c.points->isOrganized())
    throw std::invalid_argument("smoothing needs an organized sweep (rows = scan lines, columns = beams); '" + c.path +
                                "' is " + std::to_string(c.points->width) + " x " + std::to_string(c.points->height));
  pcl::PointCloud<pcl::PointXYZ> xyz;
  py::gil_scoped_release unlocked;
  if (hasScanFields(c.blob) && !viewpoint) {
    pcl::PointCloud<PointScan> scan;
    pcl::fromPCLPointCloud2(c.blob, scan);
    scan.sensor_origin_ = c.origin;
    scan.sensor_orientation_ = c.orientation;
    smoothInPlace(scan, params);
    pcl::copyPointCloud(scan, xyz);
  } else {
    xyz = *c.points;
    if (viewpoint)
      xyz.sensor_origin_.head<3>() = *viewpoint;
    smoothInPlace(xyz, params);
  }
  py::gil_scoped_acquire locked;
  return xyzArray(xyz);
}

py::array_t<float>
smooth(const py::handle& points, const py::handle& viewpoint, int window, float max_range_jump,
       float relative_range_jump, bool symmetric_window, float mirror_offset)
{
  ScanSmoothingParams params;
  params.window_size = window;
  params.max_range_jump = max_range_jump;
  params.relative_range_jump = relative_range_jump;
  params.symmetric_window = symmetric_window;
  params.mirror_offset = mirror_offset;
  params.validate();
  if (py::isinstance<CloudData>(points)) {
    std::optional<Eigen::Vector3f> given;
    if (!viewpoint.is_none())
      given = toVector3(viewpoint, "viewpoint");
    return smoothCloud(points.cast<const CloudData&>(), given, params);
  }
  return smoothArray(FloatArray::ensure(points), viewpoint, params);
}

} // namespace

void
bindSmoothing(py::module_& m)
{
  m.def("_smooth", &smooth, py::arg("points"), py::arg("viewpoint"), py::arg("window"), py::arg("max_range_jump"),
        py::arg("relative_range_jump"), py::arg("symmetric_window"), py::arg("mirror_offset"));
}

} // namespace roomscan::python
