// SPDX-License-Identifier: BSD-3-Clause
// resolveViewpoint and loadSensorCloud: the sensor of a scan whose tilt axis and beam centre are known exactly.
#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/sensor_position.h>

#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

const Eigen::Vector3f kSensor(0.4f, -0.7f, 0.9f); // where the rays leave [m]

/** A 2D scanner at kSensor nodding about the y axis inside a 10 x 8 x 3 m room centred on the origin: `rows`
  * profiles of 181 beams 1 deg apart, at tilts -30 deg + 1 deg per row. Exact (no noise). */
Cloud
noddingRoomScan(int rows = 60)
{
  const Eigen::Array3f half(5.0f, 4.0f, 1.5f);
  const float deg = static_cast<float>(M_PI) / 180.0f;
  Cloud cloud(181, static_cast<std::uint32_t>(rows));
  for (int r = 0; r < rows; ++r) {
    const float tilt = (-30.0f + static_cast<float>(r)) * deg;
    const Eigen::Vector3f across(std::cos(tilt), 0.0f, -std::sin(tilt)); // the profile's direction off the axis
    for (int b = 0; b < 181; ++b) {
      const float beam = static_cast<float>(b) * deg;
      const Eigen::Vector3f dir = std::cos(beam) * Eigen::Vector3f::UnitY() + std::sin(beam) * across;
      float reach = std::numeric_limits<float>::infinity(); // distance to the first wall the ray meets
      for (int k = 0; k < 3; ++k)
        if (std::abs(dir[k]) > 1e-6f)
          reach = std::min(reach, (std::copysign(half[k], dir[k]) - kSensor[k]) / dir[k]);
      cloud.at(b, r).getVector3fMap() = kSensor + reach * dir;
    }
  }
  return cloud;
}

} // namespace

TEST(SensorPosition, AutoTakesTheRowsWhenTheViewpointIsElsewhere)
{
  const Cloud cloud = noddingRoomScan();
  const roomscan::SensorPosition s = roomscan::resolveViewpoint("auto", cloud, Eigen::Vector3f::Zero());
  EXPECT_EQ(s.source, "rows");
  EXPECT_LT((s.origin - kSensor).norm(), 0.005f) << s.origin.transpose();
  ASSERT_TRUE(s.axis);
  EXPECT_GT(std::abs(s.axis->direction.y()), 0.9999f);
}

TEST(SensorPosition, AutoKeepsAViewpointThatIsTheSensor)
{
  const Cloud cloud = noddingRoomScan();
  const Eigen::Vector3f stored = kSensor + Eigen::Vector3f(0.01f, 0.0f, 0.0f); // within 5 cm
  const roomscan::SensorPosition s = roomscan::resolveViewpoint("", cloud, stored);
  EXPECT_EQ(s.source, "file");
  EXPECT_EQ(s.origin, stored);
}

TEST(SensorPosition, FileAndGivenPointAreTakenAsTheyAre)
{
  const Cloud cloud = noddingRoomScan();
  const roomscan::SensorPosition file = roomscan::resolveViewpoint("file", cloud, Eigen::Vector3f::Zero());
  EXPECT_EQ(file.source, "file");
  EXPECT_EQ(file.origin, Eigen::Vector3f::Zero());
  EXPECT_TRUE(file.axis); // (the axis is found all the same, for the classifier)
  const roomscan::SensorPosition given = roomscan::resolveViewpoint("1,-1.5,2", cloud, Eigen::Vector3f::Zero());
  EXPECT_EQ(given.source, "given");
  EXPECT_EQ(given.origin, Eigen::Vector3f(1.0f, -1.5f, 2.0f));
}

TEST(SensorPosition, AnUnorganizedCloudHasNoAxis)
{
  Cloud cloud = noddingRoomScan();
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  const Eigen::Vector3f stored(1.0f, 2.0f, 0.5f);
  const roomscan::SensorPosition s = roomscan::resolveViewpoint("auto", cloud, stored);
  EXPECT_EQ(s.source, "file");
  EXPECT_EQ(s.origin, stored);
  EXPECT_FALSE(s.axis);
}

TEST(SensorPosition, BadTextIsRefusedNamingIt)
{
  const Cloud cloud = noddingRoomScan(12);
  EXPECT_THROW(roomscan::parseViewpointOption("there"), std::invalid_argument);
  EXPECT_NO_THROW(roomscan::parseViewpointOption("auto"));
  EXPECT_NO_THROW(roomscan::parseViewpointOption("file"));
  EXPECT_NO_THROW(roomscan::parseViewpointOption("0,0,1"));
  try {
    roomscan::resolveViewpoint("1,2", cloud, Eigen::Vector3f::Zero());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--viewpoint must be auto, file or x,y,z, got '1,2'");
  }
}

TEST(SensorPosition, LoadSensorCloudSetsTheCloudsOriginToTheSensor)
{
  Cloud scan = noddingRoomScan();
  scan.at(5, 3).getVector3fMap() = Eigen::Vector3f::Zero(); // a missing return, as many scanners write it
  scan.sensor_origin_ = Eigen::Vector4f(0.0f, 0.0f, 0.0f, 0.0f);
  const std::string path = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/sensor_position_scan.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, scan), 0);

  const roomscan::SensorCloud c = roomscan::loadSensorCloud(path, "auto", false);
  EXPECT_EQ(c.sensor.source, "rows");
  EXPECT_EQ(c.origin, Eigen::Vector4f::Zero());
  EXPECT_EQ(c.cloud->sensor_origin_.head<3>(), c.sensor.origin);
  EXPECT_LT((c.sensor.origin - kSensor).norm(), 0.005f);
  ASSERT_EQ(c.cloud->size(), scan.size());
  EXPECT_EQ(c.cloud->width, scan.width);
  EXPECT_TRUE(std::isnan(c.cloud->at(5, 3).x)); // (0, 0, 0) is invalid unless keep_zero
  EXPECT_EQ(c.blob.width * c.blob.height, scan.size());

  const roomscan::SensorCloud kept = roomscan::loadSensorCloud(path, "file", true);
  EXPECT_EQ(kept.sensor.source, "file");
  EXPECT_EQ(kept.cloud->at(5, 3).x, 0.0f);
  EXPECT_EQ(kept.cloud->sensor_origin_.head<3>(), Eigen::Vector3f::Zero());
}

TEST(SensorPosition, LoadSensorCloudNamesAMissingFile)
{
  const std::string path = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/no_such_scan.pcd";
  try {
    roomscan::loadSensorCloud(path, "auto", false);
    FAIL() << "no exception";
  } catch (const roomscan::IOError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_scan.pcd"), std::string::npos) << e.what();
  }
}
