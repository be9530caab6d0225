// SPDX-License-Identifier: BSD-3-Clause
// roomscan_bench --map: see map_bench.h. Single-threaded, one run, deterministic.
#include "map_bench.h"
#include "bench_timing.h"
#include "registration_peers.h"
#include "shapes_bench.h"

#include <roomscan/mapping/plane_map.h>
#include <roomscan/segmentation/segcomp.h>
#include <roomscan/sim/random_walk.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/filters/filter.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace roomscan {
namespace bench {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::uint64_t kOdometrySeed = 5;

struct Path
{
  std::vector<XyzCloud::Ptr> sweeps;   ///< organized, NaN kept (labels index them)
  std::vector<XyzCloud::Ptr> finite;   ///< NaN-free copies for GICP
  std::vector<std::vector<int>> faces; ///< per point: significant scene face, -1 none
  /** Per point: its scene face when that face is significant in any sweep of the path, -1 otherwise. The map's truth:
    * a landmark should label its face's points in every sweep, also where that sweep saw too little of it to count. */
  std::vector<std::vector<int>> world_faces;
  Trajectory truth, odometry;                                     ///< in the frame of sweep 0
  Eigen::Isometry3d first_sensor = Eigen::Isometry3d::Identity(); ///< sweep 0's sensor in the scene frame
};

/** The sweeps of a scanner standing upright at each stop (x, y from stops, the heading in whole degrees and back
  * as the simulator takes it), their faces, and the odometry of the path with `drift`. */
Path
simulateStops(const Scene& scene, const Trajectory& stops, double noise, std::uint64_t seed, const OdometryNoise& drift,
              std::uint64_t odometry_seed)
{
  Trajectory poses = stops;
  Path path;
  for (std::size_t k = 0; k < stops.size(); ++k) {
    VirtualTiltScanner::Params p;
    p.placeAt(stops[k].pose);
    p.noise_sigma = noise;
    p.seed = sweepSeed(seed, k);
    const VirtualTiltScanner sim(scene, p);
    const SimulatedSweep sweep = sim.simulate(1)[0];
    std::vector<int> labels;
    std::vector<GroundTruthPlane> planes;
    sim.groundTruth(sweep, labels, planes);
    auto xyz = std::make_shared<XyzCloud>();
    pcl::copyPointCloud(sweep.cloud, *xyz);
    auto finite = std::make_shared<XyzCloud>();
    std::vector<int> kept;
    xyz->is_dense = false;
    pcl::removeNaNFromPointCloud(*xyz, *finite, kept);
    path.sweeps.push_back(xyz);
    path.finite.push_back(finite);
    path.faces.push_back(labels);
    path.world_faces.push_back(sweep.faces);
    poses[k].pose = p.standingPose();
  }
  std::set<int> significant;
  for (const auto& labels : path.faces)
    significant.insert(labels.begin(), labels.end());
  for (auto& faces : path.world_faces)
    for (int& face : faces)
      face = significant.count(face) ? face : -1;
  path.first_sensor = poses[0].pose;
  path.truth = relativeToFirst(poses);
  path.odometry = simulateOdometry(poses, drift, odometry_seed);
  return path;
}

/** A seeded random walk of `stops` stops from the scene's scanner pose, odometry with the default drift. */
Path
simulatePath(const std::string& scene_name, int stops, double noise, std::uint64_t seed)
{
  const Scene scene = Scene::load(scene_name);
  const Eigen::Isometry3d start =
    Eigen::Translation3d(scene.defaultPosition()) * Eigen::AngleAxisd(scene.defaultYaw(), Eigen::Vector3d::UnitZ());
  return simulateStops(scene, randomWalk(scene, start, stops, seed), noise, seed, OdometryNoise(), kOdometrySeed);
}

/** The loop: out along the office and back to the start (7 stops, turns of 45-90 deg), odometry drifting
  * 5 % of each step and 1 deg (the path of the PlaneMap loop test). */
Path
simulateLoop(double noise)
{
  const Scene scene = Scene::load("office");
  const Eigen::Vector3d c = scene.defaultPosition();
  const double yaw = scene.defaultYaw();
  const double stops[7][3] = {{0, 0, 0},       {0.8, 0, 0},     {1.6, 0.1, 45},   {2.0, 0.6, 90},
                              {1.4, 0.9, 180}, {0.6, 0.5, 225}, {0.02, 0.01, 358}};
  Trajectory path;
  for (std::size_t k = 0; k < 7; ++k) {
    StampedPose pose;
    pose.stamp = double(k);
    pose.pose = Eigen::Translation3d(c + Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                           Eigen::Vector3d(stops[k][0], stops[k][1], 0)) *
                Eigen::AngleAxisd(yaw + stops[k][2] * kDeg, Eigen::Vector3d::UnitZ());
    path.push_back(pose);
  }
  OdometryNoise drift;
  drift.translation_fraction = 0.05;
  return simulateStops(scene, path, noise, 11, drift, 7);
}

struct Row
{
  int mapped = 0;
  double ate_mm = 0.0, max_deg = 0.0, f1 = 0.0, ms = 0.0;
  double f1_of_their_time = 0.0; ///< with each sweep's labels as addSweep() gave them (resolved)
  double gicp_ate_mm = -1.0, gicp_ms = 0.0;
  double final_mm = -1.0, final_deg = -1.0; ///< the last sweep's pose error (-1: not mapped)
  double gicp_final_mm = -1.0;
  std::size_t regions = 0, correct = 0, over = 0, under = 0, missed = 0, noise = 0; ///< SegComp's counts
};

/** ATE and largest rotation error of the registered poses (skipped sweeps are not in poses). */
void
poseErrors(const std::vector<std::optional<Eigen::Isometry3d>>& poses, const Trajectory& truth, Row& row)
{
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (!poses[k])
      continue;
    sum += (poses[k]->translation() - truth[k].pose.translation()).squaredNorm();
    ++n;
    row.max_deg =
      std::max(row.max_deg, Eigen::AngleAxisd(poses[k]->linear().transpose() * truth[k].pose.linear()).angle() / kDeg);
  }
  row.ate_mm = n ? 1000.0 * std::sqrt(sum / n) : 0.0;
  if (!poses.empty() && poses.back()) {
    row.final_mm = 1000.0 * (poses.back()->translation() - truth[poses.size() - 1].pose.translation()).norm();
    row.final_deg =
      Eigen::AngleAxisd(poses.back()->linear().transpose() * truth[poses.size() - 1].pose.linear()).angle() / kDeg;
  }
}

