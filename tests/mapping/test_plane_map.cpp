// SPDX-License-Identifier: BSD-3-Clause
// Known answer: a seeded random walk through the office (the simulator's truth gives every pose and, per point, the
// scene face), mapped with and without odometry; two desks at one height kept apart; a wall seen in pieces fused; a
// sweep of another place skipped with the map unchanged; save / load round trip.
#include "../../mapping/src/plane_map/optimization.h" // the private stage, tested alone

#include <roomscan/mapping/plane_map.h>
#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/sim/random_walk.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <pcl/common/io.h>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

namespace {

constexpr double kDeg = M_PI / 180.0;
// Walk 6 of the office: 8 stops, each seeing at least three plane directions; from stop 2 on the floor between the
// two desks by the wall is hidden, so one extracted plane spans both (the split keeps them apart).
constexpr std::uint64_t kWalkSeed = 6;

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/** A simulated walk: the sweeps (sensor frame), per point the scene face (-1 none), the true poses in the frame of
  * sweep 0 and a drifting odometry. */
struct Walk
{
  std::vector<Cloud> clouds;
  std::vector<std::vector<int>> faces;
  roomscan::Trajectory truth, odometry;
  std::map<int, std::string> names;                               ///< scene face names by id
  Eigen::Isometry3d first_sensor = Eigen::Isometry3d::Identity(); ///< sweep 0's sensor in the scene frame
};

Walk
simulateWalk(const std::string& scene_name, int stops, double noise, std::uint64_t seed)
{
  const roomscan::Scene scene = roomscan::Scene::load(scene_name);
  const Eigen::Isometry3d start =
    Eigen::Translation3d(scene.defaultPosition()) * Eigen::AngleAxisd(scene.defaultYaw(), Eigen::Vector3d::UnitZ());
  const roomscan::Trajectory walk = roomscan::randomWalk(scene, start, stops, seed);
  roomscan::Trajectory poses = walk;
  Walk out;
  for (std::size_t k = 0; k < walk.size(); ++k) {
    roomscan::VirtualTiltScanner::Params p;
    p.placeAt(walk[k].pose);
    p.noise_sigma = noise;
    p.seed = roomscan::sweepSeed(seed, k);
    const roomscan::VirtualTiltScanner sim(scene, p);
    const roomscan::SimulatedSweep sweep = sim.simulate(1)[0];
    std::vector<int> labels;
    std::vector<roomscan::GroundTruthPlane> planes;
    sim.groundTruth(sweep, labels, planes);
    for (const auto& g : planes)
      out.names[g.id] = g.name;
    Cloud xyz;
    pcl::copyPointCloud(sweep.cloud, xyz);
    out.clouds.push_back(xyz);
    out.faces.push_back(labels);
    poses[k].pose = p.standingPose();
  }
  out.first_sensor = poses[0].pose;
  out.truth = roomscan::relativeToFirst(poses);
  out.odometry = roomscan::simulateOdometry(poses, roomscan::OdometryNoise(), 5);
  return out;
}

/** Maps every sweep of walk (with the odometry guess when asked); the per-sweep labels resolved at the end. */
std::vector<std::vector<int>>
mapWalk(roomscan::PlaneMap& map, const Walk& walk, bool odometry, std::vector<roomscan::PlaneMapSweepResult>* results)
{
  std::vector<std::vector<int>> labels;
  std::optional<Eigen::Isometry3d> last_pose;
  std::size_t last = 0;
  for (std::size_t k = 0; k < walk.clouds.size(); ++k) {
    std::optional<Eigen::Isometry3d> guess;
    if (odometry && last_pose)
      guess = *last_pose * walk.odometry[last].pose.inverse() * walk.odometry[k].pose;
    auto r = map.addSweep(walk.clouds[k], guess);
    if (r.converged) {
      last_pose = r.pose;
      last = k;
    }
    labels.push_back(r.labels);
    if (results)
      results->push_back(r);
  }
  for (auto& l : labels)
    for (int& id : l)
      id = map.resolve(id);
  return labels;
}

double
rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b)
{
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

/** Per scene face with at least min_points points in a sweep: the map id most of them carry, per sweep. */
std::map<int, std::map<int, int>>
majorityIds(const Walk& walk, const std::vector<std::vector<int>>& labels, int min_points)
{
  std::map<int, std::map<int, int>> out; // face -> sweep -> map id
  for (std::size_t k = 0; k < walk.clouds.size(); ++k) {
    std::map<int, std::map<int, int>> votes;
    for (std::size_t i = 0; i < labels[k].size(); ++i)
      if (walk.faces[k][i] >= 0)
        ++votes[walk.faces[k][i]][labels[k][i]];
    for (const auto& [face, ids] : votes) {
      int total = 0, best = -1, best_count = 0;
      for (const auto& [id, count] : ids) {
        total += count;
        if (id >= 0 && count > best_count) {
          best = id;
          best_count = count;
        }
      }
      if (total >= min_points && best_count * 2 > total)
        out[face][int(k)] = best;
    }
  }
  return out;
}

const Walk&
officeWalk()
{
  static const Walk walk = simulateWalk("office", 8, 0.01, kWalkSeed);
  return walk;
}

void
expectKnownPath(bool odometry)
{
  const Walk& walk = officeWalk();
  roomscan::PlaneMap map;
  std::vector<roomscan::PlaneMapSweepResult> results;
  const auto labels = mapWalk(map, walk, odometry, &results);
  double max_mm = 0.0, max_deg = 0.0;
  for (std::size_t k = 0; k < walk.clouds.size(); ++k) {
    EXPECT_TRUE(results[k].converged) << "sweep " << k << ": " << results[k].reason;
    const Eigen::Isometry3d pose = *map.getPose(int(k));
    const double mm = 1000.0 * (pose.translation() - walk.truth[k].pose.translation()).norm();
    const double deg = rotationErrorDeg(pose, walk.truth[k].pose);
    max_mm = std::max(max_mm, mm);
    max_deg = std::max(max_deg, deg);
    EXPECT_LE(mm, 5.0) << "sweep " << k;
    EXPECT_LE(deg, 0.1) << "sweep " << k;
  }
  std::printf("known path (%s odometry): largest error %.2f mm, %.4f deg, %zu map planes, %d optimizations\n",
              odometry ? "with" : "without", max_mm, max_deg, map.getPlanes().size(), map.getStats().optimizations);
  // One map id per face in every sweep that saw it well, and no id shared by two faces.
  const auto ids = majorityIds(walk, labels, 2000);
  std::map<int, int> face_of_id;
  for (const auto& [face, per_sweep] : ids) {
    std::set<int> distinct;
    for (const auto& [sweep, id] : per_sweep)
      distinct.insert(id);
    EXPECT_EQ(distinct.size(), 1u) << "face " << face << " carries " << distinct.size() << " map ids";
    for (int id : distinct) {
      const auto [it, fresh] = face_of_id.emplace(id, face);
      EXPECT_TRUE(fresh || it->second == face)
        << "map id " << id << " on faces " << walk.names.at(it->second) << " and " << walk.names.at(face);
    }
  }
  EXPECT_GE(ids.size(), 6u); // floor, ceiling, four walls at least
  // The two desks by the wall (coplanar, 0.4 m apart) are two landmarks in every sweep that saw both.
  int desk1 = -1, desk2 = -1;
  for (const auto& [id, name] : walk.names) {
    desk1 = name == "desk1/+z" ? id : desk1;
    desk2 = name == "desk2/+z" ? id : desk2;
  }
  const auto small = majorityIds(walk, labels, 300);
  ASSERT_TRUE(small.count(desk1) && small.count(desk2));
  int both = 0;
  for (const auto& [sweep, id] : small.at(desk1))
    if (small.at(desk2).count(sweep)) {
      EXPECT_NE(id, small.at(desk2).at(sweep)) << "sweep " << sweep;
      ++both;
    }
  EXPECT_GE(both, 3);
}

TEST(PlaneMap, KnownPathWithoutOdometry)
{
  expectKnownPath(false);
}

TEST(PlaneMap, KnownPathWithOdometry)
{
  expectKnownPath(true);
}

TEST(PlaneMap, CornerViewsNeedOdometry)
{
  // Walk 3 ends in a corner: its last two stops see three or four planes in two directions only (plus the floor),
  // which leaves a translation open. Without odometry they are skipped with the reason; with it, they are placed.
  const Walk walk = simulateWalk("office", 8, 0.01, 3);
  for (bool odometry : {false, true}) {
    roomscan::PlaneMap map;
    std::vector<roomscan::PlaneMapSweepResult> results;
    mapWalk(map, walk, odometry, &results);
    for (std::size_t k = 0; k < walk.clouds.size(); ++k) {
      const bool expect_skip = !odometry && k >= 6;
      EXPECT_EQ(results[k].converged, !expect_skip) << "sweep " << k << ": " << results[k].reason;
      if (!results[k].converged) {
        EXPECT_FALSE(results[k].reason.empty());
        EXPECT_TRUE(std::all_of(results[k].labels.begin(), results[k].labels.end(), [](int l) { return l == -1; }));
        continue;
      }
      const Eigen::Isometry3d pose = *map.getPose(int(k));
      EXPECT_LE((pose.translation() - walk.truth[k].pose.translation()).norm(), 0.005) << "sweep " << k;
      EXPECT_LE(rotationErrorDeg(pose, walk.truth[k].pose), 0.1) << "sweep " << k;
    }
    EXPECT_EQ(map.getStats().skipped.size(), odometry ? 0u : 2u);
  }
}

TEST(PlaneMap, ADirectionNoPlaneFixesKeepsTheGuessThroughTheOptimization)
{
  // Walk 2 of the office: stops 5 and 6 face walls and see too little floor for the registration to fix their
  // height, which the odometry guess fills. A prior as weak as 1 m let the joint optimization (whose planes leave
  // that direction free) move stop 6 by a quarter of a metre; the default keeps every pose on the truth.
  const Walk walk = simulateWalk("office", 8, 0.01, 2);
  const auto largestErrorMm = [&](double prior_sigma) {
    roomscan::PlaneMapParams params;
    params.pose_prior_sigma = prior_sigma;
    roomscan::PlaneMap map(params);
    std::vector<roomscan::PlaneMapSweepResult> results;
    mapWalk(map, walk, true, &results);
    double worst_mm = 0.0;
    for (std::size_t k = 0; k < walk.clouds.size(); ++k) {
      EXPECT_TRUE(results[k].converged) << "sweep " << k << ": " << results[k].reason;
      if (!results[k].converged)
        continue;
      const Eigen::Isometry3d pose = *map.getPose(int(k));
      worst_mm = std::max(worst_mm, 1000.0 * (pose.translation() - walk.truth[k].pose.translation()).norm());
      if (prior_sigma == roomscan::PlaneMapParams().pose_prior_sigma) {
        EXPECT_LE(rotationErrorDeg(pose, walk.truth[k].pose), 0.1) << "sweep " << k;
      }
    }
    return worst_mm;
  };
  EXPECT_GT(largestErrorMm(1.0), 50.0); // the walk does leave a direction to the optimization's prior
  EXPECT_LE(largestErrorMm(roomscan::PlaneMapParams().pose_prior_sigma), 5.0);
}

/** Maps walk without odometry: per sweep the position error [mm], or -1 when it was skipped (with a reason). */
std::vector<double>
errorsWithoutOdometry(const Walk& walk, const roomscan::PlaneMapParams& params)
{
  roomscan::PlaneMap map(params);
  std::vector<roomscan::PlaneMapSweepResult> results;
  mapWalk(map, walk, false, &results);
  std::vector<double> mm;
  for (std::size_t k = 0; k < walk.clouds.size(); ++k) {
    if (!results[k].converged) {
      EXPECT_FALSE(results[k].reason.empty()) << "sweep " << k;
      mm.push_back(-1.0);
      continue;
    }
    mm.push_back(1000.0 * (map.getPose(int(k))->translation() - walk.truth[k].pose.translation()).norm());
  }
  return mm;
}

TEST(PlaneMap, WithoutOdometryAFloorMatchedToAStageIsNoStep)
{
  // Walk 8 of the hall: the last stop sees the 0.6 m stage large and the floor little, and the stage's top fits the
  // map's floor (60 m^2) better by area than the map's stage top. A robot keeps its height: with max_step_height the
  // sweep is skipped; without it, it was placed 0.6 m low.
  const Walk walk = simulateWalk("hall", 8, 0.01, 8);
  roomscan::PlaneMapParams unlimited;
  unlimited.max_step_height = 1e9;
  const std::vector<double> before = errorsWithoutOdometry(walk, unlimited);
  EXPECT_GT(before.back(), 300.0);
  const std::vector<double> now = errorsWithoutOdometry(walk, roomscan::PlaneMapParams());
  EXPECT_EQ(now.back(), -1.0);
  for (std::size_t k = 0; k + 1 < now.size(); ++k)
    EXPECT_TRUE(now[k] >= 0.0 && now[k] <= 5.0) << "sweep " << k << ": " << now[k] << " mm";
}

/** Points on the rectangle origin + a e1 + b e2, a in [0, la], b in [0, lb], spacing [m], Gaussian noise along n. */
void
addRectangle(Cloud& cloud, const Eigen::Vector3d& origin, const Eigen::Vector3d& e1, double la,
             const Eigen::Vector3d& e2, double lb, double spacing, const Eigen::Isometry3d& sensor, std::mt19937& rng)
{
  std::normal_distribution<double> noise(0.0, 0.003);
  const Eigen::Vector3d n = e1.cross(e2).normalized();
  const Eigen::Isometry3d to_sensor = sensor.inverse();
  for (double a = 0.0; a <= la; a += spacing)
    for (double b = 0.0; b <= lb; b += spacing) {
      const Eigen::Vector3d x = to_sensor * (origin + a * e1 + b * e2 + noise(rng) * n);
      cloud.push_back(pcl::PointXYZ(float(x.x()), float(x.y()), float(x.z())));
    }
}

/** A 6 x 4 x 3 m room seen from sensor (its pose in the room, sensor 1.4 m above the floor) with the wall y = -2 only
  * between x_from and x_to (the rest hidden), one desk top at 0.75 m over x in [-2, -1] and one over [0, 1]. */
Cloud
syntheticRoom(const Eigen::Isometry3d& sensor, double x_from, double x_to, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  Cloud c;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double s = 0.04;
  addRectangle(c, {-3, -2, -1.4}, X, 6, Y, 4, s, sensor, rng);                 // floor
  addRectangle(c, {-3, -2, 1.6}, X, 6, Y, 4, s, sensor, rng);                  // ceiling
  addRectangle(c, {-3, -2, -1.4}, Y, 4, Z, 3, s, sensor, rng);                 // wall x = -3
  addRectangle(c, {3, -2, -1.4}, Y, 4, Z, 3, s, sensor, rng);                  // wall x = 3
  addRectangle(c, {-3, 2, -1.4}, X, 6, Z, 3, s, sensor, rng);                  // wall y = 2
  addRectangle(c, {x_from, -2, -1.4}, X, x_to - x_from, Z, 3, s, sensor, rng); // wall y = -2, in part
  addRectangle(c, {-2, -1.5, -0.65}, X, 1, Y, 0.8, 0.03, sensor, rng);         // desk A
  addRectangle(c, {0, -1.5, -0.65}, X, 1, Y, 0.8, 0.03, sensor, rng);          // desk B
  c.width = static_cast<std::uint32_t>(c.size());
  c.height = 1;
  return c;
}

/** Map ids of the points of cloud within 2 cm of the plane <n, x> = d (sensor frame) and inside box [lo, hi]. */
std::set<int>
idsOn(const Cloud& cloud, const std::vector<int>& labels, const Eigen::Isometry3d& sensor, const Eigen::Vector3d& lo,
      const Eigen::Vector3d& hi)
{
  std::set<int> ids;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d x = sensor * cloud[i].getVector3fMap().cast<double>();
    if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all() && labels[i] >= 0)
      ids.insert(labels[i]);
  }
  return ids;
}

