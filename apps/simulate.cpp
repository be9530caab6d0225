// SPDX-License-Identifier: BSD-3-Clause
// roomscan simulate: sweeps of the virtual tilting scanner, with ground truth and device byte streams; along a
// trajectory (--trajectory, --path), one sweep per pose with the poses and a drifting odometry.
#include "command.h"
#include "output_paths.h"
#include "progress.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/sim/device_streams.h>
#include <roomscan/sim/random_walk.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

namespace roomscan::apps {

namespace {

struct SimulateOptions
{
  std::string scene = "office";
  std::string scanner = "lms200";
  std::string pose;
  std::string out, gt_labels, gt_planes, record;
  std::string gt_shapes, gt_shape_labels; ///< ground truth of the cylinders and boxes, and of every point
  int sweeps = 1;
  int orientation_seed = -1;
  bool keep_partial = false;
  bool quiet = false;
  VirtualTiltScanner::Params params;
  // Trajectories: --trajectory FILE or --path N (a random walk), both into the directory -o.
  std::string trajectory;
  int path = -1; ///< stops of the random walk; -1: no --path
  std::string odometry_noise;
  RandomWalkParams walk;
};

constexpr double kDeg = M_PI / 180.0;
/** A --trajectory pose may be tilted this much [rad] (rounding); it is simulated upright. */
constexpr double kTrajectoryUprightTolerance = 1e-3;

/** "stem.ext" -> "stem_0003.ext" when there are several sweeps. */
std::string
numbered(const std::string& path, int k, int n)
{
  if (n <= 1 || path.empty())
    return path;
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  char buf[16];
  std::snprintf(buf, sizeof(buf), "_%04d", k);
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return path + buf;
  return path.substr(0, dot) + buf + path.substr(dot);
}

nlohmann::json
groundTruthJson(const std::vector<GroundTruthPlane>& planes)
{
  nlohmann::json list = nlohmann::json::array();
  for (const auto& g : planes)
    list.push_back({{"id", g.id},
                    {"name", g.name},
                    {"class", toString(g.label)},
                    {"normal", {g.normal.x(), g.normal.y(), g.normal.z()}},
                    {"d", g.d},
                    {"points", g.points},
                    {"cells", g.cells},
                    {"significant", g.significant}});
  return {{"planes", list}};
}

/** Maps the points of a simulated sweep into the scene: the scanner's pose times the inverse of the motion the sweep
  * carries in its sensor origin and orientation (transformSweep), as VirtualTiltScanner::groundTruth does. */
Eigen::Isometry3d
sweepToScene(const Scene& scene, const VirtualTiltScanner::Params& params, const SimulatedSweep& sweep)
{
  const Eigen::Vector3d position = params.position.allFinite() ? params.position : scene.defaultPosition();
  const double yaw = std::isfinite(params.yaw_deg) ? params.yaw_deg * kDeg : scene.defaultYaw();
  const Eigen::Isometry3d pose = Eigen::Translation3d(position) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d sensor = Eigen::Translation3d(sweep.cloud.sensor_origin_.head<3>().cast<double>()) *
                                   sweep.cloud.sensor_orientation_.cast<double>();
  return pose * sensor.inverse();
}

nlohmann::json
vectorJson(const Eigen::Vector3d& v)
{
  return {v.x(), v.y(), v.z()};
}

/** Per point of a sweep: 1000 + the cylinder's index for a cylinder's side, 2000 + the box's index for a box's
  * face, -1 for anything else (the cylinder numbers follow `roomscan extract --shape-labels`). */
std::vector<int>
shapeLabels(const Scene& scene, const SimulatedSweep& sweep)
{
  std::vector<int> labels(sweep.faces.size(), -1);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int f = sweep.faces[i];
    if (f < 0)
      continue;
    const int c = scene.cylinderOfFace(f);
    const int b = scene.boxOfFace(f);
    if (c >= 0 && scene.solids().cylinders[c].side_face == f)
      labels[i] = 1000 + c;
    else if (b >= 0)
      labels[i] = 2000 + b;
  }
  return labels;
}

/** The cylinders and boxes of the scene in the sweep's frame, with the points of the sweep on each. */
nlohmann::json
groundTruthShapesJson(const Scene& scene, const VirtualTiltScanner::Params& params, const SimulatedSweep& sweep)
{
  const SceneSolids solids = scene.solidsInFrame(sweepToScene(scene, params, sweep));
  const std::vector<int> labels = shapeLabels(scene, sweep);
  std::vector<std::size_t> cylinder_points(solids.cylinders.size(), 0), box_points(solids.boxes.size(), 0);
  for (const int l : labels) {
    if (l >= 2000)
      ++box_points[l - 2000];
    else if (l >= 1000)
      ++cylinder_points[l - 1000];
  }
  nlohmann::json cylinders = nlohmann::json::array(), boxes = nlohmann::json::array();
  for (std::size_t k = 0; k < solids.cylinders.size(); ++k) {
    const SceneCylinder& c = solids.cylinders[k];
    cylinders.push_back({{"id", k},
                         {"name", c.id},
                         {"axis_point", vectorJson(c.base)},
                         {"axis", vectorJson(c.axis)},
                         {"radius", c.radius},
                         {"extent", {0.0, c.height}},
                         {"points", cylinder_points[k]}});
  }
  for (std::size_t k = 0; k < solids.boxes.size(); ++k) {
    const SceneBox& b = solids.boxes[k];
    const Eigen::Matrix3d rows = b.axes.transpose();
    boxes.push_back({{"id", k},
                     {"name", b.id},
                     {"center", vectorJson(b.center)},
                     {"size", vectorJson(b.size)},
                     {"axes", {vectorJson(rows.row(0)), vectorJson(rows.row(1)), vectorJson(rows.row(2))}},
                     {"points", box_points[k]}});
  }
  return {{"cylinders", cylinders}, {"boxes", boxes}};
}

/** The output files of a trajectory run in DIR: per sweep the cloud and its ground truth, then the two TUM files. */
struct TrajectoryOutputs
{
  std::vector<std::string> cloud, labels, planes;
  std::string poses_gt, odometry;

