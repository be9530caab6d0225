// SPDX-License-Identifier: BSD-3-Clause
// roomscan simulate: sweeps of the virtual tilting scanner, with ground truth and device byte streams.
#include "command.h"

#include <roomscan/cloud_io.h>
#include <roomscan/sim/device_streams.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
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
  int sweeps = 1;
  int orientation_seed = -1;
  bool keep_partial = false;
  bool quiet = false;
  VirtualTiltScanner::Params params;
};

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

int
runSimulate(SimulateOptions& o)
{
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
  sub.add_option("--seed", p.seed, "Noise seed")->capture_default_str();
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
  sub.add_option("-o,--output", o->out, "Write the sweep as a binary PCD (PointScan, organized)");
  sub.add_option("--gt-labels", o->gt_labels, "Write the ground-truth plane id of every point (-1: none)");
  sub.add_option("--gt-planes", o->gt_planes, "Write the ground-truth planes as JSON");
  sub.add_option("--random-orientation", o->orientation_seed,
                 "Move the output by a random rotation and translation drawn from this seed (for evaluation)");
  sub.add_option("--record", o->record,
                 "Write the LMS200 serial stream and the tilt unit's CAN frames of the run to DIR/serial.bin and "
                 "DIR/can.log (lead-in included)");
  sub.add_flag("--keep-partial", o->keep_partial, "Also output the partial lead-in sweep");
  sub.add_flag("-q,--quiet", o->quiet, "Print nothing");
  return [o] { return runSimulate(*o); };
}

} // namespace roomscan::apps