TEST(PlaneMap, WallSeenInPiecesIsFusedAndDesksStayApart)
{
  // Stop A sees the wall y = -2 for x in [-3, 0.2], stop B (0.5 m on) for x in [0.1, 3]: one wall, two pieces.
  const Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d b = Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.0, 0.0));
  const Cloud ca = syntheticRoom(a, -3.0, 0.2, 1), cb = syntheticRoom(b, 0.1, 3.0, 2);
  roomscan::PlaneMap map;
  const auto ra = map.addSweep(ca);
  const auto rb = map.addSweep(cb, Eigen::Isometry3d(Eigen::Translation3d(0.48, 0.02, 0.0)));
  ASSERT_TRUE(ra.converged) << ra.reason;
  ASSERT_TRUE(rb.converged) << rb.reason;
  EXPECT_LE((rb.pose.translation() - b.translation()).norm(), 0.005);
  auto resolved = [&](std::vector<int> l) {
    for (int& id : l)
      id = map.resolve(id);
    return l;
  };
  const auto la = resolved(ra.labels), lb = resolved(rb.labels);
  const auto wall_a = idsOn(ca, la, a, {-2.9, -2.05, -1.3}, {2.9, -1.95, 1.5});
  const auto wall_b = idsOn(cb, lb, b, {-2.9, -2.05, -1.3}, {2.9, -1.95, 1.5});
  ASSERT_EQ(wall_a.size(), 1u);
  EXPECT_EQ(wall_a, wall_b);
  int walls = 0;
  for (const auto& p : map.getPlanes())
    if (p.normal.y() > 0.99 && std::abs(p.d + 2.0) < 0.02) {
      ++walls;
      EXPECT_EQ(p.sweeps, (std::vector<int>{0, 1}));
      EXPECT_NEAR(p.area, 6.0 * 2.92, 0.6); // the hull of both pieces spans the whole wall
    }
  EXPECT_EQ(walls, 1);
  // The desks: coplanar, 1 m apart, two landmarks in both sweeps.
  const auto desk_a = idsOn(ca, la, a, {-2.05, -1.55, -0.7}, {-0.95, -0.65, -0.6});
  const auto desk_b = idsOn(ca, la, a, {-0.05, -1.55, -0.7}, {1.05, -0.65, -0.6});
  ASSERT_EQ(desk_a.size(), 1u);
  ASSERT_EQ(desk_b.size(), 1u);
  EXPECT_NE(desk_a, desk_b);
  EXPECT_EQ(idsOn(cb, lb, b, {-2.05, -1.55, -0.7}, {-0.95, -0.65, -0.6}), desk_a);
  EXPECT_EQ(idsOn(cb, lb, b, {-0.05, -1.55, -0.7}, {1.05, -0.65, -0.6}), desk_b);
}

