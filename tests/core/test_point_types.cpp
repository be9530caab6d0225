// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/cloud_io.h>
#include <roomscan/point_types.h>

#include <gtest/gtest.h>
#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <limits>

namespace {

pcl::PointCloud<roomscan::PointScan>
makeSweep()
{
  pcl::PointCloud<roomscan::PointScan> cloud(5, 3);
  for (std::uint32_t r = 0; r < cloud.height; ++r)
    for (std::uint16_t c = 0; c < cloud.width; ++c) {
      auto& p = cloud.at(c, r);
      p.x = 1.0f + c;
      p.y = -0.5f * r;
      p.z = 0.25f * c * r;
      p.range = 2.0f + c;
      p.tilt = 0.01f * r;
      p.beam = c;
      p.line = 1000u + r;
    }
  cloud.at(2, 1).x = cloud.at(2, 1).y = cloud.at(2, 1).z = cloud.at(2, 1).range =
    std::numeric_limits<float>::quiet_NaN();
  cloud.is_dense = false;
  return cloud;
}

} // namespace

TEST(PointScan, HasTheDocumentedFields)
{
  std::vector<pcl::PCLPointField> fields;
  pcl::getFields<roomscan::PointScan>(fields);
  std::vector<std::string> names;
  for (const auto& f : fields)
    names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "range", "tilt", "beam", "line"}));
  EXPECT_EQ(pcl::getFieldsList(pcl::PointCloud<roomscan::PointScan>()), "x y z range tilt beam line");
  EXPECT_EQ(alignof(roomscan::PointScan), 16u);
  EXPECT_EQ(sizeof(roomscan::PointScan) % 16, 0u);
}

TEST(PointScan, RoundTripsThroughBinaryAndAsciiPcd)
{
  const auto cloud = makeSweep();
  for (bool binary : {true, false}) {
    const std::string path = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + (binary ? "/scan_bin.pcd" : "/scan_ascii.pcd");
    ASSERT_EQ(pcl::io::savePCDFile(path, cloud, binary), 0);
    pcl::PointCloud<roomscan::PointScan> back;
    ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
    ASSERT_EQ(back.width, cloud.width);
    ASSERT_EQ(back.height, cloud.height);
    EXPECT_FALSE(back.is_dense);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& a = cloud[i];
      const auto& b = back[i];
      if (std::isnan(a.x)) {
        EXPECT_TRUE(std::isnan(b.x) && std::isnan(b.range)) << i;
      } else {
        EXPECT_FLOAT_EQ(a.x, b.x);
        EXPECT_FLOAT_EQ(a.y, b.y);
        EXPECT_FLOAT_EQ(a.z, b.z);
        EXPECT_FLOAT_EQ(a.range, b.range);
      }
      EXPECT_FLOAT_EQ(a.tilt, b.tilt);
      EXPECT_EQ(a.beam, b.beam);
      EXPECT_EQ(a.line, b.line);
    }
  }
}

TEST(PointScan, CopiesIntoPlainXyzClouds)
{
  const auto cloud = makeSweep();
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(cloud, xyz);
  ASSERT_EQ(xyz.size(), cloud.size());
  EXPECT_EQ(xyz.height, 3u);
  EXPECT_FLOAT_EQ(xyz.at(4, 2).x, 5.0f);
  EXPECT_FLOAT_EQ(xyz.at(4, 2).z, 2.0f);
}
