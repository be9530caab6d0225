// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/plane_labels.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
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

/// The labelling as first written (every point against every plane, in order): the oracle for the pruned one.
std::vector<int>
referenceLabels(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes, float max_distance,
                float rect_margin)
{
  std::vector<int> labels(cloud.size(), -1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f p = cloud[i].getVector3fMap();
    if (!p.allFinite())
      continue;
    float best = max_distance;
    for (std::size_t k = 0; k < planes.size(); ++k) {
      const Plane& plane = planes[k];
      const float dist = plane.distance(p);
      if (!(dist <= best))
        continue;
      const Eigen::Vector2f ab = plane.toPlane(p);
      if ((ab.array() < plane.rect_min.array() - rect_margin).any() ||
          (ab.array() > plane.rect_max.array() + rect_margin).any())
        continue;
      best = dist; // "<=": of equally near planes the last one wins
      labels[i] = roomscan::planeColorLabel(plane, k);
    }
  }
  return labels;
}

/// Random planes in a 10 x 8 x 3 m room: unit frames, a few skewed or non-finite ones, exact copies (ties) and
/// planes 2 * max_distance apart (ties at the same distance from both sides).
std::vector<Plane>
randomPlanes(std::mt19937& rng, int count, float max_distance)
{
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), x(0.0f, 10.0f), y(0.0f, 8.0f), z(0.0f, 3.0f),
    half(0.05f, 2.0f);
  std::vector<Plane> planes;
  while (static_cast<int>(planes.size()) < count) {
    const auto k = planes.size();
    const int kind = static_cast<int>(rng() % 16);
    if (kind == 0 && k > 0) { // a copy of an earlier plane under another id
      Plane copy = planes[rng() % k];
      copy.id = static_cast<int>(rng() % 3 == 0 ? -1 : k);
      planes.push_back(copy);
      continue;
    }
    Eigen::Vector3f normal(unit(rng), unit(rng), unit(rng));
    if (kind <= 5) // axis-aligned, as walls, floors and tables are
      normal = Eigen::Vector3f::Unit(rng() % 3) * (rng() % 2 ? 1.0f : -1.0f);
    if (normal.norm() < 0.1f)
      continue;
    Plane p = rectanglePlane(static_cast<int>(rng() % 5 == 0 ? -1 : k), normal.normalized(),
                             Eigen::Vector3f(x(rng), y(rng), z(rng)), Eigen::Vector3f(unit(rng), unit(rng), unit(rng)),
                             Eigen::Vector2f(half(rng), half(rng)));
    p.rect_min.x() -= half(rng); // not centred on the centroid
    if (kind == 6)               // u and v neither unit nor orthogonal
      p.v = (p.v + 0.7f * p.u).eval() * 1.3f;
    if (kind == 7 && rng() % 4 == 0) // a non-finite centroid: the rectangle test passes everywhere
      p.centroid.x() = std::numeric_limits<float>::quiet_NaN();
    planes.push_back(p);
    if (kind == 8) { // the same plane shifted by 2 * max_distance: points half-way are as near to both
      Plane twin = p;
      twin.id = static_cast<int>(k + 1);
      twin.d += 2.0f * max_distance;
      twin.centroid += 2.0f * max_distance * twin.normal;
      planes.push_back(twin);
    }
  }
  planes.resize(count);
  return planes;
}

