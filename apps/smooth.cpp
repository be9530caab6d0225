// SPDX-License-Identifier: BSD-3-Clause
// roomscan smooth: edge-aware window average of the ranges along each scan line of an organized PCD.
#include "command.h"
#include "smoothing_options.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/filters/scan_smoothing.h>

#include <pcl/PCLPointField.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace roomscan::apps {

namespace {

struct SmoothOptions
{
  std::string input;
  std::string output;
  ScanSmoothingParams params;
};

/** Byte offset of float32 field `name` in blob, or -1 when the blob has no such float32 field. */
int
floatFieldOffset(const pcl::PCLPointCloud2& blob, const std::string& name)
{
  for (const auto& f : blob.fields)
    if (f.name == name)
      return f.datatype == pcl::PCLPointField::FLOAT32 && f.count == 1 ? static_cast<int>(f.offset) : -1;
  return -1;
}

/** Writes value into field `offset` of point i of blob. */
void
putFloat(pcl::PCLPointCloud2& blob, std::size_t i, int offset, float value)
{
  std::memcpy(blob.data.data() + i * blob.point_step + static_cast<std::size_t>(offset), &value, sizeof(float));
}

/** Smooths cloud in place; throws DataError when the filter finds no scan lines (PCL's message is muted). */
template<typename PointT>
void
smoothCloud(pcl::PointCloud<PointT>& cloud, const SmoothOptions& o)
{
  auto shared = std::make_shared<pcl::PointCloud<PointT>>();
  shared->swap(cloud);
  ScanSmoothing<PointT> smoothing(o.params);
  smoothing.setInputCloud(shared);
  const auto level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  smoothing.filter(cloud);
  pcl::console::setVerbosityLevel(level);
  if (cloud.empty() && !shared->empty())
    throw DataError("'" + o.input + "' is not organized (" + std::to_string(shared->width) + " x " +
                    std::to_string(shared->height) +
                    "): smoothing needs scan lines as rows (width = beams, height = lines)");
}

int
runSmooth(const SmoothOptions& o)
{
  o.params.validate();
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  loadPCD(o.input, blob, &origin, &orientation);
  const int ox = floatFieldOffset(blob, "x"), oy = floatFieldOffset(blob, "y"), oz = floatFieldOffset(blob, "z");
  if (ox < 0 || oy < 0 || oz < 0)
    throw DataError("'" + o.input +
                    "' needs float32 fields x, y, z to be smoothed (fields: " + pcl::getFieldsList(blob) + ")");
  const int orange = floatFieldOffset(blob, "range"), otilt = floatFieldOffset(blob, "tilt");

  if (orange >= 0 && otilt >= 0) {
    // A PointScan sweep: smooth its stored ranges (from the mirror centre) and write x, y, z, range back.
    pcl::PointCloud<PointScan> cloud;
    const auto level = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); // missing beam/line fields are fine here
    pcl::fromPCLPointCloud2(blob, cloud);
    pcl::console::setVerbosityLevel(level);
    cloud.sensor_origin_ = origin;
    cloud.sensor_orientation_ = orientation;
    smoothCloud(cloud, o);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud[i];
      if (std::isfinite(p.x) && std::isfinite(p.range)) {
        putFloat(blob, i, ox, p.x);
        putFloat(blob, i, oy, p.y);
        putFloat(blob, i, oz, p.z);
        putFloat(blob, i, orange, p.range);
      }
    }
  } else {
    // Any other cloud: smooth an x, y, z copy (0 0 0 = no return) and write x, y, z back; all other fields
    // and the invalid points stay as they are in the file.
    pcl::PointCloud<pcl::PointXYZ> cloud;
    blobToXYZ(blob, cloud, /*zero_is_invalid=*/true);
    cloud.sensor_origin_ = origin;
    cloud.sensor_orientation_ = orientation;
    smoothCloud(cloud, o);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud[i];
      if (std::isfinite(p.x)) {
        putFloat(blob, i, ox, p.x);
        putFloat(blob, i, oy, p.y);
        putFloat(blob, i, oz, p.z);
      }
    }
  }
  savePCD(o.output, blob, origin, orientation);
  return 0;
}

} // namespace

Runner
addSmooth(CLI::App& sub)
{
  auto o = std::make_shared<SmoothOptions>();
  sub.add_option("input", o->input, "Organized PCD file (row = scan line, column = beam)")->required();
  sub.add_option("-o,--output", o->output, "Smoothed PCD file (binary, written atomically)")->required();
  addSmoothingOptions(sub, o->params);
  sub
    .add_option("--mirror-offset", o->params.mirror_offset,
                "[m] Mirror centre above the tilt axis (files with range and tilt fields only)")
    ->capture_default_str();
  return [o] { return runSmooth(*o); };
}

} // namespace roomscan::apps
