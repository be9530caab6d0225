// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/sim/random_walk.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <set>

using roomscan::DataError;
using roomscan::FreeSpace;
using roomscan::OdometryNoise;
using roomscan::RandomWalkParams;
using roomscan::Scene;
using roomscan::StampedPose;
using roomscan::Trajectory;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d
pose(double x, double y, double z, double yaw_deg)
{
  return Eigen::Translation3d(x, y, z) * Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ());
}

/** The angle of b relative to a, wrapped to (-180, 180] [deg]. */
double
angleDeg(double a_rad, double b_rad)
{
  return std::remainder(b_rad - a_rad, 2 * M_PI) / kDeg;
}

std::string
parseError(const std::string& text)
{
  try {
    roomscan::parseTum(text, "t.tum");
  } catch (const DataError& e) {
    return roomscan::describe(e);
  }
  ADD_FAILURE() << "no DataError for '" << text << "'";
  return "";
}

Scene
boxRoom(double sx, double sy, const std::string& extra = "")
{
  return Scene::fromJson(nlohmann::json::parse(R"({"name": "box", "scanner": {"position": [0, 0, 1.2]},
    "primitives": [{"type": "room", "id": "room", "center": [0, 0, 1.5], "size": [)" +
                                               std::to_string(sx) + ", " + std::to_string(sy) + R"(, 3]})" + extra +
                                               "]}"),
                         "box.json");
}

Eigen::Isometry3d
defaultPose(const Scene& scene)
{
  return Eigen::Translation3d(scene.defaultPosition()) *
         Eigen::AngleAxisd(scene.defaultYaw(), Eigen::Vector3d::UnitZ());
}

/** Oracle of the office's free space, from its JSON and not from FreeSpace: the room [-4, 4] x [-3, 3] less the
  * margin, and the distance to every box (axis-aligned in this scene) and cylinder footprint.
  */
struct OfficeOracle
{
  struct Rect
  {
    Eigen::Vector2d lo, hi;
  };
  std::vector<Rect> boxes;
  std::vector<std::pair<Eigen::Vector2d, double>> circles;

  OfficeOracle()
  {
    const auto j = nlohmann::json::parse(roomscan::readFile(ROOMSCAN_SOURCE_DIR "/data/scenes/office.json"));
    for (const auto& p : j["primitives"]) {
      if (p["type"] == "box") {
        EXPECT_FALSE(p.contains("yaw_deg") || p.contains("rpy_deg")) << "the oracle takes boxes as axis-aligned";
        const Eigen::Vector2d c(p["center"][0].get<double>(), p["center"][1].get<double>());
        const Eigen::Vector2d h(p["size"][0].get<double>() / 2, p["size"][1].get<double>() / 2);
        boxes.push_back({c - h, c + h});
      } else if (p["type"] == "cylinder") {
        circles.push_back(
          {Eigen::Vector2d(p["base"][0].get<double>(), p["base"][1].get<double>()), p["radius"].get<double>()});
      }
    }
  }

  /** Least distance from p to the walls and the furniture [m]. */
  double clearance(const Eigen::Vector2d& p) const
  {
    double d = std::min({4.0 - p.x(), 4.0 + p.x(), 3.0 - p.y(), 3.0 + p.y()});
    for (const auto& b : boxes)
      d = std::min(d, (p - p.cwiseMax(b.lo).cwiseMin(b.hi)).norm());
    for (const auto& [c, r] : circles)
      d = std::min(d, std::max(0.0, (p - c).norm() - r));
    return d;
  }
};

} // namespace

TEST(Tum, RoundTripKeepsStampsAndPoses)
{
  Trajectory t;
  const double stamps[] = {0, 1, 2, 1305031102.175304, -3.5};
  for (int k = 0; k < 5; ++k) {
    StampedPose p;
    p.stamp = stamps[k];
    // Angles up to 4 rad: the last quaternions come out of Eigen with w < 0 and are written with w > 0.
    p.pose = Eigen::Translation3d(0.3 * k - 1, 2.0 / (k + 1), -0.7 * k) *
             Eigen::AngleAxisd(0.9 * k + 0.1, Eigen::Vector3d(1, -2, 0.5 + k).normalized());
    t.push_back(p);
  }
  t[0].pose.setIdentity();
  const std::string text = roomscan::formatTum(t);
  const Trajectory back = roomscan::parseTum(text, "t.tum");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_EQ(back[k].stamp, t[k].stamp) << k;
    EXPECT_EQ(back[k].line, static_cast<int>(k) + 1);
    EXPECT_LT((back[k].pose.matrix() - t[k].pose.matrix()).cwiseAbs().maxCoeff(), 1e-8) << k;
  }
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "0 0.000000000 0.000000000 0.000000000 0.000000000 0.000000000 0.000000000 1.000000000");
  EXPECT_NE(text.find("\n1305031102.175304 "), std::string::npos);
  std::istringstream lines(text);
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) {
    std::istringstream words(line);
    double v[8];
    for (double& x : v)
      words >> x;
    EXPECT_GE(v[7], 0.0) << line;
  }
  EXPECT_EQ(n, 5);
}