/** An extracted plane as the extractor reports it, of the rectangle origin + [0, la] e1 + [0, lb] e2 (room frame,
  * e1 and e2 orthogonal units), seen from the origin: normal towards it, 3 mm of noise, a point per 16 cm^2. */
roomscan::Plane
rectanglePlane(int id, const Eigen::Vector3f& origin, const Eigen::Vector3f& e1, float la, const Eigen::Vector3f& e2,
               float lb)
{
  roomscan::Plane p;
  p.id = id;
  p.centroid = origin + 0.5f * la * e1 + 0.5f * lb * e2;
  p.normal = e1.cross(e2).normalized();
  if (p.normal.dot(p.centroid) > 0.0f)
    p.normal = -p.normal;
  p.d = p.normal.dot(p.centroid);
  p.u = la >= lb ? e1 : e2;
  p.v = p.normal.cross(p.u);
  p.eigenvalues = Eigen::Vector3f(0.003f * 0.003f, std::min(la, lb) * std::min(la, lb) / 12.0f,
                                  std::max(la, lb) * std::max(la, lb) / 12.0f);
  p.rms = 0.003f;
  p.outline = {origin, origin + la * e1, origin + la * e1 + lb * e2, origin + lb * e2};
  p.rect_min = -0.5f * Eigen::Vector2f(std::max(la, lb), std::min(la, lb));
  p.rect_max = -p.rect_min;
  p.inliers.resize(static_cast<std::size_t>(625.0f * la * lb)); // a point per 4 x 4 cm (none is labelled)
  std::iota(p.inliers.begin(), p.inliers.end(), 0);
  return p;
}