  TrajectoryOutputs(const std::string& dir, std::size_t sweeps)
  {
    char stem[32];
    for (std::size_t k = 0; k < sweeps; ++k) {
      std::snprintf(stem, sizeof(stem), "/sweep_%04zu", k);
      cloud.push_back(dir + stem + ".pcd");
      labels.push_back(dir + stem + ".gt_labels.txt");
      planes.push_back(dir + stem + ".gt_planes.json");
    }
    poses_gt = dir + "/poses_gt.tum";
    odometry = dir + "/odometry.tum";
  }

  std::vector<std::string> all() const
  {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < cloud.size(); ++k)
      out.insert(out.end(), {cloud[k], labels[k], planes[k]});
    out.insert(out.end(), {poses_gt, odometry});
    return out;
  }
};

/** --odometry-noise FRACTION,DEG. */
OdometryNoise
parseOdometryNoise(const std::string& text)
{
  std::stringstream ss(text);
  OdometryNoise noise;
  char comma = 0;
  if (!(ss >> noise.translation_fraction >> comma >> noise.yaw_sigma_deg) || comma != ',' || !(ss >> std::ws).eof())
    throw std::invalid_argument("--odometry-noise must be FRACTION,DEG (e.g. 0.03,1), got '" + text + "'");
  noise.validate();
  return noise;
}

/** Refuses the options of a single-pose run that mean nothing along a trajectory. */
void
checkTrajectoryOptions(const SimulateOptions& o)
{
  if (!o.trajectory.empty() && o.path != -1)
    throw std::invalid_argument("give --trajectory FILE or --path N, not both");
  if (o.path != -1 && o.path < 1)
    throw std::invalid_argument("--path must be >= 1 stop, got " + std::to_string(o.path));
  if (o.out.empty())
    throw std::invalid_argument("--trajectory and --path write a directory of sweeps: give -o DIR");
  std::string unused;
  const std::pair<bool, const char*> single[] = {{!o.pose.empty(), "--pose"},
                                                 {o.sweeps != 1, "--sweeps"},
                                                 {!o.gt_labels.empty(), "--gt-labels"},
                                                 {!o.gt_planes.empty(), "--gt-planes"},
                                                 {!o.gt_shapes.empty(), "--gt-shapes"},
                                                 {!o.gt_shape_labels.empty(), "--gt-shape-labels"},
                                                 {o.orientation_seed >= 0, "--random-orientation"},
                                                 {!o.record.empty(), "--record"},
                                                 {o.keep_partial, "--keep-partial"}};
  for (const auto& [given, name] : single)
    if (given)
      unused += std::string(unused.empty() ? "" : ", ") + name;
  if (!unused.empty())
    throw std::invalid_argument(unused + ": not with --trajectory or --path (one sweep per pose, its ground truth "
                                         "in -o DIR)");
}

/** The scanner poses in the scene frame: read from --trajectory (upright within the tolerance, then simulated
  * upright) or the random walk of --path from the scene's default pose.
  */