/** Adds the sweeps of path to map in order (the odometry's step from the last registered sweep as the guess when
  * asked). \return the time of each addSweep() [ms]; labels (if given) gets each sweep's */
std::vector<double>
mapPath(PlaneMap& map, const Path& path, bool odometry, std::vector<std::vector<int>>* labels)
{
  std::vector<double> ms;
  std::optional<std::size_t> last;
  for (std::size_t k = 0; k < path.sweeps.size(); ++k) {
    std::optional<Eigen::Isometry3d> guess;
    if (odometry && last)
      guess = *map.getPose(int(*last)) * path.odometry[*last].pose.inverse() * path.odometry[k].pose;
    const auto start = Clock::now();
    const PlaneMapSweepResult r = map.addSweep(*path.sweeps[k], guess);
    ms.push_back(msSince(start));
    if (r.converged)
      last = k;
    if (labels)
      labels->push_back(r.labels);
  }
  return ms;
}

Row
runMap(const Path& path, bool odometry)
{
  Row row;
  PlaneMapParams params;
  params.extraction.threads = 1;
  PlaneMap map(params);
  std::vector<std::vector<int>> labels;
  const std::vector<double> ms = mapPath(map, path, odometry, &labels);
  std::vector<std::optional<Eigen::Isometry3d>> poses;
  std::vector<int> predicted, of_their_time, truth;
  for (std::size_t k = 0; k < path.sweeps.size(); ++k) {
    poses.push_back(map.getPose(int(k)));
    row.mapped += poses.back().has_value();
    for (int id : map.finalLabels(*path.sweeps[k], labels[k], int(k))) // as `roomscan map` writes them
      predicted.push_back(id);
    for (int id : labels[k])
      of_their_time.push_back(map.resolve(id));
    truth.insert(truth.end(), path.world_faces[k].begin(), path.world_faces[k].end());
  }
  poseErrors(poses, path.truth, row);
  const SegComp::Result score = SegComp().compare(predicted, truth);
  row.f1 = score.f1;
  row.f1_of_their_time = SegComp().compare(of_their_time, truth).f1;
  row.regions = score.ground_truth_regions;
  row.correct = score.correct.size();
  row.over = score.over.size();
  row.under = score.under.size();
  row.missed = score.missed.size();
  row.noise = score.noise.size();
  row.ms = median(ms);
  return row;
}

