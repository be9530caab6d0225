// SPDX-License-Identifier: BSD-3-Clause
// roomscan info: what is in a cloud file (PCD, PLY or text).
#include "command.h"

#include <roomscan/cloud_io.h>

#include <pcl/PCLPointField.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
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
    case pcl::PCLPointField::INT64:
      return "i64";
    case pcl::PCLPointField::UINT64:
      return "u64";
    case pcl::PCLPointField::FLOAT32:
      return "f32";
    case pcl::PCLPointField::FLOAT64:
      return "f64";
    default:
      return "?";
  }
}

constexpr std::uint64_t kHeaderOnlyAbove = 1000000000; // [bytes] of points: above, info reads the header only

struct InfoOptions
{
  std::vector<std::string> files;
  bool header_only = false; ///< --header: never read the points
  bool full = false;        ///< --full: read the points however large
};

const char*
formatName(CloudFormat format)
{
  switch (format) {
    case CloudFormat::pcd:
      return "PCD";
    case CloudFormat::ply:
      return "PLY";
    case CloudFormat::text:
      return "text";
    case CloudFormat::unknown:
      break;
  }
  return "unknown";
}

struct Bounds
{
  std::size_t nan = 0, zero = 0, finite = 0;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = Eigen::Vector3f::Constant(-std::numeric_limits<float>::max());
};

Bounds
boundsOf(const pcl::PCLPointCloud2& blob)
{
  pcl::PointCloud<pcl::PointXYZ> xyz;
  blobToXYZ(blob, xyz, /*zero_is_invalid=*/false);
  Bounds b;
  for (const auto& p : xyz.points) {
    if (!std::isfinite(p.x)) {
      ++b.nan;
      continue;
    }
    ++b.finite;
    if (p.x == 0.0f && p.y == 0.0f && p.z == 0.0f)
      ++b.zero;
    b.lo = b.lo.cwiseMin(p.getVector3fMap());
    b.hi = b.hi.cwiseMax(p.getVector3fMap());
  }
  return b;
}

void
printBounds(const Bounds& b)
{
  std::printf("  invalid    %zu NaN/inf, %zu at (0,0,0)\n", b.nan, b.zero);
  if (b.finite > 0)
    std::printf("  bounds     x [%.3f, %.3f]  y [%.3f, %.3f]  z [%.3f, %.3f] m\n", b.lo.x(), b.hi.x(), b.lo.y(),
                b.hi.y(), b.lo.z(), b.hi.z());
  else
    std::printf("  bounds     none (no finite point)\n");
}

void
printInfo(const std::string& path, const InfoOptions& o)
{
  const CloudFormat format = detectCloudFormat(path);
  pcl::PCLPointCloud2 blob;
  loadCloudHeader(path, blob); // (a text file has no header: this reads its points)
  const std::uint64_t points = static_cast<std::uint64_t>(blob.width) * blob.height;
  const std::uint64_t bytes = points * blob.point_step;
  const bool read_points = !o.header_only && (o.full || bytes <= kHeaderOnlyAbove);
  if (read_points && blob.data.size() < bytes)
    loadCloud(path, blob);
  const Bounds bounds = read_points ? boundsOf(blob) : Bounds{}; // (before printing: a bad x, y, z prints nothing)
  std::printf("%s\n", path.c_str());
  std::printf("  format     %s\n", formatName(format));
  std::printf("  points     %llu (%u x %u, %s)\n", static_cast<unsigned long long>(points), blob.width, blob.height,
              blob.height > 1 ? "organized" : "unorganized");
  std::string fields;
  for (const auto& f : blob.fields)
    fields += (fields.empty() ? "" : " ") + f.name + ":" + typeName(f.datatype) +
              (f.count > 1 ? "[" + std::to_string(f.count) + "]" : "");
  std::printf("  fields     %s\n", fields.c_str());
  if (read_points) {
    printBounds(bounds);
  } else if (o.header_only) {
    std::printf("  bounds     not read (--header)\n");
  } else {
    std::printf("  bounds     not read: %.1f GB of points (--full reads them)\n", static_cast<double>(bytes) / 1e9);
  }
}

} // namespace

Runner
addInfo(CLI::App& sub)
{
  auto o = std::make_shared<InfoOptions>();
  sub.add_option("files", o->files, "Cloud files: PCD, PLY or text (x y z per line), told apart by content")
    ->required();
  auto* header = sub.add_flag("--header", o->header_only,
                              "Read the header only: point count and fields, no bounds or invalid count (text files "
                              "have no header and are read whole)");
  sub
    .add_flag("--full", o->full,
              "Read the points for bounds and invalid count however large (without it, clouds of "
              "more than 1 GB of points print the header only)")
    ->excludes(header);
  return [o] {
    for (const auto& f : o->files)
      printInfo(f, *o);
    return 0;
  };
}

} // namespace roomscan::apps