/// Points anywhere in the room, and points near, on and exactly max_distance off random planes.
pcl::PointCloud<pcl::PointXYZ>
randomPoints(std::mt19937& rng, const std::vector<Plane>& planes, int count, float max_distance)
{
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), x(-0.5f, 10.5f), y(-0.5f, 8.5f), z(-0.5f, 3.5f);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  while (static_cast<int>(cloud.size()) < count) {
    const int kind = static_cast<int>(rng() % 8);
    const Plane& plane = planes[rng() % planes.size()];
    Eigen::Vector3f p(x(rng), y(rng), z(rng));
    if (kind >= 2 && plane.centroid.allFinite()) {
      const Eigen::Vector2f ab(2.5f * unit(rng), 2.5f * unit(rng));
      p = plane.fromPlane(ab) + 1.5f * max_distance * unit(rng) * plane.normal;
      if (kind == 7 && plane.normal.cwiseAbs().maxCoeff() == 1.0f) { // exactly max_distance or half-way off
        const int axis = static_cast<int>(plane.normal.cwiseAbs().maxCoeff() == std::abs(plane.normal.x())   ? 0
                                          : plane.normal.cwiseAbs().maxCoeff() == std::abs(plane.normal.y()) ? 1
                                                                                                             : 2);
        p[axis] = plane.normal[axis] * plane.d + (rng() % 2 ? max_distance : -max_distance);
      }
    }
    if (kind == 1 && rng() % 8 == 0)
      p.y() = std::numeric_limits<float>::quiet_NaN();
    cloud.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  return cloud;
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

TEST(PlaneLabels, PrunedLabellingEqualsTheReferenceOnRandomPlanesAndTies)
{
  std::mt19937 rng(18);
  std::size_t labelled = 0, ties = 0;
  for (const int plane_count : {1, 7, 60, 600, 3000}) {
    for (const float max_distance : {0.05f, 0.2f}) {
      for (const float margin : {0.0f, 0.05f}) {
        SCOPED_TRACE(std::to_string(plane_count) + " planes, " + std::to_string(max_distance) + " m, margin " +
                     std::to_string(margin));
        const std::vector<Plane> planes = randomPlanes(rng, plane_count, max_distance);
        const pcl::PointCloud<pcl::PointXYZ> cloud = randomPoints(rng, planes, 4000, max_distance);
        const std::vector<int> expected = referenceLabels(cloud, planes, max_distance, margin);
        const std::vector<int> actual = roomscan::labelByNearestPlane(cloud, planes, max_distance, margin);
        ASSERT_EQ(actual, expected);
        for (std::size_t i = 0; i < cloud.size(); ++i) {
          labelled += expected[i] >= 0;
          // A tie: some other plane that passes the test is exactly as near as the chosen one.
          if (expected[i] < 0)
            continue;
          int passing_at_best = 0;
          float best = max_distance;
          for (const Plane& plane : planes) {
            const float dist = plane.distance(cloud[i].getVector3fMap());
            const Eigen::Vector2f ab = plane.toPlane(cloud[i].getVector3fMap());
            if (!(dist <= max_distance) || (ab.array() < plane.rect_min.array() - margin).any() ||
                (ab.array() > plane.rect_max.array() + margin).any())
              continue;
            if (dist < best) {
              best = dist;
              passing_at_best = 1;
            } else if (dist == best) {
              ++passing_at_best;
            }
          }
          ties += passing_at_best > 1;
        }
      }
    }
  }
  // The oracle saw real work: many labelled points, and ties decided by the order.
  EXPECT_GT(labelled, 20000u);
  EXPECT_GT(ties, 500u);
}

TEST(PlaneLabels, TiesGoToTheLastOfTheEquallyNearPlanes)
{
  // Floor z = 0 (id 4), its copy (id 9), and z = 0.1 (id 6): at z = 0.05 all three are 0.05 m away.
  std::vector<Plane> planes = {
    rectanglePlane(4, Eigen::Vector3f::UnitZ(), {1.0f, 1.0f, 0.0f}, Eigen::Vector3f::UnitX(), {1.0f, 1.0f}),
    rectanglePlane(6, Eigen::Vector3f::UnitZ(), {1.0f, 1.0f, 0.1f}, Eigen::Vector3f::UnitX(), {1.0f, 1.0f}),
    rectanglePlane(9, Eigen::Vector3f::UnitZ(), {1.0f, 1.0f, 0.0f}, Eigen::Vector3f::UnitX(), {1.0f, 1.0f})};
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(1.0f, 1.0f, 0.05f)); // all three at exactly max_distance: the last
  cloud.push_back(pcl::PointXYZ(1.0f, 1.0f, 0.0f));  // on 4 and 9: the last of the two
  cloud.push_back(pcl::PointXYZ(1.0f, 1.0f, 0.08f)); // 6 is nearest
  EXPECT_EQ(roomscan::labelByNearestPlane(cloud, planes, 0.05f, 0.0f), (std::vector<int>{9, 9, 6}));
  std::swap(planes[1], planes[2]); // now 6 is last
  EXPECT_EQ(roomscan::labelByNearestPlane(cloud, planes, 0.05f, 0.0f), (std::vector<int>{6, 9, 6}));
}
