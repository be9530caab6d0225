// SPDX-License-Identifier: BSD-3-Clause
// The planes document: each field under its key, the up fields by where up came from, the shapes' arrays.
#include <roomscan/cloud_io.h>
#include <roomscan/segmentation/grid_plane_params.h>
#include <roomscan/segmentation/planes_document.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace {

/** Stats whose every field holds a different value, so that a field written under another's key shows. */
roomscan::GridPlaneStats
distinctStats()
{
  roomscan::GridPlaneStats s;
  s.points = 1;
  s.out_of_range_points = 2;
  s.cells = 3;
  s.planar_cells = 4;
  s.regions = 5;
  s.visibility_merges = 6;
  s.kept_apart = 7;
  s.weak_regions = 8;
  s.noise_sigma = 0.5f;
  s.inlier_distance = 0.25f;
  s.merge_distance = 0.125f;
  s.merge_angle_deg = 4.5f;
  return s;
}

} // namespace

TEST(PlanesDocument, WritesEachFieldUnderItsKey)
{
  roomscan::GridPlaneTiming t;
  t.grid = 1;
  t.ransac = 2;
  t.grow = 3;
  t.refine = 4;
  t.merge = 5;
  t.planes = 6;
  t.total = 21;
  roomscan::GridPlaneParams params;
  params.cell_size = 0.5f;
  roomscan::Plane plane;
  plane.id = 0;
  plane.normal = Eigen::Vector3f::UnitZ();
  plane.d = -1.25f;
  const nlohmann::json doc = roomscan::planesDocument("scan.pcd", 42, params, t, distinctStats(), {plane});
  EXPECT_EQ(doc["input"], "scan.pcd");
  EXPECT_EQ(doc["points"], 42);
  EXPECT_EQ(doc["parameters"], roomscan::toJson(params));
  const nlohmann::json timing = {{"grid", 1.0},  {"ransac", 2.0}, {"grow", 3.0},  {"refine", 4.0},
                                 {"merge", 5.0}, {"planes", 6.0}, {"total", 21.0}};
  EXPECT_EQ(doc["timing_ms"], timing);
  const nlohmann::json stats = {{"finite_points", 1},
                                {"out_of_range_points", 2},
                                {"cells", 3},
                                {"planar_cells", 4},
                                {"regions", 5},
                                {"visibility_merges", 6},
                                {"kept_apart", 7},
                                {"weak_regions", 8},
                                {"noise_sigma", 0.5},
                                {"inlier_distance_used", 0.25},
                                {"merge_distance_used", 0.125},
                                {"merge_angle_deg_used", 4.5}};
  EXPECT_EQ(doc["stats"], stats);
  ASSERT_EQ(doc["planes"].size(), 1u);
  EXPECT_EQ(doc["planes"][0], roomscan::toJson(plane));
  // Without planes (a summary), the list is there and empty.
  EXPECT_TRUE(roomscan::planesDocument("", 0, params, t, distinctStats(), {})["planes"].empty());
}

TEST(PlanesDocument, UpFieldsSayHowSureThePlanesWere)
{
  roomscan::PlaneClassifier::Info info;
  info.up = Eigen::Vector3f(0.0f, 0.0f, 1.0f);
  nlohmann::json given;
  roomscan::addUpFields("given", info, given);
  EXPECT_EQ(given["up"], nlohmann::json({0.0, 0.0, 1.0}));
  EXPECT_EQ(given["up_source"], "given");
  EXPECT_EQ(given["up_estimated"], false);
  EXPECT_FALSE(given.contains("up_confidence"));

  info.up_estimated = true;
  info.up_estimate.axis_known = true;
  info.up_estimate.sign_known = true;
  info.up_estimate.confidence = 0.75f;
  nlohmann::json sure;
  roomscan::addUpFields("planes", info, sure);
  EXPECT_EQ(sure["up_source"], "planes");
  EXPECT_EQ(sure["up_confidence"], 0.75);
  EXPECT_EQ(sure["up_axis_known"], true);
  EXPECT_EQ(sure["up_sign_known"], true);
  EXPECT_FALSE(sure.contains("up_reason"));

  info.up_estimate.sign_known = false;
  info.up_estimate.reason = "no floor";
  nlohmann::json unsure;
  roomscan::addUpFields("planes", info, unsure);
  EXPECT_EQ(unsure["up_source"], "planes");
  EXPECT_EQ(unsure["up_reason"], "no floor");

  info.up_estimate.axis_known = false;
  nlohmann::json none;
  roomscan::addUpFields("planes", info, none);
  EXPECT_EQ(none["up_source"], "none"); // the planes found no axis: nothing decided up
  EXPECT_EQ(none["up_axis_known"], false);
}

TEST(PlanesDocument, ShapesArraysHoldEveryField)
{
  roomscan::Cylinder c;
  c.id = 3;
  c.axis_point = Eigen::Vector3f(1.0f, 2.0f, 0.0f);
  c.radius = 0.25f;
  c.extent = Eigen::Vector2f(0.0f, 0.75f);
  c.inliers = {4, 5, 6};
  c.rms = 0.0625f;
  c.arc_deg = 180.0f;
  const nlohmann::json cylinders = roomscan::cylindersToJson({c});
  ASSERT_EQ(cylinders.size(), 1u);
  EXPECT_EQ(cylinders[0]["id"], 3);
  EXPECT_EQ(cylinders[0]["axis_point"], nlohmann::json({1.0, 2.0, 0.0}));
  EXPECT_EQ(cylinders[0]["axis"], nlohmann::json({0.0, 0.0, 1.0}));
  EXPECT_EQ(cylinders[0]["radius"], 0.25);
  EXPECT_EQ(cylinders[0]["extent"], nlohmann::json({0.0, 0.75}));
  EXPECT_EQ(cylinders[0]["points"], 3);
  EXPECT_EQ(cylinders[0]["rms"], 0.0625);
  EXPECT_EQ(cylinders[0]["arc_deg"], 180.0);

  roomscan::Cuboid b;
  b.id = 1;
  b.center = Eigen::Vector3f(0.5f, 0.5f, 0.25f);
  b.size = Eigen::Vector3f(1.0f, 1.0f, 0.5f);
  b.axes << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  b.planes = {7, 9};
  b.label = roomscan::PlaneClass::table;
  const nlohmann::json cuboids = roomscan::cuboidsToJson({b});
  ASSERT_EQ(cuboids.size(), 1u);
  EXPECT_EQ(cuboids[0]["center"], nlohmann::json({0.5, 0.5, 0.25}));
  EXPECT_EQ(cuboids[0]["size"], nlohmann::json({1.0, 1.0, 0.5}));
  EXPECT_EQ(cuboids[0]["axes"], nlohmann::json({{0.0, 1.0, 0.0}, {-1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}}));
  EXPECT_EQ(cuboids[0]["planes"], nlohmann::json({7, 9}));
  EXPECT_EQ(cuboids[0]["class"], "table");
  EXPECT_TRUE(roomscan::cylindersToJson({}).is_array());
}