/** Each sweep registered by GICP on the previous from the odometry step, the steps composed. */
void
runGicpChain(const Path& path, Row& row)
{
  const PeerParams peer;
  std::vector<std::optional<Eigen::Isometry3d>> poses{Eigen::Isometry3d::Identity()};
  std::vector<double> ms;
  for (std::size_t k = 1; k < path.sweeps.size(); ++k) {
    const Eigen::Isometry3d step = path.odometry[k - 1].pose.inverse() * path.odometry[k].pose;
    const PeerResult r = runPeer(0, path.finite[k], path.finite[k - 1], step, peer);
    ms.push_back(r.ms);
    poses.push_back(*poses.back() * (r.converged ? r.pose : step));
  }
  Row gicp;
  poseErrors(poses, path.truth, gicp);
  row.gicp_ate_mm = gicp.ate_mm;
  row.gicp_final_mm = gicp.final_mm;
  row.gicp_ms = median(ms);
}

/** Cylinder landmarks of a walk mapped with odometry and PlaneMapParams::shapes, against the scene's cylinders. */
struct ShapesRow
{
  int truths = 0, landmarks = 0, matched = 0, duplicates = 0, cuboids = 0;
  int pieces = 0, pieces_ok = 0, seen = 0, seen_ok = 0; ///< furniture scored, of them IoU >= 0.8; the same for
                                                        ///< those whose top and a side the sweeps saw
  double iou_mean = 0.0;
  double radius_mean_mm = 0.0, radius_max_mm = 0.0, axis_mean_mm = 0.0, axis_max_mm = 0.0, ms = 0.0;
};

/** The best IoU of the map's cuboids with each piece of furniture that has >= 300 points over all sweeps, in the map
  * frame, as the shapes bench scores one sweep's. */
void
scoreMapCuboids(const Scene& scene, const Path& path, const std::vector<Cuboid>& cuboids, ShapesRow& row)
{
  const std::vector<SceneBox> boxes = scene.solidsInFrame(path.first_sensor).boxes;
  std::vector<int> faces;
  std::map<int, int> points_on;
  for (const auto& sweep_faces : path.faces)
    for (const int face : sweep_faces) {
      faces.push_back(face);
      if (face >= 0)
        ++points_on[face];
    }
  double iou_sum = 0.0;
  for (const auto& f : shapes_eval::furnitureOf(scene, boxes, faces)) {
    if (f.points < 300)
      continue;
    double best = 0.0;
    for (const auto& c : cuboids)
      best = std::max(
        best, shapes_eval::boxIoU({c.center.cast<double>(), c.size.cast<double>(), c.axes.cast<double>()}, f.box, 30));
    const bool seen = shapes_eval::topAndSideSeen(scene, boxes, f, points_on);
    ++row.pieces;
    row.pieces_ok += best >= 0.8 ? 1 : 0;
    row.seen += seen ? 1 : 0;
    row.seen_ok += seen && best >= 0.8 ? 1 : 0;
    iou_sum += best;
  }
  row.iou_mean = row.pieces ? iou_sum / row.pieces : 0.0;
}

ShapesRow
runMapShapes(const Scene& scene, const Path& path)
{
  PlaneMapParams params;
  params.extraction.threads = 1;
  params.shapes = true;
  params.cylinders.up = Eigen::Vector3f::UnitZ(); // (the first sensor stands upright)
  PlaneMap map(params);
  const std::vector<double> ms = mapPath(map, path, true, nullptr);
  map.classify(Eigen::Vector3f::UnitZ());
  ShapesRow row;
  row.ms = median(ms);
  row.landmarks = static_cast<int>(map.getCylinders().size());
  row.cuboids = static_cast<int>(map.getCuboids().size());
  const Eigen::Isometry3d scene_to_map = path.first_sensor.inverse();
  for (const SceneCylinder& truth : scene.solids().cylinders) {
    ++row.truths;
    const Eigen::Vector3d base = scene_to_map * truth.base, axis = scene_to_map.rotation() * truth.axis;
    int found = 0;
    for (const MapCylinder& c : map.getCylinders()) {
      const Eigen::Vector3d to = c.axis_point - base;
      const double off_axis = (to - to.dot(axis) * axis).norm(), radius_error = std::abs(c.radius - truth.radius);
      if (off_axis > 0.1 || radius_error > 0.05)
        continue;
      if (++found == 1) {
        ++row.matched;
        row.radius_mean_mm += 1000.0 * radius_error;
        row.radius_max_mm = std::max(row.radius_max_mm, 1000.0 * radius_error);
        row.axis_mean_mm += 1000.0 * off_axis;
        row.axis_max_mm = std::max(row.axis_max_mm, 1000.0 * off_axis);
      }
    }
    row.duplicates += std::max(0, found - 1);
  }
  if (row.matched > 0) {
    row.radius_mean_mm /= row.matched;
    row.axis_mean_mm /= row.matched;
  }
  scoreMapCuboids(scene, path, map.getCuboids(), row);
  return row;
}

