// SPDX-License-Identifier: BSD-3-Clause
// Known answer: two simulated sweeps of a built-in scene at known scanner poses; the true motion of sweep 1 in the
// frame of sweep 0 is P0^-1 * P1. Also the degenerate corridor, two different rooms, and the failures.
#include <roomscan/registration/plane_registration.h>
#include <roomscan/registration/plane_registration_pcl.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/sim/random_walk.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <pcl/common/io.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <memory>

namespace {

constexpr double kDeg = M_PI / 180.0;

struct ScannerPose
{
  Eigen::Vector3d position;
  double yaw_deg;
  Eigen::Isometry3d matrix() const
  {
    return Eigen::Translation3d(position) * Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ());
  }
};

struct Sweep
{
  std::shared_ptr<pcl::PointCloud<roomscan::PointScan>> cloud;
  std::vector<roomscan::Plane> planes;
  std::vector<int> faces;                      ///< per plane: the scene face most of its inliers lie on (-1: none)
  std::vector<std::map<int, int>> face_points; ///< per plane: its inliers per scene face
};

int
majorityFace(const roomscan::Plane& plane, const std::vector<int>& labels)
{
  std::map<int, int> votes;
  for (const auto i : plane.inliers)
    ++votes[labels[i]];
  int best = -1, count = 0;
  for (const auto& [face, n] : votes)
    if (n > count) {
      best = face;
      count = n;
    }
  return best;
}

const roomscan::Scene&
scene(const std::string& name)
{
  static std::map<std::string, roomscan::Scene> scenes;
  if (!scenes.count(name))
    scenes.emplace(name, roomscan::Scene::load(name));
  return scenes.at(name);
}

Sweep
sweepAt(const std::string& scene_name, const ScannerPose& pose, double noise = 0.01, std::uint64_t seed = 1)
{
  roomscan::VirtualTiltScanner::Params p;
  p.position = pose.position;
  p.yaw_deg = pose.yaw_deg;
  p.noise_sigma = noise;
  p.seed = seed;
  const roomscan::VirtualTiltScanner sim(scene(scene_name), p);
  const auto sweep = sim.simulate(1)[0];
  Sweep s;
  s.cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(sweep.cloud);
  roomscan::GridPlaneSegmentation<roomscan::PointScan> seg;
  seg.setNumberOfThreads(1);
  seg.setOutline(roomscan::OutlineType::hull); // outlines that keep coplanar desks apart
  seg.setInputCloud(s.cloud);
  seg.extract(s.planes);
  std::vector<int> labels;
  std::vector<roomscan::GroundTruthPlane> gt;
  sim.groundTruth(sweep, labels, gt);
  for (const auto& plane : s.planes) {
    s.faces.push_back(majorityFace(plane, labels));
    s.face_points.emplace_back();
    for (const auto i : plane.inliers)
      ++s.face_points.back()[labels[i]];
  }
  return s;
}

/** A pair of sweeps and the true motion of sweep 1 (source) in the frame of sweep 0 (target). */
struct SweepPair
{
  std::string name, scene;
  Sweep target, source;
  Eigen::Isometry3d truth;
};

SweepPair
makePair(const std::string& name, const std::string& scene_name, const ScannerPose& p0, const ScannerPose& p1,
         double noise = 0.01)
{
  SweepPair pair;
  pair.name = name;
  pair.scene = scene_name;
  pair.target = sweepAt(scene_name, p0, noise, 1);
  pair.source = sweepAt(scene_name, p1, noise, 2);
  pair.truth = p0.matrix().inverse() * p1.matrix();
  return pair;
}

double
rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b)
{
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

double
translationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b)
{
  return (a.translation() - b.translation()).norm();
}

/** The odometry-like guess: the truth off by 3 cm and 1.5 deg. */
Eigen::Isometry3d
perturbed(const Eigen::Isometry3d& truth)
{
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  return Eigen::Translation3d(Eigen::Vector3d(0.024, -0.018, 0.0)) * Eigen::AngleAxisd(1.5 * kDeg, axis) * truth;
}