TEST(Tum, ReadsCommentsBlankLinesAndTimestamps)
{
  const Trajectory t = roomscan::parseTum("# timestamp tx ty tz qx qy qz qw\n\n"
                                          "1305031102.1753 1 2 3 0 0 0 1  # first\n"
                                          "  1305031102.2 1.5 2 3 0 0 0.7071068 0.7071068\n",
                                          "t.tum");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].line, 3);
  EXPECT_EQ(t[1].line, 4);
  EXPECT_DOUBLE_EQ(t[1].stamp, 1305031102.2);
  EXPECT_TRUE(t[0].pose.isApprox(pose(1, 2, 3, 0)));
  EXPECT_LT((t[1].pose.matrix() - pose(1.5, 2, 3, 90).matrix()).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(Tum, BadLinesNameTheLine)
{
  EXPECT_EQ(parseError("0 0 0 0 0 0 0 1\n\n1 2 3 0 0 0 1\n"),
            "'t.tum' line 3: 7 values, a TUM pose has 8 (index tx ty tz qx qy qz qw)");
  EXPECT_EQ(parseError("# x\n0 0 abc 0 0 0 0 1\n"), "'t.tum' line 2: 'abc' is not a number");
  EXPECT_EQ(parseError("0 0 1.5x 0 0 0 0 1\n"), "'t.tum' line 1: '1.5x' is not a number");
  EXPECT_EQ(parseError("0 0 nan 0 0 0 0 1\n"), "'t.tum' line 1: 'nan' is not a finite number");
  EXPECT_EQ(parseError("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0.5\n"),
            "'t.tum' line 2: the quaternion (qx qy qz qw) = (0 0 0 0.5) has norm 0.5, not 1");
  EXPECT_EQ(parseError("0 0 0 0 0 0 0 1 9\n"),
            "'t.tum' line 1: 9 values, a TUM pose has 8 (index tx ty tz qx qy qz qw)");
  EXPECT_EQ(parseError("# only a comment\n\n"), "'t.tum' holds no pose (TUM lines: index tx ty tz qx qy qz qw)");
  EXPECT_THROW(roomscan::readTum("/nonexistent/poses.tum"), roomscan::IOError);
}

TEST(Trajectory, RelativeToFirstStartsAtIdentity)
{
  Trajectory t(3);
  t[0].pose = pose(1, 2, 0.5, 30);
  t[1].pose = pose(2, 2, 0.5, 60);
  t[2].pose = pose(-1, 0, 0.5, -90);
  const Trajectory r = roomscan::relativeToFirst(t);
  EXPECT_TRUE(r[0].pose.matrix() == Eigen::Matrix4d::Identity());
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(((t[0].pose * r[k].pose).matrix() - t[k].pose.matrix()).cwiseAbs().maxCoeff(), 1e-12) << k;
  // Pose 1 seen from pose 0: 1 m ahead along pose 0's heading of 30 deg, turned by 30 deg.
  EXPECT_NEAR(r[1].pose.translation().x(), std::cos(30 * kDeg), 1e-12);
  EXPECT_NEAR(r[1].pose.translation().y(), -std::sin(30 * kDeg), 1e-12);
  EXPECT_NEAR(roomscan::headingOf(r[1].pose), 30 * kDeg, 1e-12);
}

TEST(FreeSpace, ClearanceIsTheDistanceToTheNearestFootprint)
{
  const Scene scene = boxRoom(8, 6, R"(, {"type": "cylinder", "id": "bin", "base": [2, 1, 0], "radius": 0.25,
    "height": 0.5}, {"type": "box", "id": "crate", "center": [-2, 0, 0.5], "size": [1, 1, 1], "yaw_deg": 45})");
  const FreeSpace space(scene);
  std::string nearest;
  EXPECT_NEAR(space.clearance({0.5, -2}, &nearest), 1.0, 1e-12); // wall y = -3
  EXPECT_EQ(nearest, "room/wall-y");
  EXPECT_NEAR(space.clearance({2, 0}, &nearest), 0.75, 1e-12);
  EXPECT_EQ(nearest, "bin");
  // The crate turned by 45 deg reaches sqrt(0.5) m along x from its centre.
  EXPECT_NEAR(space.clearance({-1, 0}, &nearest), 1 - std::sqrt(0.5), 1e-12);
  EXPECT_EQ(nearest, "crate");
  EXPECT_EQ(space.clearance({-2.1, 0.1}), 0.0);
  EXPECT_TRUE(space.isFree({0, 0, 1.2}, 0.5));
  EXPECT_FALSE(space.isFree({2, 0.3, 1.2}, 0.5));
  EXPECT_FALSE(space.isFree({9, 0, 1.2}, 0.5)) << "outside the room";
  EXPECT_FALSE(space.segmentFree({0, 1, 1.2}, {3.5, 1, 1.2}, 0.5, 0.05)) << "the drive passes over the bin";
  EXPECT_TRUE(space.segmentFree({0, -1, 1.2}, {3.4, -1, 1.2}, 0.5, 0.05));
}

