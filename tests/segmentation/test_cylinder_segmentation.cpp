// SPDX-License-Identifier: BSD-3-Clause
// CylinderSegmentation: robustness (empty, NaN, indices, invalid params), known answers on simulated scenes with
// bins and pillars, and no cylinder on the planes, edges and corners of rooms and furniture.
#include "shapes_bench.h"

#include <roomscan/segmentation/cylinder_segmentation.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <limits>

namespace {

using roomscan::Cylinder;
using roomscan::CylinderParams;
using roomscan::CylinderSegmentation;
using roomscan::PointScan;
using roomscan::shapes_eval::ShapeSweep;

ShapeSweep
sweepOf(const roomscan::Scene& scene, double noise = 0.01, std::uint64_t seed = 3,
        const Eigen::Isometry3f& T = Eigen::Isometry3f::Identity())
{
  roomscan::VirtualTiltScanner::Params p;
  p.noise_sigma = noise;
  p.seed = seed;
  return roomscan::shapes_eval::simulateShapeSweep(scene, p, T);
}

std::vector<roomscan::Plane>
planesOf(const ShapeSweep& sweep)
{
  roomscan::GridPlaneSegmentation<PointScan> seg;
  seg.setInputCloud(sweep.cloud);
  std::vector<roomscan::Plane> planes;
  seg.extract(planes);
  return planes;
}

std::vector<Cylinder>
cylindersOf(const ShapeSweep& sweep, const std::vector<roomscan::Plane>& planes, CylinderParams params = {})
{
  CylinderSegmentation<PointScan> cyl;
  cyl.setParams(params);
  cyl.setInputCloud(sweep.cloud);
  cyl.setPlanes(planes);
  std::vector<Cylinder> found;
  cyl.segment(found);
  return found;
}

CylinderParams
upright()
{
  CylinderParams p;
  p.up = Eigen::Vector3f::UnitZ();
  return p;
}

void
printCylinders(const char* what, const std::vector<Cylinder>& found)
{
  for (const auto& c : found)
    std::printf("  %s: cylinder %d at (%.3f %.3f %.3f) axis (%.3f %.3f %.3f) r %.4f extent %.2f, %zu points, rms "
                "%.4f, arc %.0f deg\n",
                what, c.id, c.axis_point.x(), c.axis_point.y(), c.axis_point.z(), c.axis.x(), c.axis.y(), c.axis.z(),
                c.radius, c.extent.y(), c.inliers.size(), c.rms, c.arc_deg);
}

/** Holds every true cylinder of >= 300 points to a match within the tolerances, and allows no false positive. */
void
expectKnownCylinders(const ShapeSweep& sweep, const std::vector<Cylinder>& found, double radius_tol,
                     double axis_tol_deg, double position_tol, const char* where, std::size_t min_points = 150)
{
  const auto scores = roomscan::shapes_eval::scoreCylinders(sweep, found, min_points);
  EXPECT_FALSE(scores.matches.empty()) << where << ": the scene shows no cylinder of " << min_points << " points";
  for (const auto& m : scores.matches) {
    const auto& truth = sweep.truth.cylinders[m.truth];
    ASSERT_GE(m.found, 0) << where << ": missed '" << truth.id << "' (" << m.truth_points << " points)";
    EXPECT_LE(m.radius_error, radius_tol) << where << ": " << truth.id;
    EXPECT_LE(m.axis_error_deg, axis_tol_deg) << where << ": " << truth.id;
    EXPECT_LE(m.position_error, position_tol) << where << ": " << truth.id;
  }
  EXPECT_EQ(scores.false_positives, 0) << where;
}

} // namespace

TEST(CylinderSegmentation, EmptyCloudGivesNoCylinders)
{
  CylinderSegmentation<pcl::PointXYZ> cyl;
  cyl.setInputCloud(std::make_shared<pcl::PointCloud<pcl::PointXYZ>>());
  std::vector<Cylinder> found{Cylinder{}};
  cyl.segment(found);
  EXPECT_TRUE(found.empty());
}

