// SPDX-License-Identifier: BSD-3-Clause
// roomscan map: sweeps registered on their planes and fused into one map of plane landmarks (PlaneMap).
#include "command.h"
#include "output_paths.h"
#include "progress.h"
#include "up_options.h"
#include "viewpoint_option.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/mapping/plane_map.h>
#include <roomscan/sim/trajectory.h>

#include <pcl/common/transforms.h>
#include <pcl/conversions.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <unordered_map>

namespace roomscan::apps {

namespace {

struct MapOptions
{
  std::vector<std::string> sweeps;
  std::string out, odometry, up = "0,0,1";
  bool classify = false, quiet = false, force = false;
  int threads = 1;
  double map_voxel = 0.01;
};

/** The odometry, one pose per sweep, checked before any work: every number finite, at least one line per sweep. */
Trajectory
readOdometry(const std::string& path, std::size_t sweeps)
{
  Trajectory t = readTum(path); // DataError naming the line for a wrong column count or a bad quaternion
  for (const StampedPose& p : t)
    if (!std::isfinite(p.stamp) || !p.pose.matrix().allFinite())
      throw DataError("'" + path + "' line " + std::to_string(p.line) + ": a number is not finite (NaN or inf)");
  if (t.size() < sweeps)
    throw DataError("'" + path + "': " + std::to_string(t.size()) + " poses for " + std::to_string(sweeps) +
                    " sweeps (one line per sweep, in input order)");
  return t;
}

std::string
stemOf(const std::string& path)
{
  return std::filesystem::path(path).stem().string();
}

/** Voxel key of a point for the thinning of map.pcd. */
struct VoxelKey
{
  std::int64_t x, y, z;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VoxelHash
{
  std::size_t operator()(const VoxelKey& k) const
  {
    return std::hash<std::int64_t>()(k.x * 73856093 ^ k.y * 19349663 ^ k.z * 83492791);
  }
};

/** All registered sweeps in the map frame, the first point of each voxel kept (with its label, which an average
  * would blur; deterministic, in input order), or every point for voxel 0. */
class MapCloud
{
public:
  explicit MapCloud(double voxel) : voxel_(voxel)
  {
    seen_.reserve(std::size_t(1) << 20); // rehashing a growing map was most of the time per sweep
  }
  void add(const pcl::PointCloud<pcl::PointXYZ>& sweep, const Eigen::Isometry3d& pose, const std::vector<int>& labels)
  {
    const Eigen::Isometry3f t = pose.cast<float>();
    for (std::size_t i = 0; i < sweep.size(); ++i) {
      if (!std::isfinite(sweep[i].x) || !std::isfinite(sweep[i].y) || !std::isfinite(sweep[i].z))
        continue;
      const Eigen::Vector3f p = t * sweep[i].getVector3fMap();
      if (voxel_ > 0) {
        const VoxelKey key{std::int64_t(std::floor(p.x() / voxel_)), std::int64_t(std::floor(p.y() / voxel_)),
                           std::int64_t(std::floor(p.z() / voxel_))};
        if (!seen_.emplace(key, points_.size()).second)
          continue;
      }
      points_.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      labels_.push_back(labels[i]);
    }
  }
  /** Labels are the ids of their time: resolve them through the final map. */
  void save(const std::string& path, const PlaneMap& map)
  {
    for (int& l : labels_)
      l = map.resolve(l);
    points_.width = static_cast<std::uint32_t>(points_.size());
    points_.height = 1;
    pcl::PCLPointCloud2 blob, labelled;
    pcl::toPCLPointCloud2(points_, blob);
    withLabelFields(blob, labels_, labelled);
    savePCD(path, labelled);
  }

private:
  double voxel_;
  pcl::PointCloud<pcl::PointXYZ> points_;
  std::vector<int> labels_;
  std::unordered_map<VoxelKey, std::size_t, VoxelHash> seen_;
};

void
writeLabels(const std::string& path, const std::vector<int>& labels, const PlaneMap& map)
{
  std::string text;
  text.reserve(labels.size() * 3);
  for (int l : labels)
    text += std::to_string(map.resolve(l)) + "\n";
  writeFileAtomic(path, text);
}

nlohmann::json
mapDocument(const PlaneMap& map, const MapOptions& o, const std::vector<PlaneMapSweepResult>& results,
            const std::vector<double>& per_sweep, double total_ms)
{
  nlohmann::json doc = map.toJson();
  nlohmann::json inputs = nlohmann::json::array(), skipped = nlohmann::json::array(), stages = nlohmann::json::array();
  for (std::size_t k = 0; k < o.sweeps.size(); ++k) {
    inputs.push_back(o.sweeps[k]);
    stages.push_back(
      {{"extract", results[k].extract_ms}, {"register", results[k].register_ms}, {"update", results[k].update_ms}});
    if (!results[k].converged)
      skipped.push_back({{"sweep", k}, {"input", o.sweeps[k]}, {"reason", results[k].reason}});
  }
  doc["inputs"] = inputs;
  doc["skipped"] = skipped;
  doc["odometry"] = o.odometry.empty() ? nlohmann::json() : nlohmann::json(o.odometry);
  doc["timing_ms"] = {{"total", total_ms}, {"per_sweep", per_sweep}, {"per_sweep_stages", stages}};
  return doc;
}

std::string
shortest(double x)
{
  std::ostringstream s;
  s << x;
  return s.str();
}

int
runMap(MapOptions& o)
{
  o.quiet = o.quiet || quiet();
  if (o.threads < 0)
    throw std::invalid_argument("--threads must be >= 0 (0 = all cores), got " + std::to_string(o.threads));
  if (!(o.map_voxel >= 0) || !std::isfinite(o.map_voxel))
    throw std::invalid_argument("--map-voxel must be >= 0 m (0 keeps every point), got " + std::to_string(o.map_voxel));
  const UpOption up = parseUpOption(o.up);
  PlaneMapParams params;
  params.extraction.threads = o.threads;
  params.validate();
  // Everything that can fail on the input fails before the first sweep is read or DIR is touched.
  const Trajectory odometry = o.odometry.empty() ? Trajectory() : readOdometry(o.odometry, o.sweeps.size());
  if (std::filesystem::exists(o.out) && !o.force)
    throw std::invalid_argument("output directory '" + o.out + "' exists: give --force to write into it");
  std::vector<std::string> outputs{o.out + "/poses.tum", o.out + "/map.json", o.out + "/map.pcd"};
  for (const auto& s : o.sweeps)
    outputs.push_back(o.out + "/labels/" + stemOf(s) + ".txt");
  std::error_code ec;
  std::filesystem::create_directories(o.out + "/labels", ec);
  if (ec)
    throw IOError("cannot create directory '" + o.out + "/labels': " + ec.message());
  checkOutputs(outputs, o.sweeps, o.force); // also: two inputs of one stem would write one labels file

  const auto start = std::chrono::steady_clock::now();
  PlaneMap map(params);
  MapCloud cloud(o.map_voxel);
  std::vector<PlaneMapSweepResult> results;
  std::vector<double> per_sweep;
  std::optional<std::size_t> last; // the last registered input
  ProgressBar bar("map", o.quiet ? 0 : o.sweeps.size());
  for (std::size_t k = 0; k < o.sweeps.size(); ++k) {
    bar.update(k, o.sweeps[k]);
    const auto sweep = loadSensorCloud(o.sweeps[k], "file", false, true).cloud;
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<Eigen::Isometry3d> guess;
    if (!odometry.empty() && last)
      guess = *map.getPose(int(*last)) * odometry[*last].pose.inverse() * odometry[k].pose;
    PlaneMapSweepResult r = map.addSweep(*sweep, guess);
    if (r.converged) {
      last = k;
      cloud.add(*sweep, r.pose, r.labels);
    } else if (!o.quiet) {
      bar.finish();
      std::fprintf(stderr, "roomscan: skipping '%s': %s\n", printable(o.sweeps[k]).c_str(), r.reason.c_str());
    }
    per_sweep.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    results.push_back(std::move(r));
  }
  bar.finish();
  if (o.classify)
    map.classify(up.up, up.automatic);

  // Outputs: poses (final, after every optimization), labels (ids resolved through every merge), map, cloud.
  Trajectory poses;
  for (std::size_t k = 0; k < o.sweeps.size(); ++k)
    if (const auto pose = map.getPose(int(k)))
      poses.push_back({double(k), *pose, 0});
  writeTum(o.out + "/poses.tum", poses);
  for (std::size_t k = 0; k < o.sweeps.size(); ++k)
    writeLabels(o.out + "/labels/" + stemOf(o.sweeps[k]) + ".txt", results[k].labels, map);
  cloud.save(o.out + "/map.pcd", map);
  const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  writeFileAtomic(o.out + "/map.json", mapDocument(map, o, results, per_sweep, total_ms).dump(1) + "\n");
  if (!o.quiet)
    std::printf("%zu of %zu sweeps mapped, %zu planes, %d optimizations, %.1f ms\n", poses.size(), o.sweeps.size(),
                map.getPlanes().size(), map.getStats().optimizations, total_ms);
  return poses.empty() ? 1 : 0;
}

} // namespace

Runner
addMap(CLI::App& sub)
{
  auto o = std::make_shared<MapOptions>();
  const PlaneMapParams defaults;
  sub.add_option("sweeps", o->sweeps, "The sweeps in the order they were taken (PCD, PLY or text; sensor frames)")
    ->required();
  sub.add_option("-o,--output", o->out, "Output directory: poses.tum, map.json, map.pcd, labels/<stem>.txt")
    ->required();
  sub.add_option("--odometry", o->odometry,
                 "TUM file, one pose per sweep in input order: the guess of each step (without it, each sweep is "
                 "searched within " +
                   shortest(defaults.max_step_translation) + " m / " + shortest(defaults.max_step_rotation_deg) +
                   " deg of the last pose)");
  sub.add_flag("--classify", o->classify, "Classify the map planes (floor, ceiling, wall, door, table, ...)");
  sub.add_option("--up", o->up, "Up in the map frame for --classify: x,y,z or auto")->capture_default_str();
  sub.add_option("--threads", o->threads, "Plane extraction threads (0 = all cores); the output does not depend on it")
    ->capture_default_str();
  sub.add_option("--map-voxel", o->map_voxel, "Thin map.pcd to one point per voxel of this edge [m]; 0 keeps all")
    ->capture_default_str();
  sub.add_flag("--force", o->force, "Write into an existing output directory");
  sub.add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  return [o] { return runMap(*o); };
}

} // namespace roomscan::apps