/** The pairs with a known answer: office and hall, 0.4-1 m and 5-35 deg, a pure translation and a pure rotation. */
std::vector<SweepPair>
makeKnownPairs(double noise)
{
  std::vector<SweepPair> v;
  auto add = [&](const char* name, const char* scene_name, const ScannerPose& p0, const ScannerPose& p1) {
    v.push_back(makePair(name, scene_name, p0, p1, noise));
  };
  add("office 0.85 m 20 deg", "office", {{-1.5, 0.5, 1.4}, 0.0}, {{-0.7, 0.8, 1.4}, 20.0});
  add("office 0.57 m 35 deg", "office", {{-1.5, 0.5, 1.4}, 0.0}, {{-1.1, 0.1, 1.4}, 35.0});
  add("office translation 0.63 m", "office", {{-1.5, 0.5, 1.4}, 0.0}, {{-0.9, 0.3, 1.4}, 0.0});
  add("office rotation 30 deg", "office", {{-1.5, 0.5, 1.4}, 0.0}, {{-1.5, 0.5, 1.4}, 30.0});
  add("office 0.85 m 30 deg", "office", {{-0.5, -0.8, 1.4}, 90.0}, {{0.3, -0.5, 1.4}, 120.0});
  add("office 0.86 m -30 deg", "office", {{1.5, 0.3, 1.4}, 180.0}, {{1.0, -0.4, 1.4}, 150.0});
  add("hall 0.89 m 15 deg", "hall", {{-1.0, 0.5, 1.0}, 0.0}, {{-0.2, 0.9, 1.0}, 15.0});
  add("hall 0.94 m -30 deg", "hall", {{-1.0, 0.5, 1.0}, 0.0}, {{-1.5, -0.3, 1.0}, -30.0});
  add("hall 0.45 m 5 deg", "hall", {{-1.0, 0.5, 1.0}, 0.0}, {{-0.6, 0.3, 1.0}, 5.0});
  add("hall 0.86 m 25 deg", "hall", {{0.0, -1.5, 1.0}, 45.0}, {{0.7, -1.0, 1.0}, 70.0});
  add("hall 0.94 m -30 deg b", "hall", {{-4.0, 1.0, 1.0}, -90.0}, {{-4.5, 0.2, 1.0}, -120.0});
  return v;
}

const std::vector<SweepPair>&
knownPairs()
{
  static const std::vector<SweepPair> pairs = makeKnownPairs(0.01);
  return pairs;
}

/** True when every matched pair shows one surface: the same scene face, or a plane that took at least 2 % of its
  * inliers from the other's face (the extractor lets a desk's plane run onto its coplanar neighbour at the border).
  * Coplanar faces apart (the office's three desks at one height) never match. */
bool
sameFaces(const SweepPair& pair, const roomscan::PlaneRegistrationResult& r)
{
  auto share = [](const Sweep& sweep, int plane, int face) {
    const auto& counts = sweep.face_points.at(plane);
    const auto it = counts.find(face);
    return it == counts.end() ? 0.0 : double(it->second) / double(sweep.planes.at(plane).inliers.size());
  };
  bool ok = true;
  for (const auto& [s, t] : r.matched) {
    const int fs = pair.source.faces.at(s), ft = pair.target.faces.at(t);
    if (fs == ft || share(pair.source, s, ft) >= 0.02 || share(pair.target, t, fs) >= 0.02)
      continue;
    const auto& f = scene(pair.scene).faces();
    std::printf("    %s: source plane %d (%s) matched to target plane %d (%s)\n", pair.name.c_str(), s,
                fs < 0 ? "none" : f.at(fs).name.c_str(), t, ft < 0 ? "none" : f.at(ft).name.c_str());
    ok = false;
  }
  return ok;
}

struct Errors
{
  double rot_max = 0, rot_sum = 0, trans_max = 0, trans_sum = 0, ms_sum = 0;
  int n = 0;
  void add(double r, double t, double ms)
  {
    rot_max = std::max(rot_max, r);
    trans_max = std::max(trans_max, t);
    rot_sum += r;
    trans_sum += t;
    ms_sum += ms;
    ++n;
  }
  void print(const char* what) const
  {
    std::printf("%s: rotation mean %.4f max %.4f deg, translation mean %.2f max %.2f mm, %.2f ms per call\n", what,
                rot_sum / n, rot_max, 1e3 * trans_sum / n, 1e3 * trans_max, ms_sum / n);
  }
};