TEST(CylinderSegmentation, AllNanCloudGivesNoCylinders)
{
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(100, 50);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : *cloud)
    p.x = p.y = p.z = nan;
  CylinderSegmentation<pcl::PointXYZ> cyl;
  cyl.setInputCloud(cloud);
  std::vector<pcl::ModelCoefficients> coefficients(1);
  std::vector<pcl::PointIndices> inliers(1);
  cyl.segment(coefficients, inliers);
  EXPECT_TRUE(coefficients.empty());
  EXPECT_TRUE(inliers.empty());
}

TEST(CylinderSegmentation, InvalidParamsThrowNamingTheField)
{
  const std::pair<const char*, std::function<void(CylinderParams&)>> bad[] = {
    {"min_radius", [](CylinderParams& p) { p.min_radius = 0.0f; }},
    {"max_radius", [](CylinderParams& p) { p.max_radius = 0.01f; }},
    {"inlier_distance", [](CylinderParams& p) { p.inlier_distance = -1.0f; }},
    {"normal_max_angle_deg", [](CylinderParams& p) { p.normal_max_angle_deg = 120.0f; }},
    {"normal_radius", [](CylinderParams& p) { p.normal_radius = std::numeric_limits<float>::quiet_NaN(); }},
    {"cluster_distance", [](CylinderParams& p) { p.cluster_distance = 0.0f; }},
    {"min_points", [](CylinderParams& p) { p.min_points = 2; }},
    {"iterations", [](CylinderParams& p) { p.iterations = 0; }},
    {"min_arc_deg", [](CylinderParams& p) { p.min_arc_deg = 400.0f; }},
    {"min_arc_fill", [](CylinderParams& p) { p.min_arc_fill = 0.0f; }},
    {"max_line_rms_ratio", [](CylinderParams& p) { p.max_line_rms_ratio = 0.0f; }},
    {"min_roundness", [](CylinderParams& p) { p.min_roundness = -0.001f; }},
    {"min_normal_turn", [](CylinderParams& p) { p.min_normal_turn = 1.5f; }},
    {"max_inside_ratio", [](CylinderParams& p) { p.max_inside_ratio = -0.1f; }},
    {"max_axis_tilt_deg", [](CylinderParams& p) { p.max_axis_tilt_deg = 95.0f; }},
    {"up", [](CylinderParams& p) { p.up = Eigen::Vector3f(0, 0, std::numeric_limits<float>::infinity()); }},
    {"max_per_cluster", [](CylinderParams& p) { p.max_per_cluster = 0; }},
    {"threads", [](CylinderParams& p) { p.threads = -1; }}};
  for (const auto& [field, spoil] : bad) {
    CylinderParams p;
    spoil(p);
    CylinderSegmentation<pcl::PointXYZ> cyl;
    try {
      cyl.setParams(p);
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(CylinderParams{}.validate());
}

TEST(CylinderSegmentation, FindsTheOfficeBinWithItsRadiusAndAxis)
{
  const auto scene = roomscan::Scene::load("office");
  const ShapeSweep sweep = sweepOf(scene);
  const auto found = cylindersOf(sweep, planesOf(sweep), upright());
  printCylinders("office", found);
  expectKnownCylinders(sweep, found, 0.005, 1.0, 0.01, "office, 1 cm");
}

TEST(CylinderSegmentation, FindsThePillarsOfTheCorridorAndTheHall)
{
  for (const char* name : {"corridor", "hall"}) {
    const auto scene = roomscan::Scene::load(name);
    const ShapeSweep sweep = sweepOf(scene);
    const auto found = cylindersOf(sweep, planesOf(sweep), upright());
    printCylinders(name, found);
    expectKnownCylinders(sweep, found, 0.005, 1.0, 0.01, name);
  }
}

TEST(CylinderSegmentation, AtThreeCentimetresOfNoiseTheCorridorsPillarIsFoundByTheDeviationItsLinesLeave)
{
  // At 3 cm of noise the 0.19 m pillar's circle rms is 0.88-0.93 of its best two lines', a coin toss against
  // max_line_rms_ratio 0.9; the lines' deviation from its arc (9.5-10 mm over some 3000 inliers) is no chance.
  const auto scene = roomscan::Scene::load("corridor");
  int missed_by_the_ratio = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const ShapeSweep sweep = sweepOf(scene, 0.03, seed);
    const auto planes = planesOf(sweep);
    CylinderParams p = upright();
    p.inlier_distance = 0.075f; // 2.5 sigma, as the tool takes it from the measured noise
    const auto found = cylindersOf(sweep, planes, p);
    const auto scores = roomscan::shapes_eval::scoreCylinders(sweep, found, 300);
    ASSERT_EQ(scores.matches.size(), 1u) << "seed " << seed;
    EXPECT_GE(scores.matches[0].found, 0) << "seed " << seed << ": the pillar is missed";
    EXPECT_EQ(scores.false_positives, 0) << "seed " << seed;
    p.min_roundness = 0.0f;
    const auto by_ratio = roomscan::shapes_eval::scoreCylinders(sweep, cylindersOf(sweep, planes, p), 300);
    missed_by_the_ratio += by_ratio.matches[0].found < 0;
  }
  EXPECT_GE(missed_by_the_ratio, 1);
}

TEST(CylinderSegmentation, FindsBinsAndPillarsOfRadiiFromTenToFiftyCentimetres)
{
  // data/scenes/objects.json: radii 0.1, 0.2, 0.3, 0.4, 0.5 m. At 3 cm the inlier distance is 2.5 sigma, as the
  // tool takes it from the noise the plane extraction measures; the issue's 300-point bar holds there.
  const auto scene = roomscan::Scene::load("objects");
  for (const double noise : {0.01, 0.03}) {
    const ShapeSweep sweep = sweepOf(scene, noise);
    CylinderParams p = upright();
    p.inlier_distance = std::max(p.inlier_distance, static_cast<float>(2.5 * noise));
    const auto found = cylindersOf(sweep, planesOf(sweep), p);
    printCylinders(noise < 0.02 ? "objects, 1 cm" : "objects, 3 cm", found);
    if (noise < 0.02)
      expectKnownCylinders(sweep, found, 0.005, 1.0, 0.01, "objects, 1 cm");
    else
      expectKnownCylinders(sweep, found, 0.02, 1.0, 0.03, "objects, 3 cm", 300);
  }
}

TEST(CylinderSegmentation, FindsTheBinWithAFreeAxisWhenUpIsUnknown)
{
  // The whole sweep turned and moved: up is no longer +z, and the segmenter is not told where it is.
  const Eigen::Isometry3f T =
    Eigen::Translation3f(1.5f, -2.0f, 0.7f) * Eigen::AngleAxisf(0.9f, Eigen::Vector3f(0.3f, -0.5f, 0.8f).normalized());
  const auto scene = roomscan::Scene::load("corridor");
  const ShapeSweep sweep = sweepOf(scene, 0.01, 3, T);
  const auto found = cylindersOf(sweep, planesOf(sweep));
  printCylinders("corridor, turned", found);
  expectKnownCylinders(sweep, found, 0.005, 1.0, 0.01, "corridor turned, free axis");
}

TEST(CylinderSegmentation, HonoursIndices)
{
  const auto scene = roomscan::Scene::load("corridor");
  const ShapeSweep sweep = sweepOf(scene);
  const auto planes = planesOf(sweep);
  // Only the half of the cloud away from the pillar (its side's points removed): nothing to find.
  auto away = std::make_shared<pcl::Indices>();
  auto near = std::make_shared<pcl::Indices>();
  for (std::size_t i = 0; i < sweep.cloud->size(); ++i)
    (sweep.truth_cylinder[i] >= 0 ? near : away)->push_back(static_cast<int>(i));
  CylinderSegmentation<PointScan> cyl;
  cyl.setParams(upright());
  cyl.setInputCloud(sweep.cloud);
  cyl.setPlanes(planes);
  cyl.setIndices(away);
  std::vector<Cylinder> found;
  cyl.segment(found);
  EXPECT_TRUE(found.empty()) << found.size() << " cylinders without the pillar's points";
  cyl.setIndices(near);
  cyl.segment(found);
  ASSERT_EQ(found.size(), 1u);
  for (const int i : found[0].inliers)
    ASSERT_GE(sweep.truth_cylinder[i], 0) << "inlier " << i << " is not in the indices";
}

TEST(CylinderSegmentation, SameCylindersAtAnyThreadCountAndSeedGiven)
{
  const auto scene = roomscan::Scene::load("hall");
  const ShapeSweep sweep = sweepOf(scene, 0.03);
  const auto planes = planesOf(sweep);
  CylinderParams p = upright();
  const auto one = cylindersOf(sweep, planes, p);
  p.threads = 2;
  const auto two = cylindersOf(sweep, planes, p);
  ASSERT_FALSE(one.empty());
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].inliers, two[k].inliers);
    EXPECT_EQ(one[k].radius, two[k].radius);
    EXPECT_EQ(one[k].axis_point, two[k].axis_point);
  }
}