/** The 6 x 4 x 3 m room of syntheticRoom as extracted planes, without the wall y = -2 and the desks. */
std::vector<roomscan::Plane>
roomPlanes()
{
  const Eigen::Vector3f X = Eigen::Vector3f::UnitX(), Y = Eigen::Vector3f::UnitY(), Z = Eigen::Vector3f::UnitZ();
  return {rectanglePlane(0, {-3, -2, -1.4f}, X, 6, Y, 4), rectanglePlane(1, {-3, -2, 1.6f}, X, 6, Y, 4),
          rectanglePlane(2, {-3, -2, -1.4f}, Y, 4, Z, 3), rectanglePlane(3, {3, -2, -1.4f}, Y, 4, Z, 3),
          rectanglePlane(4, {-3, 2, -1.4f}, X, 6, Z, 3)};
}

TEST(PlaneMap, TwoLandmarksOverOnePlaceOfAPlaneMergeWhenASweepJoinsThemButDesksSideBySideStayTwo)
{
  // Sweep 0's extraction left the wall y = -2 in two pieces that overlap (x in [-3, 0.5] and [0, 3]), and saw two
  // coplanar desk tops side by side, their outlines touching (1 cm over each other, as the office's desks fused from
  // several sweeps); sweep 1 sees the wall whole and one plane across both desks.
  const Eigen::Vector3f X = Eigen::Vector3f::UnitX(), Z = Eigen::Vector3f::UnitZ(), Y = Eigen::Vector3f::UnitY();
  std::vector<roomscan::Plane> first = roomPlanes(), second = roomPlanes();
  first.push_back(rectanglePlane(5, {-3, -2, -1.4f}, X, 3.5f, Z, 3));
  first.push_back(rectanglePlane(6, {0, -2, -1.4f}, X, 3, Z, 3));
  first.push_back(rectanglePlane(7, {-2, -1.5f, -0.65f}, X, 1.01f, Y, 0.8f));
  first.push_back(rectanglePlane(8, {-1, -1.5f, -0.65f}, X, 1, Y, 0.8f));
  second.push_back(rectanglePlane(5, {-3, -2, -1.4f}, X, 6, Z, 3));
  second.push_back(rectanglePlane(6, {-2, -1.5f, -0.65f}, X, 2, Y, 0.8f));
  roomscan::PlaneMap map;
  const auto r0 = map.addPlanes(first, 0);
  const auto r1 = map.addPlanes(second, 0, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r0.converged) << r0.reason;
  ASSERT_TRUE(r1.converged) << r1.reason;
  EXPECT_EQ(r1.merged, 1);
  int walls = 0, desks = 0;
  for (const auto& p : map.getPlanes()) {
    if (p.normal.y() > 0.99 && std::abs(p.d + 2.0) < 0.01) {
      ++walls;
      EXPECT_NEAR(p.area, 18.0, 0.1);
    }
    desks += p.normal.z() > 0.99 && std::abs(p.d + 0.65) < 0.01;
  }
  EXPECT_EQ(walls, 1);
  EXPECT_EQ(desks, 2);
}

/** A corridor along x (floor, ceiling, walls y = +-1) between x_from and x_to with door jambs (planes across it, 0.3 m
  * apart, 0.2 m deep) every 0.8 m from x = 0, as the sensor at x = at sees them. */
std::vector<roomscan::Plane>
repeatingCorridor(float x_from, float x_to, float at)
{
  const Eigen::Vector3f X = Eigen::Vector3f::UnitX(), Y = Eigen::Vector3f::UnitY(), Z = Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f shift(-at, 0.0f, 0.0f);
  const float length = x_to - x_from;
  std::vector<roomscan::Plane> planes{
    rectanglePlane(0, Eigen::Vector3f(x_from, -1, -1.4f) + shift, X, length, Y, 2),
    rectanglePlane(1, Eigen::Vector3f(x_from, -1, 1.2f) + shift, X, length, Y, 2),
    rectanglePlane(2, Eigen::Vector3f(x_from, 1, -1.4f) + shift, X, length, Z, 2.6f),
    rectanglePlane(3, Eigen::Vector3f(x_from, -1, -1.4f) + shift, X, length, Z, 2.6f)};
  for (float x = 0.0f; x <= x_to; x += 0.8f)
    for (const float jamb : {x, x + 0.3f})
      if (jamb >= x_from && jamb <= x_to)
        planes.push_back(rectanglePlane(static_cast<int>(planes.size()), Eigen::Vector3f(jamb, -1.2f, -1.4f) + shift, Y,
                                        0.2f, Z, 2.1f));
  return planes;
}

TEST(PlaneMap, WithoutOdometryAPlaceThatRepeatsIsRefusedNotGuessed)
{
  // The first stop maps 6 m of the corridor; the next, 0.8 m on, sees 1.4 m of it with three jambs, which fit as
  // well one bay back, within the robot's reach. Without odometry it is refused, naming why; with rival_share 1
  // (no rival is ever as good as the pose itself) the same sweep is placed, at a guess.
  const std::vector<roomscan::Plane> first = repeatingCorridor(-1.0f, 5.0f, 0.55f);
  const std::vector<roomscan::Plane> second = repeatingCorridor(0.9f, 2.3f, 1.35f);
  roomscan::PlaneMap map;
  ASSERT_TRUE(map.addPlanes(first, 0).converged);
  const auto refused = map.addPlanes(second, 0);
  EXPECT_FALSE(refused.converged);
  EXPECT_NE(refused.reason.find("two poses"), std::string::npos) << refused.reason;
  EXPECT_EQ(map.getPoses().size(), 1u); // the map is unchanged
  roomscan::PlaneMapParams no_rival;
  no_rival.rival_share = 1.0;
  roomscan::PlaneMap guessing(no_rival);
  ASSERT_TRUE(guessing.addPlanes(first, 0).converged);
  const auto guessed = guessing.addPlanes(second, 0);
  ASSERT_TRUE(guessed.converged) << guessed.reason;
  const double x = guessed.pose.translation().x() + 0.55; // the map frame is the first stop's
  EXPECT_TRUE(std::abs(x - 1.35) < 0.01 || std::abs(x - 0.55) < 0.01) << x;
}