/** Registers every pair (with the perturbed guess or none) and checks each against the bounds. */
Errors
registerPairs(const std::vector<SweepPair>& pairs, const roomscan::PlaneRegistrationParams& params, bool with_guess,
              double max_rot_deg, double max_trans, bool check_faces = true)
{
  Errors e;
  for (const SweepPair& pair : pairs) {
    std::optional<Eigen::Isometry3d> guess;
    if (with_guess)
      guess = perturbed(pair.truth);
    const auto start = std::chrono::steady_clock::now();
    const auto r = roomscan::registerPlanes(pair.source.planes, pair.target.planes, params, guess);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const double rot = rotationErrorDeg(r.pose, pair.truth), trans = translationError(r.pose, pair.truth);
    std::printf("  %-28s %zu/%zu planes, %d pairs, explained %.2f, rms %.2f mm, %d hyp: %.4f deg %.2f mm %s\n",
                pair.name.c_str(), pair.source.planes.size(), pair.target.planes.size(), r.inlier_pairs, r.explained,
                1e3 * r.rms, r.hypotheses, rot, 1e3 * trans, r.reason.c_str());
    EXPECT_TRUE(r.converged) << pair.name << ": " << r.reason;
    if (check_faces) {
      EXPECT_TRUE(sameFaces(pair, r)) << pair.name;
    }
    EXPECT_TRUE(r.unconstrained_translation.empty() && r.unconstrained_rotation.empty()) << pair.name;
    EXPECT_LE(rot, max_rot_deg) << pair.name;
    EXPECT_LE(trans, max_trans) << pair.name;
    e.add(rot, trans, ms);
  }
  return e;
}

/** Pair k of the registration bench's walk (seed 19, 12 stops from the scene's scanner pose): sweep k + 1 onto sweep
  * k, the truth and the odometry guess (OdometryNoise defaults, seed 5), so that what the bench found stays fixed. */
struct WalkPair
{
  SweepPair pair;
  Eigen::Isometry3d odometry;
};

WalkPair
benchWalkPair(const std::string& scene_name, double noise, std::size_t k)
{
  constexpr std::uint64_t kWalkSeed = 19;
  const roomscan::Scene& s = scene(scene_name);
  const Eigen::Isometry3d start =
    Eigen::Translation3d(s.defaultPosition()) * Eigen::AngleAxisd(s.defaultYaw(), Eigen::Vector3d::UnitZ());
  roomscan::Trajectory walk = roomscan::randomWalk(s, start, 12, kWalkSeed);
  std::vector<ScannerPose> stops;
  for (auto& stop : walk) {
    stops.push_back({stop.pose.translation(), roomscan::headingOf(stop.pose) / kDeg});
    stop.pose = stops.back().matrix();
  }
  const roomscan::Trajectory odometry = roomscan::simulateOdometry(walk, roomscan::OdometryNoise(), 5);
  WalkPair w;
  w.pair.name = scene_name + " walk pair " + std::to_string(k);
  w.pair.scene = scene_name;
  w.pair.target = sweepAt(scene_name, stops[k], noise, roomscan::sweepSeed(kWalkSeed, k));
  w.pair.source = sweepAt(scene_name, stops[k + 1], noise, roomscan::sweepSeed(kWalkSeed, k + 1));
  w.pair.truth = walk[k].pose.inverse() * walk[k + 1].pose;
  w.odometry = odometry[k].pose.inverse() * odometry[k + 1].pose;
  return w;
}

// The floors, about three times what the method reaches at 1 cm noise (mean 0.003 deg / 0.25 mm, max 0.008 deg /
// 0.4 mm when they were set): every pair, and the mean over the pairs.
constexpr double kMaxRotationDeg = 0.025, kMaxTranslation = 0.0015;
constexpr double kMeanRotationDeg = 0.01, kMeanTranslation = 0.0008;

} // namespace

TEST(PlaneRegistration, RecoversKnownMotionsFromAGuess)
{
  const Errors e = registerPairs(knownPairs(), {}, true, kMaxRotationDeg, kMaxTranslation);
  e.print("1 cm noise, guess off by 3 cm and 1.5 deg");
  EXPECT_LE(e.rot_sum / e.n, kMeanRotationDeg);
  EXPECT_LE(e.trans_sum / e.n, kMeanTranslation);
}

TEST(PlaneRegistration, RecoversKnownMotionsWithoutAGuess)
{
  const Errors e = registerPairs(knownPairs(), {}, false, kMaxRotationDeg, kMaxTranslation);
  e.print("1 cm noise, no guess");
  EXPECT_LE(e.rot_sum / e.n, kMeanRotationDeg);
  EXPECT_LE(e.trans_sum / e.n, kMeanTranslation);
}

TEST(PlaneRegistration, RecoversKnownMotionsAtThreeCentimetreNoise)
{
  // The target at 3 cm: every pair within 0.1 deg and 5 mm (reached: max 0.04 deg / 3 mm when set). Faces
  // are not checked: at this noise the extractor merges a few small faces with clutter.
  const Errors e = registerPairs(makeKnownPairs(0.03), {}, true, 0.1, 0.005, false);
  e.print("3 cm noise, guess off by 3 cm and 1.5 deg");
}

