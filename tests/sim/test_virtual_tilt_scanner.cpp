// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/exceptions.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

using roomscan::ScannerModel;
using roomscan::Scene;
using roomscan::VirtualTiltScanner;

namespace {

constexpr double kDeg = M_PI / 180.0;

/** An empty box room [-4, 4] x [-3, 3] x [0, 3] with the scanner at (0.5, -0.5, 1.2). */
nlohmann::json
boxRoomJson()
{
  return nlohmann::json::parse(R"({
    "name": "box",
    "scanner": {"position": [0.5, -0.5, 1.2], "yaw_deg": 0},
    "primitives": [{"type": "room", "id": "room", "center": [0, 0, 1.5], "size": [8, 6, 3]}]})");
}

/** Distance from p along unit d to the inside of the box room. */
double
roomDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& d)
{
  double t = 1e9;
  const Eigen::Vector3d lo(-4, -3, 0), hi(4, 3, 3);
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-12)
      t = std::min(t, (hi[k] - p[k]) / d[k]);
    if (d[k] < -1e-12)
      t = std::min(t, (lo[k] - p[k]) / d[k]);
  }
  return t;
}

std::string
expectDataError(const nlohmann::json& j)
{
  try {
    Scene::fromJson(j, "bad.json");
  } catch (const roomscan::DataError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no DataError for " << j.dump();
  return "";
}

} // namespace

TEST(ScannerModel, BeamTimingFollowsTiltUnitSpec)
{
  const ScannerModel m = ScannerModel::lms200();
  const double T = 0.01332;
  EXPECT_EQ(m.beams(), 361);
  EXPECT_DOUBLE_EQ(m.measurementDuration(), 2 * T);
  EXPECT_DOUBLE_EQ(m.beamTime(0), 0.0);                     // 0 deg, first rotation
  EXPECT_DOUBLE_EQ(m.beamTime(180), 90.0 / 360.0 * T);      // 90 deg, whole degree: first rotation
  EXPECT_DOUBLE_EQ(m.beamTime(1), T + 0.5 / 360.0 * T);     // 0.5 deg: second rotation
  EXPECT_DOUBLE_EQ(m.beamTime(359), T + 179.5 / 360.0 * T); // 179.5 deg
  EXPECT_DOUBLE_EQ(m.beamTime(360), 180.0 / 360.0 * T);     // 180 deg
  const ScannerModel one = ScannerModel::lms200Variant(100, 1.0);
  EXPECT_EQ(one.beams(), 101);
  EXPECT_DOUBLE_EQ(one.beamAngleDeg(0), 40.0);
  EXPECT_DOUBLE_EQ(one.measurementDuration(), T);
  EXPECT_EQ(ScannerModel::lms200Variant(100, 0.5).beams(), 201);
  EXPECT_EQ(ScannerModel::urg04lx().beams(), 683);
  EXPECT_EQ(ScannerModel::s300().beams(), 541);
  EXPECT_THROW(ScannerModel::preset("lms999"), std::invalid_argument);
  EXPECT_THROW(ScannerModel::lms200Variant(90, 0.5), std::invalid_argument);
}

