// SPDX-License-Identifier: BSD-3-Clause
// CuboidComposer: robustness (no planes, non-finite planes, invalid params), known answers on planes of exactly known
// boxes, no cuboid of a room's corner, and the office's desk and cupboards against the simulator's truth.
#include "shapes_bench.h"

#include <roomscan/segmentation/cuboid_composer.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <limits>

namespace {

using roomscan::Cuboid;
using roomscan::CuboidComposer;
using roomscan::CuboidParams;
using roomscan::Plane;
using roomscan::PlaneClass;

/** A rectangular face: centre, outward normal, in-plane axis u, half sizes along u and normal x u [m]. */
Plane
face(int id, const Eigen::Vector3f& centre, const Eigen::Vector3f& normal, const Eigen::Vector3f& u, float half_u,
     float half_v, PlaneClass label)
{
  Plane p;
  p.id = id;
  p.normal = normal;
  p.d = normal.dot(centre);
  p.centroid = centre;
  p.u = u;
  p.v = normal.cross(u);
  p.rect_min = Eigen::Vector2f(-half_u, -half_v);
  p.rect_max = Eigen::Vector2f(half_u, half_v);
  p.box_min = Eigen::Vector3f::Constant(INFINITY);
  p.box_max = Eigen::Vector3f::Constant(-INFINITY);
  for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const Eigen::Vector3f c = centre + a * half_u * p.u + b * half_v * p.v;
    p.outline.push_back(c);
    p.box_min = p.box_min.cwiseMin(c);
    p.box_max = p.box_max.cwiseMax(c);
  }
  p.label = label;
  return p;
}

/** Floor at z = 0 and the wall x = 3 (normal towards the room, -x), as the classifier labels them. */
std::vector<Plane>
room()
{
  return {face(0, {0, 0, 0}, Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(), 3, 3, PlaneClass::floor),
          face(1, {3, 0, 1.4f}, -Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 3, 1.4f, PlaneClass::wall)};
}

std::vector<Cuboid>
compose(const std::vector<Plane>& planes, const CuboidParams& params = {})
{
  CuboidComposer composer;
  composer.setParams(params);
  std::vector<Cuboid> out;
  composer.compose(planes, out);
  return out;
}

roomscan::shapes_eval::OrientedBox
boxOf(const Cuboid& c)
{
  return {c.center.cast<double>(), c.size.cast<double>(), c.axes.cast<double>()};
}

} // namespace

TEST(CuboidComposer, NoPlanesGiveNoCuboids)
{
  EXPECT_TRUE(compose({}).empty());
  EXPECT_TRUE(compose(room()).empty()) << "a floor and a wall are structure, not a box";
}

TEST(CuboidComposer, NonFinitePlanesAreSkipped)
{
  auto planes = room();
  Plane bad = face(2, {1, 1, 0.5f}, Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(), 0.5f, 0.5f, PlaneClass::table);
  bad.normal = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  planes.push_back(bad);
  EXPECT_TRUE(compose(planes).empty());
}