TEST(PlaneRegistration, RefinementBeatsTheClosedFormOnNormalsAndOffsets)
{
  // refine_iterations = 0: Kabsch on the matched normals and least squares on the offsets, no point-to-plane step.
  roomscan::PlaneRegistrationParams closed;
  closed.refine_iterations = 0;
  const Errors c = registerPairs(knownPairs(), closed, true, 1.0, 0.05);
  const Errors r = registerPairs(knownPairs(), {}, true, kMaxRotationDeg, kMaxTranslation);
  c.print("closed form on (n, d)");
  r.print("point-to-plane refinement");
  EXPECT_LT(r.rot_sum, c.rot_sum);
  EXPECT_LT(r.trans_sum, c.trans_sum);
}

TEST(PlaneRegistration, CovarianceMatchesTheErrors)
{
  // Normalised errors sqrt(e^T C^-1 e) of the 3-dof translation and rotation: about 1.6 on average when the
  // covariance is right. With the normals' tilt variances inflated 4 times (covariance_inflation) they are about 1.1
  // here, on the safe side; inflation 1 gives 1.6 on these 1 cm pairs. An optimistic covariance (normals taken as
  // exact against each other, with independent point noise: about 3.2 here) or a lax one fails.
  double sum_t = 0.0, sum_r = 0.0;
  for (const auto& pair : knownPairs()) {
    const auto r = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}, perturbed(pair.truth));
    const Eigen::Vector3d et = r.pose.translation() - pair.truth.translation();
    const Eigen::AngleAxisd aa(r.pose.linear() * pair.truth.linear().transpose());
    const Eigen::Vector3d er = aa.angle() * aa.axis();
    sum_t += std::sqrt(et.dot(r.covariance.bottomRightCorner<3, 3>().inverse() * et));
    sum_r += std::sqrt(er.dot(r.covariance.topLeftCorner<3, 3>().inverse() * er));
  }
  const double n = static_cast<double>(knownPairs().size());
  std::printf("mean normalised error: translation %.2f, rotation %.2f\n", sum_t / n, sum_r / n);
  EXPECT_GT(sum_t / n, 0.7);
  EXPECT_LT(sum_t / n, 2.5);
  EXPECT_GT(sum_r / n, 0.7);
  EXPECT_LT(sum_r / n, 2.5);
}

namespace {

/** The corridor's long axis in the frame of a scanner at pose: floor normal x long-wall normal, from the scene. */
Eigen::Vector3d
corridorAxis(const ScannerPose& pose)
{
  Eigen::Vector3d floor = Eigen::Vector3d::Zero(), wall = Eigen::Vector3d::Zero();
  for (const auto& f : scene("corridor").faces()) {
    if (f.name == "corridor/floor")
      floor = f.normal;
    if (f.name == "corridor/wall+y")
      wall = f.normal;
  }
  EXPECT_GT(floor.norm(), 0.5);
  EXPECT_GT(wall.norm(), 0.5);
  return pose.matrix().linear().transpose() * floor.cross(wall).normalized();
}

} // namespace

TEST(PlaneRegistration, ReportsTheCorridorAxisUnconstrainedWhenNoTransverseFaceIsInView)
{
  // Mid-corridor, looking along it: cabinet 3's ends are behind the scanner, the far end wall beyond the LMS200's
  // 8.18 m; only floor, ceiling, the two long walls and a cabinet front (parallel to them) are in view.
  const ScannerPose p0{{1.6, -0.4, 1.0}, 0.0}, p1{{1.2, -0.2, 1.0}, 10.0};
  const SweepPair pair = makePair("corridor middle", "corridor", p0, p1);
  const Eigen::Vector3d axis = corridorAxis(p0);
  for (const auto& plane : pair.source.planes)
    ASSERT_LT(std::abs((pair.truth.linear() * plane.normal.cast<double>()).dot(axis)), 0.1)
      << "a face across the corridor is in view: plane " << plane.id;

  const Eigen::Isometry3d guess = perturbed(pair.truth);
  const auto r = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}, guess);
  ASSERT_TRUE(r.converged) << r.reason;
  ASSERT_EQ(r.unconstrained_translation.size(), 1u);
  EXPECT_TRUE(r.unconstrained_rotation.empty());
  EXPECT_GT(std::abs(r.unconstrained_translation[0].dot(axis)), 0.999);
  // Along the axis the pose is the guess's; across it, the planes'.
  EXPECT_NEAR(r.pose.translation().dot(axis), guess.translation().dot(axis), 1e-4);
  const Eigen::Vector3d error = r.pose.translation() - pair.truth.translation();
  EXPECT_LT((error - axis * axis.dot(error)).norm(), 0.0015);
  EXPECT_LT(rotationErrorDeg(r.pose, pair.truth), 0.015);
  // The covariance says so: about unconstrained_sigma^2 along the axis, millimetres across.
  const Eigen::Matrix3d cov_t = r.covariance.bottomRightCorner<3, 3>();
  EXPECT_GT(axis.dot(cov_t * axis), 0.5);
  const Eigen::Vector3d across = axis.cross(Eigen::Vector3d::UnitZ()).normalized();
  EXPECT_LT(across.dot(cov_t * across), 1e-6);

  const auto no_guess = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {});
  EXPECT_FALSE(no_guess.converged);
  EXPECT_NE(no_guess.reason.find("too few non-parallel planes"), std::string::npos) << no_guess.reason;
}