Trajectory
scenePoses(const SimulateOptions& o, const Scene& scene)
{
  if (o.path != -1) {
    const Eigen::Isometry3d start =
      Eigen::Translation3d(scene.defaultPosition()) * Eigen::AngleAxisd(scene.defaultYaw(), Eigen::Vector3d::UnitZ());
    return randomWalk(scene, start, o.path, o.params.seed, o.walk);
  }
  Trajectory poses = readTum(o.trajectory);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    auto& p = poses[k];
    if (!isUpright(p.pose, kTrajectoryUprightTolerance)) {
      const Eigen::Vector3d z = p.pose.linear().col(2);
      std::ostringstream s;
      s << "'" << o.trajectory << "' line " << p.line << ": pose " << k << " is tilted by "
        << std::atan2(z.head<2>().norm(), z.z()) / kDeg
        << " deg; the simulated scanner stands upright (rotations about z only)";
      throw DataError(s.str());
    }
    p.pose =
      Eigen::Translation3d(p.pose.translation()) * Eigen::AngleAxisd(headingOf(p.pose), Eigen::Vector3d::UnitZ());
  }
  return poses;
}

/** --trajectory FILE / --path N: one full sweep per pose into -o DIR, with ground truth, poses_gt.tum (each sweep's
  * pose in the frame of sweep 0) and odometry.tum (the same with drift). Everything that can fail on the input
  * fails before DIR is created.
  */
int
runTrajectory(SimulateOptions& o)
{
  checkTrajectoryOptions(o);
  o.params.scanner = ScannerModel::preset(o.scanner);
  o.params.validate();
  o.walk.validate();
  const OdometryNoise noise = parseOdometryNoise(o.odometry_noise);
  const Scene scene = Scene::load(o.scene);
  const Trajectory poses = scenePoses(o, scene);
  std::vector<VirtualTiltScanner> scanners;
  Trajectory simulated = poses; // the poses as the scanners stand (degrees and back), stamped 0, 1, ...
  for (std::size_t k = 0; k < poses.size(); ++k) {
    VirtualTiltScanner::Params p = o.params;
    p.placeAt(poses[k].pose);
    p.seed = sweepSeed(o.params.seed, k);
    try {
      scanners.emplace_back(scene, p);
    } catch (const DataError& e) {
      const std::string where = o.trajectory.empty() ? "pose " + std::to_string(k)
                                                     : "'" + o.trajectory + "' line " + std::to_string(poses[k].line) +
                                                         ": pose " + std::to_string(k);
      throw DataError(where + ": " + describe(e));
    }
    simulated[k].stamp = static_cast<double>(k);
    simulated[k].pose = p.standingPose();
  }
  const Trajectory truth = relativeToFirst(simulated);
  const Trajectory odometry = simulateOdometry(simulated, noise, o.params.seed);

  const TrajectoryOutputs out(o.out, poses.size());
  std::error_code ec;
  const bool created = std::filesystem::create_directories(o.out, ec);
  if (ec)
    throw IOError("cannot create directory '" + o.out + "': " + ec.message());
  try {
    std::vector<std::string> inputs;
    if (!o.trajectory.empty())
      inputs.push_back(o.trajectory);
    checkOutputs(out.all(), inputs, false);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < scanners.size(); ++k) {
      const std::vector<SimulatedSweep> sweep = scanners[k].simulate(1);
      const SimulatedSweep& s = sweep.front();
      std::vector<int> labels;
      std::vector<GroundTruthPlane> planes;
      scanners[k].groundTruth(s, labels, planes);
      savePCD(out.cloud[k], s.cloud);
      saveLabels(out.labels[k], labels);
      writeFileAtomic(out.planes[k], groundTruthJson(planes).dump(2) + "\n");
      if (!o.quiet) {
        std::size_t valid = 0, significant = 0;
        for (const auto& p : s.cloud)
          valid += std::isfinite(p.x) ? 1 : 0;
        for (const auto& g : planes)
          significant += g.significant ? 1 : 0;
        const Eigen::Vector3d x = truth[k].pose.translation();
        std::printf("sweep %zu at (%.3f, %.3f, %.3f) m, yaw %.2f deg from sweep 0: %zu valid points, %zu "
                    "significant ground-truth planes -> %s\n",
                    k, x.x(), x.y(), x.z(), headingOf(truth[k].pose) / kDeg, valid, significant, out.cloud[k].c_str());
      }
    }
    writeTum(out.poses_gt, truth);
    writeTum(out.odometry, odometry);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!o.quiet)
      std::printf("scene '%s', scanner %s, %zu sweep(s) simulated in %.1f ms; poses -> %s, odometry -> %s\n",
                  scene.name().c_str(), o.params.scanner.name.c_str(), scanners.size(), ms, out.poses_gt.c_str(),
                  out.odometry.c_str());
  } catch (...) {
    if (created)
      std::filesystem::remove_all(o.out, ec); // a failed run leaves no partial set behind
    throw;
  }
  return 0;
}