TEST(RandomWalk, KeepsMarginsStepsAndTurns)
{
  const Scene scene = Scene::load("office");
  const OfficeOracle oracle;
  RandomWalkParams params;
  const Eigen::Isometry3d start = defaultPose(scene);
  const Trajectory walk = roomscan::randomWalk(scene, start, 40, 5, params);
  ASSERT_EQ(walk.size(), 40u);
  EXPECT_TRUE(walk[0].pose.matrix() == start.matrix());
  int drive_first = 0, turns_left = 0;
  for (std::size_t k = 0; k < walk.size(); ++k) {
    const Eigen::Isometry3d& p = walk[k].pose;
    EXPECT_EQ(walk[k].stamp, static_cast<double>(k));
    EXPECT_TRUE(roomscan::isUpright(p, 1e-12));
    EXPECT_EQ(p.translation().z(), start.translation().z());
    EXPECT_TRUE(scene.insideRoom(p.translation()));
    EXPECT_GE(oracle.clearance(p.translation().head<2>()), params.margin) << "stop " << k;
    if (k == 0)
      continue;
    const Eigen::Isometry3d& q = walk[k - 1].pose;
    const Eigen::Vector3d drive = p.translation() - q.translation();
    EXPECT_GE(drive.norm(), params.step_min - 1e-12) << k;
    EXPECT_LE(drive.norm(), params.step_max + 1e-12) << k;
    const double turn = angleDeg(roomscan::headingOf(q), roomscan::headingOf(p));
    EXPECT_GE(std::abs(turn), params.turn_min_deg - 1e-9) << k;
    EXPECT_LE(std::abs(turn), params.turn_max_deg + 1e-9) << k;
    turns_left += turn > 0 ? 1 : 0;
    // Drive then turn: along the old heading; turn then drive: along the new one.
    const double along = angleDeg(roomscan::headingOf(q), std::atan2(drive.y(), drive.x()));
    const bool old_heading = std::abs(along) < 1e-9, new_heading = std::abs(along - turn) < 1e-9;
    EXPECT_TRUE(old_heading || new_heading) << k << ": drove at " << along << " deg, turned " << turn;
    drive_first += old_heading ? 1 : 0;
    // The drive keeps the margin too (tested every 5 cm: at most 2.5 cm closer in between).
    for (int i = 1; i < 100; ++i)
      EXPECT_GE(oracle.clearance((q.translation() + drive * (i / 100.0)).head<2>()), params.margin - 0.025) << k;
  }
  // Both orders and both turns occur (in the office the walk mostly circles clockwise around the free middle).
  EXPECT_GT(drive_first, 5);
  EXPECT_LT(drive_first, 34);
  EXPECT_GT(turns_left, 0);
  EXPECT_LT(turns_left, 39);
}

TEST(RandomWalk, SameSeedSameWalkOtherSeedOtherWalk)
{
  const Scene scene = Scene::load("hall");
  const Trajectory a = roomscan::randomWalk(scene, defaultPose(scene), 20, 11);
  const Trajectory b = roomscan::randomWalk(scene, defaultPose(scene), 20, 11);
  const Trajectory c = roomscan::randomWalk(scene, defaultPose(scene), 20, 12);
  ASSERT_EQ(a.size(), 20u);
  ASSERT_EQ(c.size(), 20u);
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_TRUE(a[k].pose.matrix() == b[k].pose.matrix()) << k;
  EXPECT_FALSE(a[1].pose.matrix() == c[1].pose.matrix());
  EXPECT_FALSE(a[19].pose.matrix() == c[19].pose.matrix());
}