TEST(PlaneRegistration, ConstrainsTheCorridorAxisWhenJambsAndCabinetEndsAreInView)
{
  // Near the corridor's end, looking along it: the jambs of the recessed doors and cabinet 1's end face it.
  const ScannerPose p0{{-8.0, -0.2, 1.0}, 0.0}, p1{{-7.4, -0.1, 1.0}, 10.0};
  const SweepPair pair = makePair("corridor end", "corridor", p0, p1);
  const Eigen::Vector3d axis = corridorAxis(p0);
  for (const bool with_guess : {true, false}) {
    std::optional<Eigen::Isometry3d> guess;
    if (with_guess)
      guess = perturbed(pair.truth);
    const auto r = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}, guess);
    ASSERT_TRUE(r.converged) << r.reason;
    EXPECT_TRUE(r.unconstrained_translation.empty());
    EXPECT_TRUE(sameFaces(pair, r));
    int across = 0;
    for (const auto& [s, t] : r.matched)
      across += std::abs(pair.target.planes.at(t).normal.cast<double>().dot(axis)) > 0.9;
    EXPECT_GE(across, 2) << "matched faces across the corridor";
    EXPECT_LT(rotationErrorDeg(r.pose, pair.truth), 0.015);
    EXPECT_LT(translationError(r.pose, pair.truth), 0.0015);
    std::printf("corridor end, guess %d: %.4f deg, %.2f mm, %d pairs (%d across)\n", with_guess,
                rotationErrorDeg(r.pose, pair.truth), 1e3 * translationError(r.pose, pair.truth), r.inlier_pairs,
                across);
  }
}

TEST(PlaneRegistration, CannotRegisterTwoDifferentRooms)
{
  const Sweep office = sweepAt("office", {{-1.5, 0.5, 1.4}, 0.0});
  const Sweep hall = sweepAt("hall", {{-1.0, 0.5, 1.0}, 0.0});
  for (const auto& [source, target] :
       {std::pair<const Sweep*, const Sweep*>{&office, &hall}, std::pair<const Sweep*, const Sweep*>{&hall, &office}}) {
    const auto r = roomscan::registerPlanes(source->planes, target->planes, {});
    std::printf("different rooms: %s\n", r.reason.c_str());
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("no hypothesis explains enough planes"), std::string::npos) << r.reason;
    // A guess does not make them one place.
    const auto g = roomscan::registerPlanes(source->planes, target->planes, {}, Eigen::Isometry3d::Identity());
    std::printf("different rooms, identity guess: %s\n", g.reason.c_str());
    EXPECT_FALSE(g.converged);
    EXPECT_FALSE(g.reason.empty());
  }
}

TEST(PlaneRegistration, AGuessFarOutsideTheWindowIsNotBentToFit)
{
  // The guess is 20 deg off, twice the rotation window: no rotation within the window explains the planes.
  const SweepPair& pair = knownPairs()[0];
  const Eigen::Isometry3d far = Eigen::AngleAxisd(20.0 * kDeg, Eigen::Vector3d::UnitZ()) * pair.truth;
  const auto r = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}, far);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_TRUE(r.pose.isApprox(far));
  // A wider window finds the motion.
  roomscan::PlaneRegistrationParams wide;
  wide.window_rotation_deg = 30.0;
  wide.window_translation = 2.0;
  const auto w = roomscan::registerPlanes(pair.source.planes, pair.target.planes, wide, far);
  ASSERT_TRUE(w.converged) << w.reason;
  EXPECT_LT(rotationErrorDeg(w.pose, pair.truth), kMaxRotationDeg);
}