TEST(CylinderSegmentation, NoCylinderOnTheCornersEdgesAndFurnitureOfRooms)
{
  // Rooms of 90 degree corners with boxes on the floor and against the walls, and no cylinder at all. Every point
  // is searched (no plane is set): the planes, edges and corners themselves must not fit.
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(R"({
    "name": "corners", "scanner": {"position": [0.3, -0.2, 1.2]},
    "primitives": [
      {"type": "room", "id": "room", "center": [0, 0, 1.4], "size": [5, 4, 2.8]},
      {"type": "box", "id": "crate", "center": [1.4, 1.2, 0.25], "size": [0.5, 0.5, 0.5]},
      {"type": "box", "id": "post", "center": [-1.0, 0.8, 0.6], "size": [0.2, 0.2, 1.2]},
      {"type": "box", "id": "cupboard", "center": [2.2, -1.0, 0.9], "size": [0.6, 1.0, 1.8]},
      {"type": "box", "id": "turned", "center": [-1.5, -1.2, 0.3], "size": [0.4, 0.4, 0.6], "yaw_deg": 30}]})"),
                                               "corners");
  for (const double noise : {0.01, 0.03}) {
    const ShapeSweep sweep = sweepOf(scene, noise);
    const auto found = cylindersOf(sweep, {}, upright());
    printCylinders("corners", found);
    EXPECT_TRUE(found.empty()) << found.size() << " cylinders in a room of boxes at noise " << noise;
  }
  for (const char* name : {"office", "corridor", "hall"}) {
    const auto office = roomscan::Scene::load(name);
    const ShapeSweep sweep = sweepOf(office, 0.03);
    CylinderParams p = upright();
    p.inlier_distance = 0.075f; // 2.5 sigma, as the tool takes it from the measured noise
    const auto found = cylindersOf(sweep, planesOf(sweep), p);
    EXPECT_EQ(roomscan::shapes_eval::scoreCylinders(sweep, found, 150).false_positives, 0) << name << " at 3 cm";
  }
}