TEST(VirtualTiltScanner, NoiseFreeRangesMatchTheAnalyticRoomAndTiltIsInterpolated)
{
  const Scene scene = Scene::fromJson(boxRoomJson(), "box");
  for (double mirror_offset : {0.0, 0.08}) {
    VirtualTiltScanner::Params p;
    p.noise_sigma = 0.0;
    p.mirror_offset = mirror_offset;
    const VirtualTiltScanner sim(scene, p);
    const auto sweeps = sim.simulate(2);
    ASSERT_EQ(sweeps.size(), 2u);
    const auto& s = sweeps[1];
    ASSERT_EQ(s.cloud.width, 361u);
    ASSERT_EQ(s.cloud.height, 296u); // 888 ticks (-39.96..39.96 deg) at 3 ticks per measurement
    const double dur = p.scanner.measurementDuration();
    std::size_t valid = 0;
    for (std::uint32_t r = 0; r < s.cloud.height; ++r) {
      const std::int64_t m = s.telegram[r];
      const double th0 = sim.ticksAtMeasurement(m) * 0.09 * kDeg, th1 = sim.ticksAtMeasurement(m + 1) * 0.09 * kDeg;
      for (std::uint32_t c = 0; c < s.cloud.width; ++c) {
        const auto& pt = s.cloud.at(c, r);
        const double theta = th0 + (th1 - th0) * p.scanner.beamTime(c) / dur;
        ASSERT_NEAR(pt.tilt, theta, 1e-6);
        ASSERT_EQ(pt.beam, c);
        ASSERT_EQ(pt.line, r);
        if (!std::isfinite(pt.x))
          continue;
        ++valid;
        // Mirror centre and beam direction in the scene, per TILT_UNIT.md.
        const double a = c * 0.5 * kDeg;
        const Eigen::Vector3d d(std::sin(a) * std::cos(theta), -std::cos(a), std::sin(a) * std::sin(theta));
        const Eigen::Vector3d mirror(-mirror_offset * std::sin(theta), 0.0, mirror_offset * std::cos(theta));
        const Eigen::Vector3d origin = Eigen::Vector3d(0.5, -0.5, 1.2) + mirror;
        ASSERT_NEAR(pt.range, roomDistance(origin, d), 5e-4 + 1e-6); // quantized to mm
        const Eigen::Vector3d q = pt.getVector3fMap().cast<double>() - mirror;
        ASSERT_NEAR(q.norm(), pt.range, 1e-4);
      }
    }
    EXPECT_EQ(valid, s.cloud.size()); // every beam hits the closed room within 8 m
    // The two sweeps run in opposite directions.
    EXPECT_GT(sweeps[0].cloud.at(180, 10).tilt, sweeps[0].cloud.at(180, 0).tilt);
    EXPECT_LT(sweeps[1].cloud.at(180, 10).tilt, sweeps[1].cloud.at(180, 0).tilt);
  }
}

TEST(VirtualTiltScanner, RangeNoiseHasTheRequestedMeanAndSigma)
{
  const Scene scene = Scene::fromJson(boxRoomJson(), "box");
  VirtualTiltScanner::Params p;
  p.noise_sigma = 0.0;
  const auto clean = VirtualTiltScanner(scene, p).simulate(1)[0];
  p.noise_sigma = 0.02;
  p.seed = 42;
  const auto noisy = VirtualTiltScanner(scene, p).simulate(1)[0];
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < clean.cloud.size(); ++i) {
    const double e = noisy.cloud[i].range - clean.cloud[i].range;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 0.05 * p.noise_sigma);
  EXPECT_NEAR(sigma, p.noise_sigma, 0.05 * p.noise_sigma);
}

TEST(VirtualTiltScanner, SameSeedSameOutputAtAnyThreadCount)
{
  const Scene scene = Scene::load("office");
  VirtualTiltScanner::Params p;
  p.seed = 9;
  p.threads = 1;
  const auto a = VirtualTiltScanner(scene, p).simulate(1)[0];
  p.threads = 2;
  const auto b = VirtualTiltScanner(scene, p).simulate(1)[0];
  p.seed = 10;
  const auto c = VirtualTiltScanner(scene, p).simulate(1)[0];
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    const bool both_nan = std::isnan(a.cloud[i].range) && std::isnan(b.cloud[i].range);
    ASSERT_TRUE(both_nan || a.cloud[i].range == b.cloud[i].range) << i;
    ASSERT_EQ(a.faces[i], b.faces[i]);
    differ += (std::isfinite(a.cloud[i].range) && a.cloud[i].range != c.cloud[i].range) ? 1 : 0;
  }
  EXPECT_GT(differ, a.cloud.size() / 2);
}