TEST(PlaneRegistration, CannotRegisterTooFewNonParallelPlanes)
{
  const Sweep office = sweepAt("office", {{-1.5, 0.5, 1.4}, 0.0});
  // The floor and the largest wall only.
  std::vector<roomscan::Plane> two;
  for (const auto& p : office.planes) {
    const bool floor = p.normal.z() > 0.99 && p.d < -1.0;
    const bool wall = std::abs(p.normal.z()) < 0.01;
    if ((floor && std::none_of(two.begin(), two.end(), [](const auto& q) { return q.normal.z() > 0.99; })) ||
        (wall && std::none_of(two.begin(), two.end(), [](const auto& q) { return std::abs(q.normal.z()) < 0.01; })))
      two.push_back(p);
  }
  ASSERT_EQ(two.size(), 2u);
  using Planes = const std::vector<roomscan::Plane>*;
  for (const auto& [source, target] :
       {std::pair<Planes, Planes>{&two, &office.planes}, std::pair<Planes, Planes>{&office.planes, &two}}) {
    const auto r = roomscan::registerPlanes(*source, *target, {});
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("too few non-parallel planes"), std::string::npos) << r.reason;
  }
  // One direction is too few even with a guess.
  const std::vector<roomscan::Plane> one(two.begin(), two.begin() + 1);
  const auto r = roomscan::registerPlanes(one, office.planes, {}, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("too few non-parallel planes"), std::string::npos) << r.reason;
}

TEST(PlaneRegistration, CannotRegisterEmptyOrNaNPlanes)
{
  const Sweep office = sweepAt("office", {{-1.5, 0.5, 1.4}, 0.0});
  const auto empty = roomscan::registerPlanes({}, office.planes, {});
  EXPECT_FALSE(empty.converged);
  EXPECT_NE(empty.reason.find("no planes in the source sweep"), std::string::npos) << empty.reason;
  std::vector<roomscan::Plane> nan = office.planes;
  for (auto& p : nan)
    p.normal = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const auto r = roomscan::registerPlanes(office.planes, nan, {});
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("no planes in the target sweep"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.pose.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(PlaneRegistration, SameInputsGiveABitIdenticalPose)
{
  const SweepPair& pair = knownPairs()[0];
  for (const bool with_guess : {true, false}) {
    std::optional<Eigen::Isometry3d> guess;
    if (with_guess)
      guess = perturbed(pair.truth);
    const auto a = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}, guess);
    const auto b = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}, guess);
    EXPECT_EQ(0, std::memcmp(a.pose.matrix().data(), b.pose.matrix().data(), sizeof(double) * 16));
    EXPECT_EQ(0, std::memcmp(a.covariance.data(), b.covariance.data(), sizeof(double) * 36));
    EXPECT_EQ(a.matched, b.matched);
  }
}

TEST(PlaneRegistration, ARoomAsHighAboveAsBelowTheSensorIsNotTurnedUpsideDown)
{
  // The office's floor is 1.4 m below the scanner and its ceiling 1.6 m above: half turned about a horizontal axis,
  // the floor and the ceiling swap with a 0.2 m shift and explain as much area as the right pose (the bench found it
  // converged 180 deg off). max_tilt_deg keeps the search upright.
  const WalkPair w = benchWalkPair("office", 0.01, 4);
  const auto r = roomscan::registerPlanes(w.pair.source.planes, w.pair.target.planes, {});
  ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_LE(rotationErrorDeg(r.pose, w.pair.truth), 0.1);
  EXPECT_LE(translationError(r.pose, w.pair.truth), 0.005);
}

TEST(PlaneRegistration, TwoWallsAndAGuessGiveThePoseWithTheGuessAlongWhatTheyLeaveOpen)
{
  // Sweep 8 of the office walk stands 0.74 m from a wall and sees three walls of two directions and no floor.
  const WalkPair w = benchWalkPair("office", 0.01, 7);
  const auto g = roomscan::registerPlanes(w.pair.source.planes, w.pair.target.planes, {}, w.odometry);
  ASSERT_TRUE(g.converged) << g.reason;
  EXPECT_EQ(g.inlier_pairs, 2);
  EXPECT_LE(rotationErrorDeg(g.pose, w.pair.truth), 0.1);
  EXPECT_LE(translationError(g.pose, w.pair.truth), 0.005);
  // The vertical is the one direction the walls leave open: reported, and taken from the guess.
  ASSERT_EQ(g.unconstrained_translation.size(), 1u);
  EXPECT_GT(std::abs(g.unconstrained_translation[0].z()), 0.99);
  EXPECT_NEAR(g.pose.translation().z(), w.odometry.translation().z(), 1e-6);
  // Without the guess nothing can fill it.
  const auto n = roomscan::registerPlanes(w.pair.source.planes, w.pair.target.planes, {});
  EXPECT_FALSE(n.converged);
  EXPECT_NE(n.reason.find("too few non-parallel planes"), std::string::npos) << n.reason;
}