TEST(RandomWalk, RefusesWhatCannotBeWalked)
{
  // A 1.4 m room: every point 0.5 m from its walls lies within 0.29 m of the centre, no step of 0.4 m fits.
  const Scene tiny = boxRoom(1.4, 1.4);
  EXPECT_EQ(roomscan::randomWalk(tiny, defaultPose(tiny), 1, 1).size(), 1u);
  try {
    roomscan::randomWalk(tiny, defaultPose(tiny), 2, 1);
    ADD_FAILURE() << "no DataError";
  } catch (const DataError& e) {
    EXPECT_NE(roomscan::describe(e).find("no walk of 2 stops fits"), std::string::npos) << roomscan::describe(e);
  }
  const Scene narrow = boxRoom(0.8, 4);
  try {
    roomscan::randomWalk(narrow, defaultPose(narrow), 2, 1);
    ADD_FAILURE() << "no DataError";
  } catch (const DataError& e) {
    EXPECT_NE(roomscan::describe(e).find("is 0.4 m from 'room/wall"), std::string::npos) << roomscan::describe(e);
    EXPECT_NE(roomscan::describe(e).find("closer than the margin 0.5 m"), std::string::npos);
  }
  EXPECT_THROW(roomscan::randomWalk(tiny, pose(5, 0, 1.2, 0), 2, 1), DataError) << "outside the room";
  EXPECT_THROW(roomscan::randomWalk(tiny, defaultPose(tiny), 0, 1), std::invalid_argument);
  const Eigen::Isometry3d tilted = defaultPose(tiny) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY());
  EXPECT_THROW(roomscan::randomWalk(tiny, tilted, 2, 1), std::invalid_argument);
  RandomWalkParams bad;
  bad.step_max = 0.3;
  try {
    bad.validate();
    ADD_FAILURE() << "no invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::RandomWalkParams::step_max = 0.3"), std::string::npos);
  }
  bad = RandomWalkParams();
  bad.spacing = 0.6;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Odometry, ZeroNoiseIsTheTruth)
{
  const Scene scene = Scene::load("office");
  const Trajectory walk = roomscan::randomWalk(scene, defaultPose(scene), 25, 3);
  OdometryNoise none;
  none.translation_fraction = 0.0;
  none.yaw_sigma_deg = 0.0;
  const Trajectory odometry = roomscan::simulateOdometry(walk, none, 9);
  const Trajectory truth = roomscan::relativeToFirst(walk);
  ASSERT_EQ(odometry.size(), truth.size());
  EXPECT_TRUE(odometry[0].pose.matrix() == Eigen::Matrix4d::Identity());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    EXPECT_EQ(odometry[k].stamp, truth[k].stamp);
    EXPECT_LT((odometry[k].pose.matrix() - truth[k].pose.matrix()).cwiseAbs().maxCoeff(), 1e-12) << k;
  }
}