TEST(CylinderSegmentation, AnOrganizedSweepAndItsUnorganizedCopyFindTheSameCylinders)
{
  // The organized sweep's normals come from image windows, the copy's from a voxel search of the same radius: two
  // samplings of one neighbourhood, so the cylinders must agree to a fraction of the noise.
  const auto scene = roomscan::Scene::load("objects");
  const ShapeSweep sweep = sweepOf(scene, 0.01);
  const auto planes = planesOf(sweep);
  ShapeSweep copy = sweep;
  copy.cloud = std::make_shared<pcl::PointCloud<PointScan>>(*sweep.cloud);
  copy.cloud->width = static_cast<std::uint32_t>(copy.cloud->size());
  copy.cloud->height = 1;
  ASSERT_TRUE(sweep.cloud->isOrganized());
  ASSERT_FALSE(copy.cloud->isOrganized());
  const auto image = cylindersOf(sweep, planes, upright());
  const auto voxel = cylindersOf(copy, planes, upright());
  printCylinders("image normals", image);
  printCylinders("voxel normals", voxel);
  ASSERT_GE(image.size(), 3u);
  ASSERT_EQ(image.size(), voxel.size());
  for (const auto& c : image) {
    const Cylinder* twin = nullptr;
    for (const auto& v : voxel)
      if (!twin || (v.axis_point - c.axis_point).head<2>().norm() < (twin->axis_point - c.axis_point).head<2>().norm())
        twin = &v;
    EXPECT_LT((twin->axis_point - c.axis_point).head<2>().norm(), 0.003f) << "cylinder " << c.id;
    EXPECT_NEAR(twin->radius, c.radius, 0.002f) << "cylinder " << c.id;
    EXPECT_NEAR(static_cast<double>(twin->inliers.size()), static_cast<double>(c.inliers.size()),
                0.05 * c.inliers.size())
      << "cylinder " << c.id;
  }
  // Without image normals the organized sweep is searched exactly as its copy.
  CylinderParams p = upright();
  p.image_normals = false;
  const auto off = cylindersOf(sweep, planes, p);
  ASSERT_EQ(off.size(), voxel.size());
  for (std::size_t k = 0; k < off.size(); ++k) {
    EXPECT_EQ(off[k].inliers, voxel[k].inliers);
    EXPECT_EQ(off[k].radius, voxel[k].radius);
  }
}