int
runSimulate(SimulateOptions& o)
{
  o.quiet = o.quiet || quiet();
  if (!o.trajectory.empty() || o.path != -1)
    return runTrajectory(o);
  o.params.scanner = ScannerModel::preset(o.scanner);
  if (!o.pose.empty()) {
    std::stringstream ss(o.pose);
    double v[4];
    char comma = ',';
    for (int k = 0; k < 4; ++k)
      if (!(ss >> v[k]) || (k < 3 && !(ss >> comma)) || comma != ',')
        throw std::invalid_argument("--pose must be x,y,z,yaw (metres, degrees), got '" + o.pose + "'");
    o.params.position = {v[0], v[1], v[2]};
    o.params.yaw_deg = v[3];
  }
  if (o.sweeps < 1)
    throw std::invalid_argument("--sweeps must be >= 1, got " + std::to_string(o.sweeps));
  o.params.validate();
  if (!o.record.empty() && o.scanner != "lms200")
    throw std::invalid_argument("--record writes LMS200 device streams only; --scanner is '" + o.scanner +
                                "' (use --scanner lms200)");
  const Scene scene = Scene::load(o.scene);
  const VirtualTiltScanner sim(scene, o.params);
  const auto t0 = std::chrono::steady_clock::now();
  auto sweeps = sim.simulate(o.sweeps, o.keep_partial);
  if (o.orientation_seed >= 0) {
    // A random rigid motion of the output (the extractor's grid then cuts the planes at arbitrary angles).
    std::mt19937 rng(static_cast<std::uint32_t>(o.orientation_seed));
    std::normal_distribution<float> n(0.0f, 1.0f);
    const Eigen::Isometry3f T =
      Eigen::Translation3f(5.0f * n(rng), 5.0f * n(rng), 5.0f * n(rng)) *
      Eigen::AngleAxisf(std::acos(-1.0f) * std::abs(n(rng)), Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized());
    std::vector<GroundTruthPlane> unused;
    for (auto& s : sweeps)
      transformSweep(T, s, unused);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const int n = static_cast<int>(sweeps.size());
  for (int k = 0; k < n; ++k) {
    const auto& s = sweeps[k];
    std::size_t valid = 0;
    for (const auto& p : s.cloud)
      valid += std::isfinite(p.x) ? 1 : 0;
    std::vector<int> labels;
    std::vector<GroundTruthPlane> planes;
    sim.groundTruth(s, labels, planes);
    std::size_t significant = 0;
    for (const auto& g : planes)
      significant += g.significant ? 1 : 0;
    if (!o.out.empty())
      savePCD(numbered(o.out, k, n), s.cloud);
    if (!o.gt_labels.empty())
      saveLabels(numbered(o.gt_labels, k, n), labels);
    if (!o.gt_planes.empty())
      writeFileAtomic(numbered(o.gt_planes, k, n), groundTruthJson(planes).dump(2) + "\n");
    if (!o.gt_shapes.empty())
      writeFileAtomic(numbered(o.gt_shapes, k, n), groundTruthShapesJson(scene, o.params, s).dump(2) + "\n");
    if (!o.gt_shape_labels.empty())
      saveLabels(numbered(o.gt_shape_labels, k, n), shapeLabels(scene, s));
    if (!o.quiet)
      std::printf("sweep %d%s: %u x %u beams, %zu valid points, %zu significant ground-truth planes%s%s\n", k,
                  s.partial ? " (partial)" : "", s.cloud.width, s.cloud.height, valid, significant,
                  o.out.empty() ? "" : " -> ", o.out.empty() ? "" : numbered(o.out, k, n).c_str());
  }
  if (!o.record.empty()) {
    DeviceStreamParams dp;
    dp.sweeps = o.sweeps;
    const DeviceStreams streams = makeDeviceStreams(sim, dp);
    writeDeviceRecording(streams, o.record);
    if (!o.quiet)
      std::printf("recorded %lld telegrams (%zu bytes) and %zu CAN frames -> %s/serial.bin, %s/can.log\n",
                  static_cast<long long>(streams.measurements), streams.serial.size(), streams.can.size(),
                  o.record.c_str(), o.record.c_str());
  }
  if (!o.quiet)
    std::printf("scene '%s', scanner %s, %d sweep(s) simulated in %.1f ms\n", scene.name().c_str(),
                o.params.scanner.name.c_str(), o.sweeps, ms);
  return 0;
}

} // namespace