/** The shapes in the map: the objects room's walk at each noise level. */
void
printMapShapes(int stops, std::uint64_t seed)
{
  std::printf(
    "\n| shapes in the map: objects, %d stops, odometry | noise | true cylinders | landmarks | matched (axis "
    "within 10 cm, radius 5 cm) | duplicates | radius error mean / max [mm] | axis position error mean / "
    "max [mm] | cuboids | furniture with >= 300 points: IoU >= 0.8, mean IoU | of them, top and a side seen: IoU >= "
    "0.8 | ms/sweep |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    stops);
  const Scene scene = Scene::load("objects");
  for (double noise : {0.01, 0.03}) {
    const ShapesRow row = runMapShapes(scene, simulatePath("objects", stops, noise, seed));
    std::printf(
      "| --shapes | %.0f cm | %d | %d | %d | %d | %.1f / %.1f | %.1f / %.1f | %d | %d of %d, %.2f | %d of %d | "
      "%.1f |\n",
      100 * noise, row.truths, row.landmarks, row.matched, row.duplicates, row.radius_mean_mm, row.radius_max_mm,
      row.axis_mean_mm, row.axis_max_mm, row.cuboids, row.pieces_ok, row.pieces, row.iou_mean, row.seen_ok, row.seen,
      row.ms);
    std::fflush(stdout);
  }
}

} // namespace

int
mapMain(int argc, char** argv)
{
  int stops = 8;
  std::uint64_t seed = 6;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--map-stops") == 0 && i + 1 < argc)
      stops = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--map-seed") == 0 && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else if (std::strcmp(argv[i], "--map") != 0) {
      std::fprintf(stderr, "usage: roomscan_bench --map [--map-stops N] [--map-seed S]\n");
      return 2;
    }
  }
  if (stops < 2) {
    std::fprintf(stderr, "roomscan_bench: --map-stops must be >= 2\n");
    return 2;
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  std::printf("roomscan_bench --map: random walks of %d stops (seed %llu), odometry drift 3 %% and 1 deg per step "
              "(seed %llu), one thread\n\n",
              stops, static_cast<unsigned long long>(seed), static_cast<unsigned long long>(kOdometrySeed));
  std::printf("| scene | noise | guess | mapped | ATE [mm] | max rot [deg] | map F1 | faces: correct / over / under / "
              "missed / noise | map F1, labels of their time | ms/sweep | GICP chain ATE [mm] | GICP ms/sweep "
              "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const char* scene : {"office", "hall", "corridor"})
    for (double noise : {0.01, 0.03}) {
      const Path path = simulatePath(scene, stops, noise, seed);
      for (bool odometry : {true, false}) {
        Row row = runMap(path, odometry);
        if (odometry)
          runGicpChain(path, row);
        char gicp[64] = "-", gicp_ms[32] = "-";
        if (row.gicp_ate_mm >= 0) {
          std::snprintf(gicp, sizeof gicp, "%.1f", row.gicp_ate_mm);
          std::snprintf(gicp_ms, sizeof gicp_ms, "%.0f", row.gicp_ms);
        }
        std::printf("| %s | %.0f cm | %s | %d/%d | %.2f | %.3f | %.3f | %zu: %zu / %zu / %zu / %zu / %zu | %.3f | %.1f "
                    "| %s | %s |\n",
                    scene, 100 * noise, odometry ? "odometry" : "none", row.mapped, stops, row.ate_mm, row.max_deg,
                    row.f1, row.regions, row.correct, row.over, row.under, row.missed, row.noise, row.f1_of_their_time,
                    row.ms, gicp, gicp_ms);
        std::fflush(stdout);
      }
    }
  std::printf("\nATE and rotation over the mapped sweeps; a skipped sweep counts -1 for all its points in F1.\n");
  // The loop: the last stop is the first again, so its error is what closing the loop leaves.
  for (double noise : {0.01, 0.03}) {
    const Path loop = simulateLoop(noise);
    Row row = runMap(loop, true);
    runGicpChain(loop, row);
    const double odometry_mm =
      1000.0 * (relativeToFirst(loop.odometry).back().pose.translation() - loop.truth.back().pose.translation()).norm();
    std::printf("\nloop, office, 7 stops back to the start, %.0f cm noise, odometry drift 5 %% and 1 deg: %d/7 mapped, "
                "ATE %.2f mm, final pose %.2f mm and %.4f deg off (odometry %.1f mm, GICP chain %.1f mm), map F1 "
                "%.3f, %.1f ms/sweep\n",
                100 * noise, row.mapped, row.ate_mm, row.final_mm, row.final_deg, odometry_mm, row.gicp_final_mm,
                row.f1, row.ms);
  }
  printMapShapes(stops, seed);
  return 0;
}

} // namespace bench
} // namespace roomscan