TEST(PlaneRegistration, AFloorSeenFarOffPullsNeitherHeightNorTiltAtThreeCentimetreNoise)
{
  // Sweep 6 of the office walk sees 0.46 m^2 of floor 2 m away; at 3 cm range noise along the rays its fitted normal
  // is 1.5 deg off (the points of the true floor fit that tilt too). Extrapolated 0.8 m to the other sweep's floor
  // centroid, that tilt put the height 21 mm off when each point counted; weighted by the lever, it is not. Matched
  // with sweep 5's large floor as if that were exact, it tilted the pose by 0.23 deg; weighed by both normals' tilt
  // variances, the two walls keep the tilt within the 0.1 deg.
  const WalkPair w = benchWalkPair("office", 0.03, 5);
  const auto r = roomscan::registerPlanes(w.pair.source.planes, w.pair.target.planes, {}, w.odometry);
  ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_LE(rotationErrorDeg(r.pose, w.pair.truth), 0.1);
  EXPECT_LE(translationError(r.pose, w.pair.truth), 0.005);
}

TEST(PlaneRegistration, ValidateNamesTheField)
{
  roomscan::PlaneRegistrationParams p;
  p.offset_tolerance = -1.0;
  try {
    p.validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("offset_tolerance"), std::string::npos) << e.what();
  }
  p = {};
  p.min_explained = 0.0;
  EXPECT_THROW(roomscan::registerPlanes({}, {}, p), std::invalid_argument);
  p = {};
  p.max_tilt_deg = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.up = Eigen::Vector3d(0, 0, 2);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.rival_rotation_deg = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  for (const double height : {0.0, std::numeric_limits<double>::quiet_NaN()}) {
    p = {};
    p.window_height = height;
    try {
      p.validate();
      ADD_FAILURE() << "window_height " << height << ": no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("window_height"), std::string::npos) << e.what();
    }
  }
}
TEST(PlaneRegistrationPcl, AlignGivesThePlaneLevelPoseAndMapsSourcePointsOntoTargetPlanes)
{
  const SweepPair& pair = knownPairs()[0];
  const Eigen::Isometry3d guess = perturbed(pair.truth);
  roomscan::PlaneRegistration<roomscan::PointScan> reg;
  reg.setInputSource(pair.source.cloud);
  reg.setInputTarget(pair.target.cloud);
  roomscan::GridPlaneParams extraction = reg.getExtractionParams();
  extraction.threads = 1;
  reg.setExtractionParams(extraction);
  pcl::PointCloud<roomscan::PointScan> aligned;
  reg.align(aligned, guess.matrix().cast<float>());
  ASSERT_TRUE(reg.hasConverged()) << reg.getResult().reason;
  // The same planes (same extraction parameters) and the same guess (rounded to float as align() takes it).
  const Eigen::Isometry3d float_guess(guess.matrix().cast<float>().cast<double>());
  const auto plane_level = roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}, float_guess);
  EXPECT_TRUE(reg.getResult().pose.matrix() == plane_level.pose.matrix());
  EXPECT_EQ(reg.getResult().matched, plane_level.matched);
  const Eigen::Matrix4f final = reg.getFinalTransformation();
  EXPECT_TRUE(final == plane_level.pose.matrix().cast<float>());
  EXPECT_GT(reg.getTiming().extract_source, 0.0);
  EXPECT_GT(reg.getTiming().extract_target, 0.0);
  std::printf("PCL face: extraction %.1f + %.1f ms, registration %.2f ms\n", reg.getTiming().extract_source,
              reg.getTiming().extract_target, reg.getTiming().register_planes);

  // Source inliers of every matched plane, moved by the final transformation (and in the aligned output), lie on
  // their target plane within the 1 cm range noise, with no bias.
  ASSERT_EQ(aligned.size(), pair.source.cloud->size());
  for (const auto& [s, t] : reg.getResult().matched) {
    const roomscan::Plane& source = reg.getSourcePlanes().at(s);
    const roomscan::Plane& target = reg.getTargetPlanes().at(t);
    double sum = 0.0, sum2 = 0.0;
    for (const auto i : source.inliers) {
      const Eigen::Vector3f moved =
        final.topLeftCorner<3, 3>() * (*pair.source.cloud)[i].getVector3fMap() + final.topRightCorner<3, 1>();
      EXPECT_LT((moved - aligned[i].getVector3fMap()).norm(), 1e-4f);
      const double e = target.signedDistance(moved);
      sum += e;
      sum2 += e * e;
    }
    const double n = static_cast<double>(source.inliers.size());
    EXPECT_LT(std::abs(sum / n), 0.002) << "pair " << s << " " << t;
    EXPECT_LT(std::sqrt(sum2 / n), 0.015) << "pair " << s << " " << t;
  }

  // Without a guess (align(output) passes the identity) the same motion, and the target's planes are reused.
  reg.align(aligned);
  ASSERT_TRUE(reg.hasConverged()) << reg.getResult().reason;
  EXPECT_EQ(reg.getTiming().extract_target, 0.0);
  EXPECT_LT(rotationErrorDeg(reg.getResult().pose, pair.truth), 0.015);
  EXPECT_LT(translationError(reg.getResult().pose, pair.truth), 0.0015);
}