TEST(Odometry, DriftHasTheAskedSigmas)
{
  // 4000 steps of 0.5 to 1 m with turns, as a walk makes them (the free space plays no part in the drift).
  Trajectory truth(4001);
  for (std::size_t k = 1; k < truth.size(); ++k)
    truth[k].pose = truth[k - 1].pose * pose(0.5 + 0.5 * std::abs(std::sin(k * 0.37)), 0, 0, 20 * std::sin(k * 1.3));
  const OdometryNoise noise; // 3 % of the step, 1 deg
  const Trajectory odometry = roomscan::simulateOdometry(truth, noise, 21);
  double sx = 0, sy = 0, sxx = 0, syy = 0, sa = 0, saa = 0;
  const double n = static_cast<double>(truth.size() - 1);
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const Eigen::Isometry3d real = truth[k - 1].pose.inverse() * truth[k].pose;
    const Eigen::Isometry3d seen = odometry[k - 1].pose.inverse() * odometry[k].pose;
    const Eigen::Vector3d e = (seen.translation() - real.translation()) / real.translation().norm();
    const double a = angleDeg(roomscan::headingOf(real), roomscan::headingOf(seen));
    EXPECT_NEAR(seen.translation().z(), 0.0, 1e-9);
    EXPECT_TRUE(roomscan::isUpright(seen, 1e-9));
    sx += e.x(), sy += e.y(), sxx += e.x() * e.x(), syy += e.y() * e.y(), sa += a, saa += a * a;
  }
  // Means within 4 standard errors of 0, sigmas within 5 % (4.5 standard errors of a sigma over 4000 draws).
  EXPECT_NEAR(sx / n, 0.0, 4 * 0.03 / std::sqrt(n));
  EXPECT_NEAR(sy / n, 0.0, 4 * 0.03 / std::sqrt(n));
  EXPECT_NEAR(sa / n, 0.0, 4 * 1.0 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sxx / n), 0.03, 0.0015);
  EXPECT_NEAR(std::sqrt(syy / n), 0.03, 0.0015);
  EXPECT_NEAR(std::sqrt(saa / n), 1.0, 0.05);
  // The same seed drifts the same way, another seed another way.
  const Trajectory again = roomscan::simulateOdometry(truth, noise, 21);
  const Trajectory other = roomscan::simulateOdometry(truth, noise, 22);
  EXPECT_TRUE(again.back().pose.matrix() == odometry.back().pose.matrix());
  EXPECT_GT((other.back().pose.translation() - odometry.back().pose.translation()).norm(), 1e-3);
  OdometryNoise bad;
  bad.yaw_sigma_deg = -1;
  EXPECT_THROW(roomscan::simulateOdometry(truth, bad, 1), std::invalid_argument);
}

TEST(Trajectory, SweepSeedsDifferPerSweepAndRepeat)
{
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 10; ++seed)
    for (std::uint64_t k = 0; k < 100; ++k)
      seen.insert(roomscan::sweepSeed(seed, k));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(roomscan::sweepSeed(7, 3), roomscan::sweepSeed(7, 3));
}

TEST(Trajectory, GroundTruthPlanesAgreeThroughTheRelativePoses)
{
  // Three stops of a walk in the office, noise-free sweeps: every face seen from two stops has, moved by the
  // relative pose (poses_gt), the plane it has in sweep 0; and its points land on that plane.
  const Scene scene = Scene::load("office");
  const Trajectory walk = roomscan::randomWalk(scene, defaultPose(scene), 3, 4);
  const Trajectory truth = roomscan::relativeToFirst(walk);
  std::vector<std::map<int, roomscan::GroundTruthPlane>> planes(walk.size());
  std::vector<roomscan::SimulatedSweep> sweeps;
  for (std::size_t k = 0; k < walk.size(); ++k) {
    roomscan::VirtualTiltScanner::Params p;
    p.noise_sigma = 0.0;
    p.placeAt(walk[k].pose);
    const roomscan::VirtualTiltScanner sim(scene, p);
    sweeps.push_back(std::move(sim.simulate(1).front()));
    std::vector<int> labels;
    std::vector<roomscan::GroundTruthPlane> list;
    sim.groundTruth(sweeps.back(), labels, list);
    for (const auto& g : list)
      planes[k][g.id] = g;
  }
  int compared = 0;
  for (std::size_t k = 1; k < walk.size(); ++k) {
    const Eigen::Isometry3f T = truth[k].pose.cast<float>(); // sweep k's frame -> sweep 0's frame
    for (const auto& [id, g] : planes[k]) {
      const auto it = planes[0].find(id);
      if (it == planes[0].end())
        continue;
      Eigen::Vector3f n = T.linear() * g.normal;
      float d = g.d + n.dot(T.translation());
      if (n.dot(it->second.normal) < 0) { // both face their own sensor: a plane between the two flips
        n = -n;
        d = -d;
      }
      EXPECT_LT((n - it->second.normal).norm(), 1e-4) << g.name << " in sweep " << k;
      EXPECT_NEAR(d, it->second.d, 1e-4) << g.name << " in sweep " << k;
      ++compared;
    }
    // Points of sweep k moved into sweep 0 lie on their face's plane there (up to the 1 cm range quantization).
    const auto& s = sweeps[k];
    int on_plane = 0;
    for (std::size_t i = 0; i < s.cloud.size(); i += 7) {
      const auto it = planes[0].find(s.faces[i]);
      if (s.faces[i] < 0 || it == planes[0].end())
        continue;
      const Eigen::Vector3f x = T * s.cloud[i].getVector3fMap();
      EXPECT_LT(std::abs(it->second.normal.dot(x) - it->second.d), 0.0051f) << it->second.name;
      ++on_plane;
    }
    EXPECT_GT(on_plane, 5000);
  }
  EXPECT_GE(compared, 20);
}