TEST(VirtualTiltScanner, DefaultOfficeSweepLooksLikeThePapers)
{
  const Scene scene = Scene::load("office");
  const VirtualTiltScanner sim(scene, VirtualTiltScanner::Params{});
  const auto s = sim.simulate(1)[0];
  // The count is exact, not a range: the office is a closed room (the holes for its door and window are closed by
  // the door leaf and the window pane 10 and 15 cm behind them) whose farthest corner is 6.7 m from the scanner,
  // within the LMS's 8.183 m, so every beam of every measurement hits a surface and gives a point, with noise or
  // without: 361 beams x 296 measurements (888 ticks of tilt at 3 per measurement) = 106,856. Losing one beam in
  // every measurement (296 points) would pass the range 90,000-107,000 this used to check.
  ASSERT_EQ(s.cloud.width, 361u);
  ASSERT_EQ(s.cloud.height, 296u);
  std::size_t valid = 0;
  for (const auto& p : s.cloud)
    valid += std::isfinite(p.x) ? 1 : 0;
  EXPECT_EQ(valid, 106856u);
  std::vector<int> labels;
  std::vector<roomscan::GroundTruthPlane> planes;
  sim.groundTruth(s, labels, planes);
  ASSERT_EQ(labels.size(), s.cloud.size());
  std::map<roomscan::PlaneClass, int> significant;
  for (const auto& g : planes) {
    if (!g.significant)
      continue;
    ++significant[g.label];
    EXPECT_NEAR(g.normal.norm(), 1.0f, 1e-5f);
    EXPECT_GT(-g.d, 0.0f) << "normal must face the sensor: " << g.name; // <n, 0> - d > 0
  }
  EXPECT_EQ(significant[roomscan::PlaneClass::floor], 1);
  EXPECT_EQ(significant[roomscan::PlaneClass::ceiling], 1);
  EXPECT_GE(significant[roomscan::PlaneClass::wall], 3);
  EXPECT_GE(significant[roomscan::PlaneClass::table], 3);
  EXPECT_GE(significant[roomscan::PlaneClass::cupboard], 2);
  EXPECT_EQ(significant[roomscan::PlaneClass::door], 1);
  EXPECT_EQ(significant[roomscan::PlaneClass::window], 1);
  // Points labelled with a plane lie on it (noise 1 cm: within 5 sigma).
  std::map<int, roomscan::GroundTruthPlane> by_id;
  for (const auto& g : planes)
    by_id[g.id] = g;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 0) {
      const auto& g = by_id.at(labels[i]);
      ASSERT_LT(std::abs(g.normal.dot(s.cloud[i].getVector3fMap()) - g.d), 0.06f) << g.name;
    }
}

TEST(VirtualTiltScanner, TransformedSweepKeepsGroundTruthConsistent)
{
  const Scene scene = Scene::load("office");
  const VirtualTiltScanner sim(scene, VirtualTiltScanner::Params{});
  auto s = sim.simulate(1)[0];
  std::vector<int> labels, labels2;
  std::vector<roomscan::GroundTruthPlane> planes, planes2;
  sim.groundTruth(s, labels, planes);
  const Eigen::Isometry3f T =
    Eigen::Translation3f(3.0f, -2.0f, 1.0f) * Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized());
  roomscan::transformSweep(T, s, planes);
  sim.groundTruth(s, labels2, planes2); // recomputed in the new frame from the sensor pose
  ASSERT_EQ(planes.size(), planes2.size());
  for (std::size_t k = 0; k < planes.size(); ++k) {
    EXPECT_TRUE(planes[k].normal.isApprox(planes2[k].normal, 1e-4f)) << planes[k].name;
    EXPECT_NEAR(planes[k].d, planes2[k].d, 1e-3f);
  }
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 0) {
      const auto it = std::find_if(planes.begin(), planes.end(), [&](const auto& g) { return g.id == labels[i]; });
      ASSERT_LT(std::abs(it->normal.dot(s.cloud[i].getVector3fMap()) - it->d), 0.06f);
    }
}

TEST(VirtualTiltScanner, LoadsTriangleMeshes)
{
  const std::string obj = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/quad.obj";
  std::ofstream(obj) << "v 0 -1 0\nv 0 1 0\nv 0 1 2\nv 0 -1 2\nf 1 2 3\nf 1 3 4\n";
  auto j = boxRoomJson();
  j["primitives"].push_back({{"type", "mesh"}, {"id", "panel"}, {"file", "quad.obj"}, {"position", {2.5, -0.5, 0.2}}});
  const Scene scene = Scene::fromJson(j, "mesh.json", ROOMSCAN_TEST_OUTPUT_DIR);
  const auto hit = scene.caster().cast(Eigen::Vector3d(0.5, -0.5, 1.2), Eigen::Vector3d::UnitX());
  ASSERT_GE(hit.face, 0);
  EXPECT_EQ(scene.faces()[hit.face].name, "panel");
  EXPECT_FALSE(scene.faces()[hit.face].planar);
  EXPECT_NEAR(hit.t, 2.0, 1e-9);
}