TEST(CylinderSegmentation, AnImageLayoutThatDoesNotFitThePointsIsRefusedNamingWhy)
{
  const std::vector<Eigen::Vector3f> points(4, Eigen::Vector3f(1.0f, 0.0f, 0.0f));
  const auto refusal = [&](const roomscan::ImageLayout& layout) {
    try {
      roomscan::detectCylinders(points, upright(), Eigen::Vector3f::Zero(), &layout);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal({2, 2, {0, 1, 2, 3}}), "accepted");
  EXPECT_NE(refusal({2, 2, {0, 1, 2}}).find("places 3 points, not 4"), std::string::npos);
  EXPECT_NE(refusal({2, 2, {0, 1, 2, 4}}).find("pixel 4 outside"), std::string::npos);
  EXPECT_NE(refusal({2, 2, {0, 1, 1, 2}}).find("two points at pixel 1"), std::string::npos);
  EXPECT_NE(refusal({0, 2, {0, 1, 2, 3}}).find("0 x 2 pixels"), std::string::npos);
}

TEST(CylinderSegmentation, NoCylinderOnAStepWhoseEndsBendAwayAsAnArc)
{
  // The hall's stage step at 3 cm noise (seed 3): its 2 m front, 0.3 m tall, is a plane too narrow to take its
  // points, and with the stage's edges bending back at both ends a circle of 0.8 m fits them better than two lines.
  // Only the normals tell: they stay fixed along the front instead of turning with the arc.
  const auto scene = roomscan::Scene::load("hall");
  const ShapeSweep sweep = sweepOf(scene, 0.03, 3);
  roomscan::GridPlaneSegmentation<PointScan> seg;
  seg.setInputCloud(sweep.cloud);
  std::vector<roomscan::Plane> planes;
  seg.extract(planes);
  CylinderParams p = upright();
  p.inlier_distance = std::max(p.inlier_distance, 2.5f * seg.getStats().noise_sigma); // as the tool takes it
  const auto falseOnes = [&](const CylinderParams& params) {
    const auto found = cylindersOf(sweep, planes, params);
    printCylinders("hall at 3 cm", found);
    return roomscan::shapes_eval::scoreCylinders(sweep, found).false_positives;
  };
  EXPECT_EQ(falseOnes(p), 0);
  p.min_normal_turn = 0.0f;
  EXPECT_GE(falseOnes(p), 1) << "without the normals' turn the step is taken as a cylinder";
}
