// SPDX-License-Identifier: BSD-3-Clause
// roomscan info: what is in a PCD file.
#include "command.h"

#include <roomscan/cloud_io.h>

#include <pcl/PCLPointField.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace roomscan::apps {

namespace {

const char*
typeName(std::uint8_t datatype)
{
  switch (datatype) {
    case pcl::PCLPointField::INT8:
      return "i8";
    case pcl::PCLPointField::UINT8:
      return "u8";
    case pcl::PCLPointField::INT16:
      return "i16";
    case pcl::PCLPointField::UINT16:
      return "u16";
    case pcl::PCLPointField::INT32:
      return "i32";
    case pcl::PCLPointField::UINT32:
      return "u32";
    case pcl::PCLPointField::FLOAT32:
      return "f32";
    case pcl::PCLPointField::FLOAT64:
      return "f64";
    default:
      return "?";
  }
}

void
printInfo(const std::string& path)
{
  pcl::PCLPointCloud2 blob;
  loadPCD(path, blob);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  blobToXYZ(blob, xyz, /*zero_is_invalid=*/false);
  std::size_t nan = 0, zero = 0;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const auto& p : xyz.points) {
    if (!std::isfinite(p.x)) {
      ++nan;
      continue;
    }
    if (p.x == 0.0f && p.y == 0.0f && p.z == 0.0f)
      ++zero;
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
  }
  std::printf("%s\n", path.c_str());
  std::printf("  points     %zu (%u x %u, %s)\n", xyz.size(), blob.width, blob.height,
              blob.height > 1 ? "organized" : "unorganized");
  std::string fields;
  for (const auto& f : blob.fields)
    fields += (fields.empty() ? "" : " ") + f.name + ":" + typeName(f.datatype) +
              (f.count > 1 ? "[" + std::to_string(f.count) + "]" : "");
  std::printf("  fields     %s\n", fields.c_str());
  std::printf("  invalid    %zu NaN/inf, %zu at (0,0,0)\n", nan, zero);
  if (nan < xyz.size())
    std::printf("  bounds     x [%.3f, %.3f]  y [%.3f, %.3f]  z [%.3f, %.3f] m\n", lo.x(), hi.x(), lo.y(), hi.y(),
                lo.z(), hi.z());
  else
    std::printf("  bounds     none (no finite point)\n");
}

} // namespace

Runner
addInfo(CLI::App& sub)
{
  auto files = std::make_shared<std::vector<std::string>>();
  sub.add_option("files", *files, "PCD files")->required();
  return [files] {
    for (const auto& f : *files)
      printInfo(f);
    return 0;
  };
}

} // namespace roomscan::apps