TEST(PlaneMap, PointsASweepLeftWithoutAPlaneTakeTheLandmarkALaterSweepFound)
{
  // Stop A sees the wall y = -2 as a strip 4 cm wide at x = 0 (two columns of points, too few for a map plane: a
  // door jamb seen edge-on); stop B sees the whole wall. The strip's points are then the wall's.
  const Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d b = Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.0, 0.0));
  const Cloud ca = syntheticRoom(a, 0.0, 0.04, 1), cb = syntheticRoom(b, -3.0, 3.0, 2);
  roomscan::PlaneMap map;
  const auto ra = map.addSweep(ca);
  const auto rb = map.addSweep(cb, Eigen::Isometry3d(Eigen::Translation3d(0.48, 0.02, 0.0)));
  ASSERT_TRUE(ra.converged) << ra.reason;
  ASSERT_TRUE(rb.converged) << rb.reason;
  int wall = -1;
  for (const auto& p : map.getPlanes())
    if (p.normal.y() > 0.99 && std::abs(p.d + 2.0) < 0.02)
      wall = p.id;
  ASSERT_GE(wall, 0);
  std::vector<Eigen::Vector3f> column;
  for (std::size_t i = 0; i < ca.size(); ++i)
    if (std::abs(ca[i].x - 0.02f) < 0.04f && std::abs(ca[i].y + 2.0f) < 0.02f && std::abs(ca[i].z - 0.1f) < 1.4f) {
      ASSERT_EQ(ra.labels[i], -1); // sweep A alone mapped no plane there
      column.push_back(ca[i].getVector3fMap());
    }
  ASSERT_GT(column.size(), 120u);
  for (const int id : map.labelUnexplained(column, 0))
    EXPECT_EQ(id, wall);
  // finalLabels() does the same for addSweep()'s -1, and resolves the labels that have a plane.
  EXPECT_EQ(map.finalLabels(column, std::vector<int>(column.size(), -1), 0), std::vector<int>(column.size(), wall));
  EXPECT_EQ(map.finalLabels({column[0]}, {wall}, 0), std::vector<int>{wall});
  EXPECT_THROW(map.finalLabels(column, {wall}, 0), std::invalid_argument); // one label for many points
  // Fewer than two grid cells' worth (2 x the extraction's min_points_per_cell, 20): none; 20: all.
  const std::vector<Eigen::Vector3f> patch(column.begin(), column.begin() + 19);
  EXPECT_EQ(map.labelUnexplained(patch, 0), std::vector<int>(patch.size(), -1));
  const std::vector<Eigen::Vector3f> two_cells(column.begin(), column.begin() + 20);
  EXPECT_EQ(map.labelUnexplained(two_cells, 0), std::vector<int>(two_cells.size(), wall));
  // Off the wall by 5 cm (the band is 3 sigma of its points, 9 mm here), or beyond its outline: none.
  const std::vector<Eigen::Vector3f> off{{0.0f, -1.95f, 0.0f}, {3.5f, -2.0f, 0.0f}};
  EXPECT_EQ(map.labelUnexplained(off, 0), (std::vector<int>{-1, -1}));
  // The sweep that saw the wall: points its extraction left out there (a cell at the wall's edge) take the wall too.
  const std::vector<Eigen::Vector3f> edge(20, Eigen::Vector3f(-0.5f, -2.0f, 0.0f));
  EXPECT_EQ(map.labelUnexplained(edge, 1), std::vector<int>(edge.size(), wall));
  // An unregistered sweep: all -1.
  EXPECT_EQ(map.labelUnexplained(column, 7), std::vector<int>(column.size(), -1));
}

/** What a map plane's labelled points are made of. */
struct Composition
{
  int points = 0;         ///< labelled with it
  int main_face = -1;     ///< the scene face most of them lie on (-1: most lie on none)
  int on_main = 0;        ///< of them, on main_face
  int face_elsewhere = 0; ///< points of main_face labelled with another map plane
};

Composition
compositionOf(int id, const Walk& walk, const std::vector<std::vector<int>>& labels)
{
  std::map<int, int> faces;
  for (std::size_t k = 0; k < labels.size(); ++k)
    for (std::size_t i = 0; i < labels[k].size(); ++i)
      if (labels[k][i] == id)
        ++faces[walk.faces[k][i]];
  Composition c;
  for (const auto& [face, n] : faces) {
    c.points += n;
    if (n > c.on_main) {
      c.main_face = face;
      c.on_main = n;
    }
  }
  for (std::size_t k = 0; k < labels.size() && c.main_face >= 0; ++k)
    for (std::size_t i = 0; i < labels[k].size(); ++i)
      c.face_elsewhere += walk.faces[k][i] == c.main_face && labels[k][i] >= 0 && labels[k][i] != id;
  return c;
}

TEST(PlaneMap, ALandmarkOneStopSawIsRemovedWhenALaterStopSeesOtherSurfacesThere)
{
  // The corridor walk at 3 cm. Single stops see planes on the pillar, planes across the edges of cabinets, and
  // cabinet sides a few degrees off the landmark a closer stop makes of them; a later stop sees other planes there.
  const Walk walk = simulateWalk("corridor", 8, 0.03, kWalkSeed);
  roomscan::PlaneMapParams off;
  off.single_view_contradiction = 0.0;
  roomscan::PlaneMap kept(off), pruned;
  std::vector<roomscan::PlaneMapSweepResult> results;
  const auto kept_labels = mapWalk(kept, walk, true, nullptr);
  mapWalk(pruned, walk, true, &results);
  int removed = 0;
  for (const auto& r : results)
    removed += r.removed;
  std::set<int> gone; // ids that the pruned map handed out and then removed
  for (const auto& r : results)
    for (const int id : r.labels)
      if (id >= 0 && pruned.resolve(id) < 0)
        gone.insert(id);
  ASSERT_GE(removed, 3);
  EXPECT_EQ(gone.size(), static_cast<std::size_t>(removed));
  // In the map that kept them, each was no surface of its own: most of its points on no face (the pillar), or no
  // face holding 80 % of them (a mixture), or its face carried by another landmark (a duplicate).
  for (const int id : gone) {
    const Composition c = compositionOf(id, walk, kept_labels);
    const bool no_face = c.main_face < 0;
    const bool mixture = c.on_main < 0.8 * c.points;
    const bool duplicate = c.face_elsewhere > 2 * c.on_main;
    EXPECT_TRUE(no_face || mixture || duplicate)
      << "plane " << id << " on face " << c.main_face << ": " << c.on_main << " of " << c.points << " points, "
      << c.face_elsewhere << " of the face's with other landmarks";
  }
  // The poses are as good as without the removal.
  for (std::size_t k = 0; k < walk.clouds.size(); ++k)
    EXPECT_LE((pruned.getPose(int(k))->translation() - walk.truth[k].pose.translation()).norm(), 0.005) << k;
}