TEST(Scene, BadScenesGiveOneClearError)
{
  EXPECT_NE(expectDataError(nlohmann::json::array()).find("top level"), std::string::npos);
  EXPECT_NE(expectDataError({{"primitives", nlohmann::json::array()}}).find("primitives"), std::string::npos);
  auto j = boxRoomJson();
  j["primitives"].push_back({{"type", "sphere"}, {"id", "ball"}});
  std::string m = expectDataError(j);
  EXPECT_NE(m.find("bad.json"), std::string::npos);
  EXPECT_NE(m.find("'ball'"), std::string::npos);
  EXPECT_NE(m.find("unknown primitive type 'sphere'"), std::string::npos);
  j = boxRoomJson();
  j["primitives"].push_back({{"type", "box"}, {"id", "desk"}, {"center", {0, 0, 0}}, {"size", {1, -1, 1}}});
  m = expectDataError(j);
  EXPECT_NE(m.find("'desk'"), std::string::npos);
  EXPECT_NE(m.find("'size' must be 3 positive numbers"), std::string::npos);
  j = boxRoomJson();
  j["primitives"].push_back({{"type", "cylinder"}, {"id", "bin"}, {"base", {0, 0, 0}}, {"height", 1}});
  EXPECT_NE(expectDataError(j).find("missing 'radius'"), std::string::npos);
  j = boxRoomJson();
  j["primitives"].push_back({{"type", "mesh"}, {"id", "chair"}, {"file", "/nonexistent/chair.ply"}});
  EXPECT_NE(expectDataError(j).find("does not exist"), std::string::npos);
  const std::string junk = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/junk.ply";
  std::ofstream(junk) << "this is not a mesh\n";
  j = boxRoomJson();
  j["primitives"].push_back({{"type", "mesh"}, {"id", "chair"}, {"file", junk}});
  EXPECT_NE(expectDataError(j).find("does not load"), std::string::npos);
  j = boxRoomJson();
  j["primitives"][0]["class"] = "sofa";
  j["primitives"].push_back(
    {{"type", "box"}, {"id", "b"}, {"center", {0, 0, 0}}, {"size", {1, 1, 1}}, {"class", "sofa"}});
  EXPECT_NE(expectDataError(j).find("unknown class 'sofa'"), std::string::npos);
  j = boxRoomJson();
  j["scanner"]["position"] = {10, 0, 1};
  EXPECT_NE(expectDataError(j).find("outside every room"), std::string::npos);
  const std::string notjson = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/notjson.json";
  std::ofstream(notjson) << "{ nope";
  EXPECT_THROW(Scene::load(notjson), roomscan::DataError);
  EXPECT_THROW(Scene::load("no_such_scene"), roomscan::IOError);
}

TEST(VirtualTiltScanner, AbsurdParametersAreRefused)
{
  const Scene scene = Scene::fromJson(boxRoomJson(), "box");
  auto expectInvalid = [&](auto mutate, const char* field) {
    VirtualTiltScanner::Params p;
    mutate(p);
    try {
      VirtualTiltScanner sim(scene, p);
      ADD_FAILURE() << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectInvalid([](auto& p) { p.tilt_max_deg = 50; }, "tilt_max_deg");
  expectInvalid([](auto& p) { p.tilt_min_deg = -46; }, "tilt_min_deg");
  expectInvalid([](auto& p) { p.tilt_speed_deg_s = 0; }, "tilt_speed_deg_s");
  expectInvalid([](auto& p) { p.noise_sigma = -0.01; }, "noise_sigma");
  expectInvalid([](auto& p) { p.tilt_speed_deg_s = std::nan(""); }, "tilt_speed_deg_s");
  VirtualTiltScanner::Params p;
  p.position = {20, 0, 1};
  EXPECT_THROW(VirtualTiltScanner(scene, p), roomscan::DataError);
}

TEST(VirtualTiltScanner, OtherScannersOnTheTiltUnit)
{
  const Scene scene = Scene::load("corridor");
  for (const char* name : {"urg04lx", "s300"}) {
    VirtualTiltScanner::Params p;
    p.scanner = ScannerModel::preset(name);
    const auto s = VirtualTiltScanner(scene, p).simulate(1)[0];
    EXPECT_EQ(static_cast<int>(s.cloud.width), p.scanner.beams());
    std::size_t valid = 0;
    for (const auto& pt : s.cloud)
      if (std::isfinite(pt.range)) {
        ++valid;
        ASSERT_LE(pt.range, p.scanner.max_range);
      }
    EXPECT_GT(valid, s.cloud.size() / 3) << name;
  }
}