Runner
addSimulate(CLI::App& sub)
{
  auto o = std::make_shared<SimulateOptions>();
  auto& p = o->params;
  sub.add_option("--scene", o->scene, "Built-in scene (office, corridor, hall) or a scene .json file")
    ->capture_default_str();
  sub.add_option("--scanner", o->scanner, "2D scanner preset: lms200, urg04lx, s300")->capture_default_str();
  sub.add_option("--seed", p.seed, "Noise seed (and with --path the walk's; sweep k's noise seed is derived from it)")
    ->capture_default_str();
  sub.add_option("--noise", p.noise_sigma, "Gaussian range noise sigma [m]")->capture_default_str();
  sub.add_option("--sweeps", o->sweeps, "Number of full sweeps")->capture_default_str();
  sub.add_option("--tilt-min", p.tilt_min_deg, "Lower sweep limit [deg]")->capture_default_str();
  sub.add_option("--tilt-max", p.tilt_max_deg, "Upper sweep limit [deg]")->capture_default_str();
  sub
    .add_option("--tilt-speed", p.tilt_speed_deg_s,
                "Tilt speed [deg/s] (rounded to whole encoder ticks per measurement)")
    ->capture_default_str();
  sub.add_option("--pose", o->pose, "Scanner pose x,y,z,yaw [m, m, m, deg] (default: the scene's)");
  sub.add_option("--mirror-offset", p.mirror_offset, "Mirror centre above the tilt axis [m]")->capture_default_str();
  sub.add_option("--threads", p.threads, "Ray-casting threads (0 = all cores)")->capture_default_str();
  sub.add_option("-o,--output", o->out,
                 "Write the sweep as a binary PCD (PointScan, organized); with --trajectory or --path the directory "
                 "of the sweeps");
  sub.add_option("--gt-labels", o->gt_labels, "Write the ground-truth plane id of every point (-1: none)");
  sub.add_option("--gt-planes", o->gt_planes, "Write the ground-truth planes as JSON");
  sub.add_option("--gt-shapes", o->gt_shapes,
                 "Write the ground-truth cylinders (axis_point, axis, radius, extent) and boxes (center, size, axes) "
                 "in the sweep's frame as JSON");
  sub.add_option("--gt-shape-labels", o->gt_shape_labels,
                 "Write per point 1000 + the ground-truth cylinder's id (its side), 2000 + the box's id, or -1");
  sub.add_option("--random-orientation", o->orientation_seed,
                 "Move the output by a random rotation and translation drawn from this seed (for evaluation)");
  sub.add_option("--record", o->record,
                 "Write the LMS200 serial stream and the tilt unit's CAN frames of the run to DIR/serial.bin and "
                 "DIR/can.log (lead-in included)");
  sub.add_flag("--keep-partial", o->keep_partial, "Also output the partial lead-in sweep");
  sub.add_option("--trajectory", o->trajectory,
                 "Simulate one sweep at each pose of this TUM file (lines 'index tx ty tz qx qy qz qw', or a "
                 "timestamp first; '#' comments): the scanner's tilt axis centre and heading in the scene frame, "
                 "upright. Writes DIR/sweep_NNNN.pcd, .gt_labels.txt, .gt_planes.json (each sweep in its own "
                 "sensor frame), DIR/poses_gt.tum (each pose in the frame of sweep 0, numbered by sweep) and "
                 "DIR/odometry.tum (the same "
                 "with drift) into -o DIR");
  {
    const RandomWalkParams& w = o->walk;
    std::ostringstream help;
    help << "Like --trajectory, along a random walk of N stops from the scene's scanner pose (--seed) through free "
            "space: each step drives "
         << w.step_min << "-" << w.step_max << " m and turns " << w.turn_min_deg << "-" << w.turn_max_deg
         << " deg (drive first or turn first)";
    sub.add_option("--path", o->path, help.str());
  }
  sub.add_option("--margin", o->walk.margin, "--path: least distance of the walk from walls and furniture [m]")
    ->capture_default_str();
  {
    const OdometryNoise noise;
    std::ostringstream def;
    def << noise.translation_fraction << "," << noise.yaw_sigma_deg;
    o->odometry_noise = def.str();
  }
  sub
    .add_option("--odometry-noise", o->odometry_noise,
                "Drift of odometry.tum per step: FRACTION,DEG (translation sigma = FRACTION x step length in x "
                "and y, heading sigma DEG)")
    ->capture_default_str();
  sub.add_flag("-q,--quiet", o->quiet, "Print nothing");
  return [o] { return runSimulate(*o); };
}

} // namespace roomscan::apps