TEST(PlaneMap, SweepOfAnotherPlaceIsSkippedAndTheMapKept)
{
  const Walk& walk = officeWalk();
  roomscan::PlaneMap map;
  for (int k = 0; k < 3; ++k)
    ASSERT_TRUE(map.addSweep(walk.clouds[k]).converged);
  const nlohmann::json before = map.toJson();
  const Walk hall = simulateWalk("hall", 1, 0.01, 1);
  for (const auto& guess : {std::optional<Eigen::Isometry3d>(), std::optional(*map.getPose(2))}) {
    const auto r = map.addSweep(hall.clouds[0], guess);
    EXPECT_FALSE(r.converged);
    EXPECT_FALSE(r.reason.empty());
    EXPECT_TRUE(std::all_of(r.labels.begin(), r.labels.end(), [](int l) { return l == -1; }));
  }
  const Cloud empty;
  const auto r = map.addSweep(empty);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("no planes"), std::string::npos) << r.reason;
  const nlohmann::json after = map.toJson();
  EXPECT_EQ(before.at("planes"), after.at("planes"));
  EXPECT_EQ(before.at("poses"), after.at("poses"));
  EXPECT_EQ(after.at("skipped").size(), 3u);
  // The map goes on with the next sweep of the office.
  const auto next = map.addSweep(walk.clouds[3]);
  ASSERT_TRUE(next.converged) << next.reason;
  EXPECT_LE((next.pose.translation() - walk.truth[3].pose.translation()).norm(), 0.005);
}

TEST(PlaneMap, SaveLoadRoundTripAndResume)
{
  const Walk& walk = officeWalk();
  roomscan::PlaneMap map;
  for (int k = 0; k < 4; ++k)
    ASSERT_TRUE(map.addSweep(walk.clouds[k]).converged);
  const std::string path = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/round_trip_map.json";
  map.save(path);
  const roomscan::PlaneMap loaded = roomscan::PlaneMap::load(path);
  EXPECT_EQ(loaded.toJson().dump(), map.toJson().dump());
  EXPECT_EQ(loaded.getPlanes().size(), map.getPlanes().size());
  // The plane readers of the other commands (render --planes) read the map's planes too.
  const roomscan::PlanesFile planes = roomscan::loadPlanesFile(path);
  ASSERT_EQ(planes.planes.size(), map.getPlanes().size());
  EXPECT_EQ(planes.planes[0].id, map.getPlanes()[0].id);
  EXPECT_NEAR(planes.planes[0].d, map.getPlanes()[0].d, 1e-5);
  // A resumed map goes on exactly as the one that never stopped.
  roomscan::PlaneMap resumed = loaded;
  const auto a = map.addSweep(walk.clouds[4]);
  const auto b = resumed.addSweep(walk.clouds[4]);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_TRUE(a.pose.isApprox(b.pose, 1e-12));
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_THROW(roomscan::PlaneMap::load(std::string(ROOMSCAN_SOURCE_DIR) + "/data/scenes/office.json"),
               roomscan::DataError);
}

TEST(PlaneMap, SameMapAtAnyThreadCount)
{
  const Walk& walk = officeWalk();
  std::string text[2];
  for (int t = 0; t < 2; ++t) {
    roomscan::PlaneMapParams params;
    params.extraction.threads = t == 0 ? 1 : 3;
    roomscan::PlaneMap map(params);
    for (int k = 0; k < 4; ++k)
      map.addSweep(walk.clouds[k]);
    text[t] = map.toJson().dump();
  }
  EXPECT_EQ(text[0], text[1]);
}

TEST(PlaneMap, PathBackToItsStartClosesTheLoop)
{
  // Out along the office and back to the start (7 stops, 45-90 deg turns), odometry drifting 5 % and 1 deg per
  // step: the last sweep, at the first stop, sees planes the first sweep saw, and lands within 1 cm and 0.1 deg.
  const roomscan::Scene scene = roomscan::Scene::load("office");
  const Eigen::Vector3d c = scene.defaultPosition();
  const double yaw = scene.defaultYaw();
  const std::vector<std::array<double, 3>> stops = {{0, 0, 0},       {0.8, 0, 0},     {1.6, 0.1, 45},   {2.0, 0.6, 90},
                                                    {1.4, 0.9, 180}, {0.6, 0.5, 225}, {0.02, 0.01, 358}};
  roomscan::Trajectory truth;
  std::vector<Cloud> clouds;
  for (std::size_t k = 0; k < stops.size(); ++k) {
    roomscan::VirtualTiltScanner::Params p;
    p.position = c + Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(stops[k][0], stops[k][1], 0);
    p.yaw_deg = yaw / kDeg + stops[k][2];
    p.seed = roomscan::sweepSeed(11, k);
    const roomscan::VirtualTiltScanner sim(scene, p);
    Cloud xyz;
    pcl::copyPointCloud(sim.simulate(1)[0].cloud, xyz);
    clouds.push_back(xyz);
    roomscan::StampedPose pose;
    pose.stamp = double(k);
    pose.pose = p.standingPose();
    truth.push_back(pose);
  }
  roomscan::OdometryNoise drift;
  drift.translation_fraction = 0.05;
  const roomscan::Trajectory odometry = roomscan::simulateOdometry(truth, drift, 7);
  truth = roomscan::relativeToFirst(truth);
  roomscan::PlaneMap map;
  roomscan::PlaneMapSweepResult last;
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    std::optional<Eigen::Isometry3d> guess;
    if (k > 0)
      guess = *map.getPose(int(k - 1)) * odometry[k - 1].pose.inverse() * odometry[k].pose;
    last = map.addSweep(clouds[k], guess);
    ASSERT_TRUE(last.converged) << "sweep " << k << ": " << last.reason;
  }
  const double odometry_mm =
    1000.0 * (relativeToFirst(odometry).back().pose.translation() - truth.back().pose.translation()).norm();
  const Eigen::Isometry3d end = *map.getPose(int(clouds.size() - 1));
  std::printf("loop: odometry ends %.1f mm off, the map %.2f mm and %.4f deg\n", odometry_mm,
              1000.0 * (end.translation() - truth.back().pose.translation()).norm(),
              rotationErrorDeg(end, truth.back().pose));
  EXPECT_LE((end.translation() - truth.back().pose.translation()).norm(), 0.01);
  EXPECT_LE(rotationErrorDeg(end, truth.back().pose), 0.1);
  EXPECT_TRUE(last.optimized);
  // Back at the start: nearly every labelled point is on a landmark the first sweep saw.
  std::set<int> first;
  for (const auto& p : map.getPlanes())
    if (!p.sweeps.empty() && p.sweeps.front() == 0)
      first.insert(p.id);
  std::size_t labelled = 0, known = 0;
  for (int id : last.labels) {
    labelled += id >= 0;
    known += first.count(map.resolve(id));
  }
  EXPECT_GE(double(known), 0.95 * double(labelled));
}

