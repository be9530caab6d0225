// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/plane_labels.h>

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using roomscan::Plane;

namespace {

/// A plane through centroid with in-plane axis u and the rectangle [-half, half] around the centroid.
Plane
rectanglePlane(int id, const Eigen::Vector3f& normal, const Eigen::Vector3f& centroid, const Eigen::Vector3f& u,
               const Eigen::Vector2f& half)
{
  Plane p;
  p.id = id;
  p.normal = normal;
  p.centroid = centroid;
  p.d = normal.dot(centroid);
  p.setInPlaneAxes(u);
  p.rect_min = -half;
  p.rect_max = half;
  return p;
}

/// Floor z = 0 over [0, 3] x [0, 2] (id 0) and the wall x = 0 over y in [0, 2], z in [0, 2.4] (id 2).
std::vector<Plane>
floorAndWall()
{
  return {rectanglePlane(0, Eigen::Vector3f::UnitZ(), {1.5f, 1.0f, 0.0f}, Eigen::Vector3f::UnitX(), {1.5f, 1.0f}),
          rectanglePlane(2, Eigen::Vector3f::UnitX(), {0.0f, 1.0f, 1.2f}, Eigen::Vector3f::UnitY(), {1.0f, 1.2f})};
}

} // namespace

TEST(PlaneLabels, ColorLabelIsTheIdOrElseTheIndex)
{
  Plane p;
  EXPECT_EQ(roomscan::planeColorLabel(p, 7), 7); // no id: its index
  p.id = 3;
  EXPECT_EQ(roomscan::planeColorLabel(p, 7), 3);
}

TEST(PlaneLabels, NearestPlaneWithinDistanceAndGrownRectangle)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(1.0f, 1.0f, 0.03f));  // floor, 3 cm above
  cloud.push_back(pcl::PointXYZ(1.0f, 1.0f, 0.10f));  // 10 cm above anything: none
  cloud.push_back(pcl::PointXYZ(3.04f, 1.0f, 0.0f));  // on the floor plane, inside the 5 cm margin
  cloud.push_back(pcl::PointXYZ(3.20f, 1.0f, 0.0f));  // on the floor plane, outside its grown rectangle
  cloud.push_back(pcl::PointXYZ(0.02f, 1.0f, 0.01f)); // wall 2 cm away, floor 1 cm away: the nearest wins
  cloud.push_back(pcl::PointXYZ(0.01f, 1.0f, 1.0f));  // wall only
  cloud.push_back(pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f));
  EXPECT_EQ(roomscan::labelByNearestPlane(cloud, floorAndWall(), 0.05f, 0.05f),
            (std::vector<int>{0, -1, 0, -1, 0, 2, -1}));
}

TEST(PlaneLabels, PlanesWithoutIdAreLabelledByTheirIndex)
{
  std::vector<Plane> planes = floorAndWall();
  planes[1].id = -1;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(0.01f, 1.0f, 1.0f));
  EXPECT_EQ(roomscan::labelByNearestPlane(cloud, planes), (std::vector<int>{1}));
}

TEST(PlaneLabels, EmptyInputsAndBadParameters)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  EXPECT_TRUE(roomscan::labelByNearestPlane(cloud, floorAndWall()).empty());
  cloud.push_back(pcl::PointXYZ(1.0f, 1.0f, 0.0f));
  EXPECT_EQ(roomscan::labelByNearestPlane(cloud, {}), (std::vector<int>{-1}));
  EXPECT_THROW(roomscan::labelByNearestPlane(cloud, floorAndWall(), 0.0f), std::invalid_argument);
  EXPECT_THROW(roomscan::labelByNearestPlane(cloud, floorAndWall(), 0.05f, -1.0f), std::invalid_argument);
  try {
    roomscan::labelByNearestPlane(cloud, floorAndWall(), -0.5f);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::labelByNearestPlane: max_distance"), std::string::npos);
  }
}