TEST(PlaneRegistrationPcl, TakesGivenPlanesAndWorksOnPointXYZ)
{
  const SweepPair& pair = knownPairs()[1];
  auto source = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto target = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::copyPointCloud(*pair.source.cloud, *source);
  pcl::copyPointCloud(*pair.target.cloud, *target);
  roomscan::PlaneRegistration<pcl::PointXYZ> reg;
  reg.setInputSource(source);
  reg.setInputTarget(target);
  reg.setSourcePlanes(pair.source.planes);
  reg.setTargetPlanes(pair.target.planes);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  reg.align(aligned);
  ASSERT_TRUE(reg.hasConverged()) << reg.getResult().reason;
  EXPECT_EQ(reg.getTiming().extract_source, 0.0);
  EXPECT_TRUE(reg.getResult().pose.matrix() ==
              roomscan::registerPlanes(pair.source.planes, pair.target.planes, {}).pose.matrix());
  EXPECT_LT(rotationErrorDeg(reg.getResult().pose, pair.truth), 0.015);
  // getFitnessScore builds the kd-tree align() skipped: the mean squared distance to the nearest target point within
  // 10 cm is that of two independently sampled sweeps at 1 cm noise, a few cm^2 (and more without the alignment).
  const double aligned_fitness = reg.getFitnessScore(0.01);
  EXPECT_LT(aligned_fitness, 1e-3);
}

TEST(PlaneRegistrationPcl, AllNaNCloudCannotBeRegistered)
{
  const SweepPair& pair = knownPairs()[0];
  auto nan = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(*pair.source.cloud);
  for (auto& p : *nan)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  nan->is_dense = false;
  roomscan::PlaneRegistration<roomscan::PointScan> reg;
  reg.setInputSource(nan);
  reg.setInputTarget(pair.target.cloud);
  pcl::PointCloud<roomscan::PointScan> aligned;
  reg.align(aligned);
  EXPECT_FALSE(reg.hasConverged());
  EXPECT_NE(reg.getResult().reason.find("no planes in the source sweep"), std::string::npos) << reg.getResult().reason;
  EXPECT_TRUE(reg.getFinalTransformation().isIdentity());
}

TEST(PlaneRegistrationPcl, SamePoseAtAnyExtractionThreadCount)
{
  const SweepPair& pair = knownPairs()[4];
  Eigen::Matrix4f pose[2];
  for (int k = 0; k < 2; ++k) {
    roomscan::PlaneRegistration<roomscan::PointScan> reg;
    roomscan::GridPlaneParams extraction = reg.getExtractionParams();
    extraction.threads = k == 0 ? 1 : 2;
    reg.setExtractionParams(extraction);
    reg.setInputSource(pair.source.cloud);
    reg.setInputTarget(pair.target.cloud);
    pcl::PointCloud<roomscan::PointScan> aligned;
    reg.align(aligned);
    ASSERT_TRUE(reg.hasConverged()) << reg.getResult().reason;
    pose[k] = reg.getFinalTransformation();
  }
  EXPECT_EQ(0, std::memcmp(pose[0].data(), pose[1].data(), sizeof(float) * 16));
}