TEST(PlaneMapOptimization, PullsAPerturbedPoseBackOntoThePlanes)
{
  // The map of four sweeps, then sweep 3 moved by 2 cm and turned by 0.3 deg: the joint optimization of poses and
  // planes (the first pose fixed) brings it back to the truth, which the planes' moments say it is.
  const Walk& walk = officeWalk();
  roomscan::PlaneMap map;
  for (int k = 0; k < 4; ++k)
    ASSERT_TRUE(map.addSweep(walk.clouds[k]).converged);
  std::vector<roomscan::MapPose> poses = map.getPoses();
  poses[3].pose = Eigen::Translation3d(0.02, -0.01, 0.005) * poses[3].pose *
                  Eigen::AngleAxisd(0.3 * kDeg, Eigen::Vector3d(0.2, 0.3, 1.0).normalized());
  const auto opt = roomscan::plane_map::optimizeMap(map.getPlanes(), poses, map.getParams());
  ASSERT_TRUE(opt.ran);
  EXPECT_LT(opt.final_cost, opt.initial_cost);
  EXPECT_TRUE(opt.poses.at(0).isApprox(poses[0].pose, 1e-12)); // fixed
  const Eigen::Isometry3d fixed = opt.poses.at(3);
  EXPECT_LE((fixed.translation() - walk.truth[3].pose.translation()).norm(), 0.001);
  EXPECT_LE(rotationErrorDeg(fixed, walk.truth[3].pose), 0.02);
}

TEST(PlaneMap, CylindersAreLandmarksAndCuboidsComeFromTheMapPlanes)
{
  // Four stops among the bins and pillars of the objects room (walk 3), with odometry: each of its five cylinders
  // becomes one landmark, where the scene has it, seen from several stops; cuboids come from the classified map
  // planes, none of them on a pillar's facets.
  const Walk walk = simulateWalk("objects", 4, 0.01, 3);
  roomscan::PlaneMapParams params;
  params.shapes = true;
  params.cylinders.up = Eigen::Vector3f::UnitZ(); // (the first sensor stands upright: the map frame's z is up)
  roomscan::PlaneMap map(params);
  std::vector<roomscan::PlaneMapSweepResult> results;
  mapWalk(map, walk, true, &results);
  for (const auto& r : results)
    ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_GT(results.back().cylinders_joined, 0);
  // Per point the landmark it lies on: within 4 cm of its surface in the map frame (the 3 cm inlier band of the
  // sweep, and the fusion of all sweeps).
  std::map<int, int> labelled; // landmark id -> points
  for (std::size_t k = 0; k < results.size(); ++k) {
    ASSERT_EQ(results[k].cylinder_labels.size(), walk.clouds[k].size());
    for (std::size_t i = 0; i < walk.clouds[k].size(); ++i) {
      const int id = results[k].cylinder_labels[i];
      if (id < 0)
        continue;
      ++labelled[id];
      const auto& c = map.getCylinders().at(static_cast<std::size_t>(id));
      const Eigen::Vector3d in_map = *map.getPose(int(k)) * walk.clouds[k][i].getVector3fMap().cast<double>();
      const Eigen::Vector3d to = in_map - c.axis_point;
      ASSERT_LT(std::abs((to - to.dot(c.axis) * c.axis).norm() - c.radius), 0.04) << "cylinder " << id;
    }
  }
  EXPECT_EQ(labelled.size(), map.getCylinders().size());
  const roomscan::Scene scene = roomscan::Scene::load("objects");
  const Eigen::Isometry3d scene_to_map = walk.first_sensor.inverse();
  const auto& cylinders = map.getCylinders();
  ASSERT_EQ(cylinders.size(), scene.solids().cylinders.size());
  std::set<int> matched;
  for (const auto& truth : scene.solids().cylinders) {
    const Eigen::Vector3d base = scene_to_map * truth.base, axis = scene_to_map.rotation() * truth.axis;
    int found = -1;
    for (const auto& c : cylinders) {
      const Eigen::Vector3d to = c.axis_point - base;
      if ((to - to.dot(axis) * axis).norm() < 0.03 && std::abs(c.radius - truth.radius) < 0.01) {
        EXPECT_EQ(found, -1) << truth.id << " has two landmarks";
        found = c.id;
        EXPECT_GT(std::abs(c.axis.dot(axis)), std::cos(1.0 * kDeg)) << truth.id;
      }
    }
    EXPECT_NE(found, -1) << truth.id << " (radius " << truth.radius << ") has no landmark";
    matched.insert(found);
  }
  EXPECT_EQ(matched.size(), cylinders.size());
  EXPECT_TRUE(std::any_of(cylinders.begin(), cylinders.end(), [](const auto& c) { return c.sweeps.size() >= 3; }));

  map.classify(Eigen::Vector3f::UnitZ());
  ASSERT_FALSE(map.getCuboids().empty());
  for (const auto& box : map.getCuboids())
    for (const auto& c : cylinders) {
      const Eigen::Vector3d to = box.center.cast<double>() - c.axis_point;
      EXPECT_GT((to - to.dot(c.axis) * c.axis).norm(), c.radius) << "a cuboid inside cylinder " << c.id;
    }
  // Saved and loaded, the landmarks are the same.
  const std::string path = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/shapes_map.json";
  map.save(path);
  const roomscan::PlaneMap loaded = roomscan::PlaneMap::load(path, params);
  ASSERT_EQ(loaded.getCylinders().size(), cylinders.size());
  for (std::size_t k = 0; k < cylinders.size(); ++k) {
    EXPECT_EQ(loaded.getCylinders()[k].id, cylinders[k].id);
    EXPECT_EQ(loaded.getCylinders()[k].radius, cylinders[k].radius);
    EXPECT_EQ(loaded.getCylinders()[k].sweeps, cylinders[k].sweeps);
  }
  // Without shapes the same walk maps the same planes and no cylinder.
  roomscan::PlaneMap planes_only;
  mapWalk(planes_only, walk, true, nullptr);
  EXPECT_TRUE(planes_only.getCylinders().empty());
  EXPECT_EQ(planes_only.getPlanes().size(), map.getPlanes().size());
}