TEST(CuboidComposer, InvalidParamsThrowNamingTheField)
{
  const std::pair<const char*, std::function<void(CuboidParams&)>> bad[] = {
    {"perpendicular_tolerance_deg", [](CuboidParams& p) { p.perpendicular_tolerance_deg = 50.0f; }},
    {"edge_distance", [](CuboidParams& p) { p.edge_distance = 0.0f; }},
    {"min_edge_overlap", [](CuboidParams& p) { p.min_edge_overlap = 1.5f; }},
    {"max_face_area", [](CuboidParams& p) { p.max_face_area = -1.0f; }},
    {"support_gap", [](CuboidParams& p) { p.support_gap = std::numeric_limits<float>::quiet_NaN(); }},
    {"lone_front_max_depth", [](CuboidParams& p) { p.lone_front_max_depth = -0.1f; }},
    {"table_max_height", [](CuboidParams& p) { p.table_max_height = 0.1f; }},
    {"cupboard_min_height", [](CuboidParams& p) { p.cupboard_min_height = 0.0f; }},
    {"detached_gap", [](CuboidParams& p) { p.detached_gap = 0.0f; }},
    {"detached_share", [](CuboidParams& p) { p.detached_share = 0.5f; }},
    {"up", [](CuboidParams& p) { p.up = Eigen::Vector3f::Zero(); }}};
  for (const auto& [field, spoil] : bad) {
    CuboidParams p;
    spoil(p);
    CuboidComposer composer;
    try {
      composer.setParams(p);
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

TEST(CuboidComposer, ComposesABoxOfThreeFacesReachingTheFloorAndTheWall)
{
  // A box x in [2.4, 3] (against the wall x = 3), y in [-0.5, 0.5], z in [0, 0.8], seen from x < 2.4: its top, its
  // front and its -y side; the side's points end 10 cm above the floor (occluded), the top's 5 cm short of the wall.
  auto planes = room();
  planes.push_back(
    face(2, {2.675f, 0, 0.8f}, Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(), 0.275f, 0.5f, PlaneClass::table));
  planes.push_back(
    face(3, {2.4f, 0, 0.4f}, -Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.5f, 0.4f, PlaneClass::other));
  planes.push_back(face(4, {2.675f, -0.5f, 0.45f}, -Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitX(), 0.275f, 0.35f,
                        PlaneClass::other));
  const auto cuboids = compose(planes);
  ASSERT_EQ(cuboids.size(), 1u);
  const Cuboid& c = cuboids[0];
  EXPECT_EQ(c.planes, (std::vector<int>{2, 3, 4}));
  const roomscan::shapes_eval::OrientedBox truth{{2.7, 0, 0.4}, {0.6, 1.0, 0.8}, Eigen::Matrix3d::Identity()};
  EXPECT_GT(roomscan::shapes_eval::boxIoU(boxOf(c), truth), 0.97);
  EXPECT_NEAR(c.axes.row(2).dot(Eigen::Vector3f::UnitZ()), 1.0f, 1e-5f);
  EXPECT_NEAR(c.axes.determinant(), 1.0f, 1e-5f);
  EXPECT_EQ(c.label, PlaneClass::table) << "a top 0.8 m above the floor";
}

TEST(CuboidComposer, PlanesThatMeetFarFromTheirEdgesMakeNoCuboid)
{
  // Perpendicular, but the vertical plane stands 1 m in front of the top's edge: no shared edge.
  auto planes = room();
  planes.push_back(
    face(2, {1.5f, 0, 0.8f}, Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(), 0.3f, 0.5f, PlaneClass::other));
  planes.push_back(
    face(3, {0.2f, 0, 0.4f}, -Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.5f, 0.4f, PlaneClass::other));
  EXPECT_TRUE(compose(planes).empty());
}

TEST(CuboidComposer, TheOfficesCupboardsAndDeskAreCuboidsOfTheirTrueSize)
{
  const auto scene = roomscan::Scene::load("office");
  roomscan::VirtualTiltScanner::Params p;
  p.seed = 5;
  const auto sweep = roomscan::shapes_eval::simulateShapeSweep(scene, p);
  roomscan::GridPlaneSegmentation<roomscan::PointScan> seg;
  seg.setInputCloud(sweep.cloud);
  std::vector<Plane> planes;
  seg.extract(planes);
  roomscan::PlaneClassifier classifier;
  classifier.classify(planes);
  const auto cuboids = compose(planes);
  for (const auto& c : cuboids)
    std::printf("  cuboid %d: centre (%.3f %.3f %.3f), size %.2f x %.2f x %.2f, %zu planes, %s\n", c.id, c.center.x(),
                c.center.y(), c.center.z(), c.size.x(), c.size.y(), c.size.z(), c.planes.size(),
                roomscan::toString(c.label).c_str());
  const std::map<std::string, PlaneClass> expected = {{"cupboard1", PlaneClass::cupboard},
                                                      {"cupboard2", PlaneClass::cupboard},
                                                      {"desk3", PlaneClass::table},
                                                      {"low", PlaneClass::table},
                                                      {"sideboard", PlaneClass::cupboard}};
  for (const auto& f : roomscan::shapes_eval::furnitureOf(scene, sweep)) {
    double best = 0.0;
    const Cuboid* match = nullptr;
    for (const auto& c : cuboids)
      if (const double iou = roomscan::shapes_eval::boxIoU(boxOf(c), f.box); iou > best) {
        best = iou;
        match = &c;
      }
    std::printf("  %s: best IoU %.3f\n", f.name.c_str(), best);
    const auto it = expected.find(f.name);
    if (it == expected.end())
      continue;
    ASSERT_NE(match, nullptr) << f.name;
    EXPECT_GE(best, 0.8) << f.name;
    EXPECT_EQ(match->label, it->second) << f.name;
  }
}

TEST(CuboidComposer, BoxesStandUprightOnTheFloorAlongTheWalls)
{
  // A lone desk top 0.75 m up whose rectangle is turned 6 deg from the wall x = 3 (as the rectangle of a partly hidden
  // top comes out): the desk stands along the wall, upright, from the floor to its top.
  const float turn = 6.0f * static_cast<float>(M_PI) / 180.0f;
  std::vector<Plane> planes = room();
  planes.push_back(face(2, {1.5f, 0.5f, 0.75f}, Eigen::Vector3f::UnitZ(),
                        Eigen::Vector3f(std::cos(turn), std::sin(turn), 0.0f), 0.8f, 0.4f, PlaneClass::table));
  const auto desk = compose(planes);
  ASSERT_EQ(desk.size(), 1u);
  EXPECT_GT(std::abs(desk[0].axes.row(0).dot(Eigen::Vector3f::UnitX())), std::cos(0.1 * M_PI / 180.0))
    << "turned as the wall, not as the rectangle: " << desk[0].axes.row(0);
  EXPECT_GT(desk[0].axes.row(2).dot(Eigen::Vector3f::UnitZ()), 0.99999f);
  EXPECT_NEAR(desk[0].center.z() - 0.5f * desk[0].size.z(), 0.0f, 1e-4f) << "from the floor";
  // A top sloping 15 deg (a sofa's seat, a chair's) is no face of a box, and no box is tilted by it.
  const Eigen::Vector3f sloping =
    Eigen::AngleAxisf(15.0f * static_cast<float>(M_PI) / 180.0f, Eigen::Vector3f::UnitY()) * Eigen::Vector3f::UnitZ();
  std::vector<Plane> sofa = room();
  sofa.push_back(face(2, {1.0f, -1.0f, 0.45f}, sloping, Eigen::Vector3f::UnitY(), 0.5f, 0.3f, PlaneClass::table));
  EXPECT_TRUE(compose(sofa).empty());
  // A front whose outline reaches 0.4 m below the floor (its rectangle overshoots) makes a box that stops at it.
  std::vector<Plane> low = room();
  low.push_back(
    face(2, {2.6f, 1.0f, 0.2f}, -Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.5f, 0.6f, PlaneClass::cupboard));
  const auto front = compose(low);
  ASSERT_EQ(front.size(), 1u);
  EXPECT_NEAR(front[0].center.z() - 0.5f * front[0].size.z(), 0.0f, 1e-4f) << "nothing stands below the floor";
}

namespace {

/** A desk top's plane as the extractor gives it when it took in the line of the wall's points at the desk's height:
  * the top x in [1.6, 2.8], y in [-0.4, 0.4] at z = 0.75 in points 2 cm apart (lines `line_spacing` apart along x
  * when set), and the wall x = 3's points at that height; its outline reaches the wall. */
Plane
deskTopWithTheWallsLine(pcl::PointCloud<pcl::PointXYZ>& cloud, float line_spacing, float last_line_x)
{
  cloud.clear();
  Plane top =
    face(2, {2.3f, 0, 0.75f}, Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(), 0.7f, 0.4f, PlaneClass::table);
  const auto add = [&](float x, float y) {
    top.inliers.push_back(static_cast<int>(cloud.size()));
    cloud.push_back(pcl::PointXYZ(x, y, 0.75f));
  };
  const float step_x = line_spacing > 0.0f ? line_spacing : 0.02f;
  for (float x = 1.6f; x <= 2.8f + 1e-4f; x += step_x)
    for (float y = -0.4f; y <= 0.4f + 1e-4f; y += 0.02f)
      add(x, y);
  for (float y = -0.4f; y <= 0.4f + 1e-4f; y += 0.02f)
    add(last_line_x, y);
  return top;
}

std::vector<Cuboid>
composeWithCloud(const std::vector<Plane>& planes, const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  CuboidComposer composer;
  composer.setInputCloud(cloud.makeShared());
  std::vector<Cuboid> out;
  composer.compose(planes, out);
  return out;
}

} // namespace

TEST(CuboidComposer, TheWallsPointsInADeskTopsPlaneAreNotTheDesk)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  auto planes = room();
  planes.push_back(deskTopWithTheWallsLine(cloud, 0.0f, 3.0f));
  const roomscan::shapes_eval::OrientedBox truth{{2.2, 0, 0.375}, {1.2, 0.8, 0.75}, Eigen::Matrix3d::Identity()};
  const auto with_points = composeWithCloud(planes, cloud);
  ASSERT_EQ(with_points.size(), 1u);
  EXPECT_GT(roomscan::shapes_eval::boxIoU(boxOf(with_points[0]), truth), 0.97) << with_points[0].size.transpose();
  // Without the points only the outline is known, which reaches the wall.
  const auto outline_only = compose(planes);
  ASSERT_EQ(outline_only.size(), 1u);
  EXPECT_LT(roomscan::shapes_eval::boxIoU(boxOf(outline_only[0]), truth), 0.9) << outline_only[0].size.transpose();
}

TEST(CuboidComposer, AFarTopsScanLinesAndItsEndNearTheWallStayTheTops)
{
  // The top seen from afar, in lines 0.1 m apart, the last (7 % of the points) 2 cm from the wall and 0.18 m beyond
  // the one before: a gap like the others, so the line is the top's.
  pcl::PointCloud<pcl::PointXYZ> cloud;
  auto planes = room();
  planes.push_back(deskTopWithTheWallsLine(cloud, 0.1f, 2.98f));
  const auto lines = composeWithCloud(planes, cloud);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NEAR(lines[0].center.x() + 0.5f * lines[0].size.x(), 2.98f, 1e-3f);
  // The top's last 8 cm (x > 2.7, 8 % of the points) moved 0.2 m on, to 2-8 cm from the wall: parted by a gap, thin,
  // few, but not all on the wall, so still the top's.
  planes.back() = deskTopWithTheWallsLine(cloud, 0.0f, 2.6f);
  for (auto& p : cloud)
    if (p.x > 2.71f)
      p.x += 0.2f;
  const auto parted = composeWithCloud(planes, cloud);
  ASSERT_EQ(parted.size(), 1u);
  EXPECT_NEAR(parted[0].center.x() + 0.5f * parted[0].size.x(), 3.0f, 1e-3f);
}