TEST(PlaneMap, CuboidsTakeTheirExtentsFromTheFacesPointsOfAllSweeps)
{
  // The objects room's cupboard (1.2 x 0.6 x 2.0 m against the wall) and desk (1.4 x 0.7 m, 0.75 m high) from eight
  // stops (the map bench's walk): each map cuboid within 5 cm of the true box in centre and size. From the map
  // planes' outlines (the hulls of every sweep's) the cupboard came out 1.58 m wide, and from all the face points
  // without the density rule still too wide: stray inliers beyond its edges, a few from each sweep.
  const Walk walk = simulateWalk("objects", 8, 0.01, 6);
  roomscan::PlaneMapParams params;
  params.shapes = true;
  params.cylinders.up = Eigen::Vector3f::UnitZ();
  roomscan::PlaneMap map(params);
  mapWalk(map, walk, true, nullptr);
  map.classify(Eigen::Vector3f::UnitZ());
  const roomscan::Scene scene = roomscan::Scene::load("objects");
  const roomscan::SceneSolids truth = scene.solidsInFrame(walk.first_sensor);
  const auto near = [&](const roomscan::SceneBox& box, const std::vector<roomscan::Cuboid>& cuboids) {
    for (const auto& c : cuboids) {
      std::vector<double> found = {c.size.x(), c.size.y(), c.size.z()},
                          wanted = {box.size.x(), box.size.y(), box.size.z()};
      std::sort(found.begin(), found.end());
      std::sort(wanted.begin(), wanted.end());
      if ((c.center.cast<double>() - box.center).norm() < 0.05 && std::abs(found[0] - wanted[0]) < 0.05 &&
          std::abs(found[1] - wanted[1]) < 0.05 && std::abs(found[2] - wanted[2]) < 0.05)
        return true;
    }
    return false;
  };
  roomscan::SceneBox desk; // the top and its legs: the box from the floor to the top
  for (const auto& b : truth.boxes) {
    if (b.id == "cupboard") {
      EXPECT_TRUE(near(b, map.getCuboids())) << "the cupboard";
    }
    if (b.id == "desk") {
      desk = b;
      desk.size.z() = 0.75;
      desk.center -= b.axes.col(2) * (0.375 - 0.015);
    }
  }
  EXPECT_TRUE(near(desk, map.getCuboids())) << "the desk";
  // The face points are saved with the map: a loaded map composes the same cuboids; a broken list of them is an error
  // naming it.
  const nlohmann::json saved = map.toJson();
  roomscan::PlaneMap loaded = roomscan::PlaneMap::fromJson(saved, params);
  loaded.classify(Eigen::Vector3f::UnitZ());
  ASSERT_EQ(loaded.getCuboids().size(), map.getCuboids().size());
  for (std::size_t k = 0; k < map.getCuboids().size(); ++k) {
    EXPECT_LT((loaded.getCuboids()[k].center - map.getCuboids()[k].center).norm(), 1e-4f);
    EXPECT_LT((loaded.getCuboids()[k].size - map.getCuboids()[k].size).norm(), 1e-4f);
  }
  nlohmann::json* with_points = nullptr;
  nlohmann::json broken = saved;
  for (auto& plane : broken["planes"])
    for (auto& o : plane["observations"])
      if (o.contains("face_points_mm") && !with_points)
        with_points = &o;
  ASSERT_NE(with_points, nullptr);
  for (const nlohmann::json& bad : {nlohmann::json("1 2 3 4"), nlohmann::json("1 2 x"), nlohmann::json({1, 2, 3})}) {
    (*with_points)["face_points_mm"] = bad;
    try {
      roomscan::PlaneMap::fromJson(broken, params);
      ADD_FAILURE() << "accepted face_points_mm " << bad.dump();
    } catch (const roomscan::DataError& e) {
      EXPECT_NE(std::string(e.what()).find("face_points_mm"), std::string::npos) << e.what();
    }
  }
}

TEST(PlaneMapParams, ValidateNamesTheField)
{
  roomscan::PlaneMapParams p;
  EXPECT_NO_THROW(p.validate());
  p.max_outline_gap = -1.0;
  try {
    p.validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::PlaneMapParams::validate: max_outline_gap = -1"),
              std::string::npos);
  }
  EXPECT_THROW(roomscan::PlaneMap{p}, std::invalid_argument);
  for (const auto& [field, spoil] : std::vector<std::pair<std::string, std::function<void(roomscan::PlaneMapParams&)>>>{
         {"cylinder_join_angle_deg", [](roomscan::PlaneMapParams& q) { q.cylinder_join_angle_deg = 90.0; }},
         {"cylinder_join_distance", [](roomscan::PlaneMapParams& q) { q.cylinder_join_distance = 0.0; }},
         {"max_step_height", [](roomscan::PlaneMapParams& q) { q.max_step_height = 0.0; }},
         {"rival_share", [](roomscan::PlaneMapParams& q) { q.rival_share = 1.5; }},
         {"single_view_contradiction", [](roomscan::PlaneMapParams& q) { q.single_view_contradiction = -0.1; }},
         {"CylinderParams::validate: min_radius", [](roomscan::PlaneMapParams& q) { q.cylinders.min_radius = -1.0f; }},
         {"CuboidParams::validate: edge_distance",
          [](roomscan::PlaneMapParams& q) { q.cuboids.edge_distance = 0.0f; }}}) {
    roomscan::PlaneMapParams q;
    spoil(q);
    try {
      q.validate();
      ADD_FAILURE() << field << ": no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

} // namespace
