// SPDX-License-Identifier: BSD-3-Clause
// roomscan map: sweeps registered on their planes and fused into one map of plane landmarks (PlaneMap).
#include "acquisition.h"
#include "command.h"
#include "output_paths.h"
#include "progress.h"
#include "viewpoint_option.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/mapping/plane_map.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/up_direction.h>

#include <pcl/common/io.h>
#include <pcl/common/transforms.h>
#include <pcl/conversions.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

namespace roomscan::apps {

namespace {

struct MapOptions
{
  std::vector<std::string> sweeps;
  std::string out, odometry, recording, up = "0,0,1";
  TiltScannerGrabber::Params grabber; ///< --recording: the assembler's options
  bool classify = false, quiet = false, force = false;
  bool shapes = false; ///< --shapes: cylinder landmarks, and with --classify cuboids of the map planes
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

/** All registered sweeps in the map frame, the first point of each voxel kept (with its labels, which an average
  * would blur; deterministic, in input order), or every point for voxel 0. With shapes each point also keeps the
  * map cylinder it lies on, saved as an int32 field `cylinder` (-1 none) beside the plane `label`. A kept point
  * whose plane is provisional (none, or one only its sweep saw yet) remembers its sweep and index there, to take the
  * label the final map gives it. */
class MapCloud
{
public:
  MapCloud(double voxel, bool shapes) : voxel_(voxel), shapes_(shapes)
  {
    seen_.reserve(std::size_t(1) << 20); // rehashing a growing map was most of the time per sweep
  }
  void add(std::size_t k, const pcl::PointCloud<pcl::PointXYZ>& sweep, const Eigen::Isometry3d& pose,
           const std::vector<int>& labels, const std::vector<int>& cylinder_labels,
           const std::vector<char>& provisional)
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
      if (provisional[i])
        unlabelled_.push_back({labels_.size(), k, i});
      points_.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      labels_.push_back(labels[i]);
      if (shapes_)
        cylinders_.push_back(i < cylinder_labels.size() ? cylinder_labels[i] : -1);
    }
  }
  /** Plane labels are the ids of their time: resolve them through the final map (cylinder ids never merge), and
    * take those of the provisional points from the sweeps' final labels. */
  void save(const std::string& path, const PlaneMap& map, const std::vector<PlaneMapSweepResult>& results)
  {
    for (const Unlabelled& u : unlabelled_)
      labels_[u.kept] = results[u.sweep].labels[u.index];
    for (int& l : labels_)
      l = map.resolve(l);
    points_.width = static_cast<std::uint32_t>(points_.size());
    points_.height = 1;
    pcl::PCLPointCloud2 blob, labelled;
    pcl::toPCLPointCloud2(points_, blob);
    withLabelFields(blob, labels_, labelled);
    if (shapes_) {
      pcl::PCLPointCloud2 with_cylinders;
      withIntField(labelled, "cylinder", cylinders_, with_cylinders);
      labelled = std::move(with_cylinders);
    }
    savePCD(path, labelled);
  }

private:
  struct Unlabelled
  {
    std::size_t kept, sweep, index; ///< in points_, and where it came from
  };
  double voxel_;
  bool shapes_;
  std::vector<Unlabelled> unlabelled_;
  std::vector<int> cylinders_;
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

/** Per point of one sweep, the map cylinder it lies on (-1 none). */
void
writeCylinderLabels(const std::string& path, const PlaneMapSweepResult& r)
{
  std::string text;
  text.reserve(r.labels.size() * 3);
  for (std::size_t i = 0; i < r.labels.size(); ++i)
    text += std::to_string(i < r.cylinder_labels.size() ? r.cylinder_labels[i] : -1) + "\n";
  writeFileAtomic(path, text);
}

/** The map document: PlaneMap::toJson(), the inputs in order, the sweeps skipped with their reasons, timing. */
nlohmann::json
mapDocument(const PlaneMap& map, const MapOptions& o, const std::vector<std::string>& inputs,
            const std::vector<PlaneMapSweepResult>& results, const std::vector<double>& per_sweep, double total_ms)
{
  nlohmann::json doc = map.toJson();
  nlohmann::json skipped = nlohmann::json::array(), stages = nlohmann::json::array();
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    stages.push_back(
      {{"extract", results[k].extract_ms}, {"register", results[k].register_ms}, {"update", results[k].update_ms}});
    if (!results[k].converged)
      skipped.push_back({{"sweep", k}, {"input", inputs[k]}, {"reason", results[k].reason}});
  }
  doc["inputs"] = inputs;
  doc["recording"] = o.recording.empty() ? nlohmann::json() : nlohmann::json(o.recording);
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

/** One run of `roomscan map`: each sweep registered and fused as it comes, in input order; the outputs once the
  * last one is in. Sweeps come from files or from a recording through the grabber. */
class MapRun
{
public:
  MapRun(const MapOptions& o, const PlaneMapParams& params, Trajectory odometry, std::size_t expected_sweeps)
    : o_(o),
      odometry_(std::move(odometry)),
      map_(params),
      cloud_(o.map_voxel, o.shapes),
      bar_("map", o.quiet ? 0 : expected_sweeps),
      start_(std::chrono::steady_clock::now())
  {}

  /** Sweep k = the number added before: registered (the odometry's step from the last registered sweep as the
    * guess), fused, its points kept for map.pcd. \param[in] stem names its labels file */
  void add(const std::string& input, const std::string& stem, const pcl::PointCloud<pcl::PointXYZ>& sweep)
  {
    const std::size_t k = inputs_.size();
    if (!odometry_.empty() && k >= odometry_.size())
      throw DataError("'" + o_.odometry + "': " + std::to_string(odometry_.size()) +
                      " poses, but the recording has more sweeps (one line per sweep, in order)");
    bar_.update(k, input);
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<Eigen::Isometry3d> guess;
    if (!odometry_.empty() && last_)
      guess = *map_.getPose(int(*last_)) * odometry_[*last_].pose.inverse() * odometry_[k].pose;
    PlaneMapSweepResult r = map_.addSweep(sweep, guess);
    if (r.converged) {
      last_ = k;
      const std::vector<char> provisional = provisionalPoints(k, r);
      cloud_.add(k, sweep, r.pose, r.labels, r.cylinder_labels, provisional);
      keepUnexplained(k, sweep, provisional);
    } else if (!o_.quiet) {
      bar_.finish();
      std::fprintf(stderr, "roomscan: skipping '%s': %s\n", printable(input).c_str(), r.reason.c_str());
    }
    per_sweep_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    results_.push_back(std::move(r));
    inputs_.push_back(input);
    stems_.push_back(stem);
  }

  /** Classifies (--classify), writes the outputs and prints the summary. \return the exit code: 1 when no sweep
    * could be mapped */
  int finish(const UpOption& up)
  {
    bar_.finish();
    if (o_.classify)
      map_.classify(up.up, up.automatic);
    // Poses and labels after every optimization and merge: labels are resolved through the final map.
    Trajectory poses;
    for (std::size_t k = 0; k < inputs_.size(); ++k)
      if (const auto pose = map_.getPose(int(k)))
        poses.push_back({double(k), *pose, 0});
    writeTum(o_.out + "/poses.tum", poses);
    labelUnexplained();
    for (std::size_t k = 0; k < inputs_.size(); ++k)
      writeLabels(o_.out + "/labels/" + stems_[k] + ".txt", results_[k].labels, map_);
    if (o_.shapes) // (cylinder ids never merge; a skipped sweep has none)
      for (std::size_t k = 0; k < inputs_.size(); ++k)
        writeCylinderLabels(o_.out + "/labels/" + stems_[k] + ".cylinders.txt", results_[k]);
    cloud_.save(o_.out + "/map.pcd", map_, results_);
    const double total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
    writeFileAtomic(o_.out + "/map.json",
                    mapDocument(map_, o_, inputs_, results_, per_sweep_, total_ms).dump(1) + "\n");
    if (!o_.quiet && o_.shapes)
      std::printf("%zu of %zu sweeps mapped, %zu planes, %zu cylinders, %zu cuboids, %d optimizations, %.1f ms\n",
                  poses.size(), inputs_.size(), map_.getPlanes().size(), map_.getCylinders().size(),
                  map_.getCuboids().size(), map_.getStats().optimizations, total_ms);
    else if (!o_.quiet)
      std::printf("%zu of %zu sweeps mapped, %zu planes, %d optimizations, %.1f ms\n", poses.size(), inputs_.size(),
                  map_.getPlanes().size(), map_.getStats().optimizations, total_ms);
    return poses.empty() ? 1 : 0;
  }

  std::size_t sweeps() const { return inputs_.size(); }

private:
  /** Per point of registered sweep k: whether it may end without a plane, for the final map to label: it has none,
    * or one that only this sweep observed so far (a later sweep may remove it,
    * PlaneMapParams::single_view_contradiction). */
  std::vector<char> provisionalPoints(std::size_t k, const PlaneMapSweepResult& r) const
  {
    std::set<int> single_view;
    for (const MapPlane& m : map_.getPlanes())
      if (m.sweeps == std::vector<int>{static_cast<int>(k)})
        single_view.insert(m.id);
    std::vector<char> out(r.labels.size());
    for (std::size_t i = 0; i < r.labels.size(); ++i)
      out[i] = r.labels[i] < 0 || single_view.count(r.labels[i]) ? 1 : 0;
    return out;
  }

  /** The provisional points of a registered sweep (sensor frame), for labelUnexplained(). */
  void keepUnexplained(std::size_t k, const pcl::PointCloud<pcl::PointXYZ>& sweep, const std::vector<char>& provisional)
  {
    Unexplained& u = unexplained_[k];
    for (std::size_t i = 0; i < sweep.size(); ++i)
      if (provisional[i] && sweep[i].getVector3fMap().allFinite()) {
        u.indices.push_back(i);
        u.points.push_back(sweep[i].getVector3fMap());
      }
  }

  /** Their labels against the final map (PlaneMap::finalLabels): those that end without a plane get the one the final
    * map gives them, so a jamb first mapped from a later sweep labels the jamb's points of the earlier ones too. */
  void labelUnexplained()
  {
    for (auto& [k, u] : unexplained_) {
      std::vector<int> labels;
      for (const std::size_t i : u.indices)
        labels.push_back(results_[k].labels[i]);
      const std::vector<int> ids = map_.finalLabels(u.points, labels, static_cast<int>(k));
      for (std::size_t j = 0; j < ids.size(); ++j)
        results_[k].labels[u.indices[j]] = ids[j];
    }
    unexplained_.clear();
  }

  const MapOptions& o_;
  Trajectory odometry_;
  PlaneMap map_;
  MapCloud cloud_;
  ProgressBar bar_;
  std::chrono::steady_clock::time_point start_;
  std::vector<std::string> inputs_, stems_;
  std::vector<PlaneMapSweepResult> results_;
  std::vector<double> per_sweep_;
  std::optional<std::size_t> last_; // the last registered sweep
  struct Unexplained
  {
    std::vector<std::size_t> indices;    ///< in the sweep
    std::vector<Eigen::Vector3f> points; ///< sensor frame
  };
  std::map<std::size_t, Unexplained> unexplained_; ///< by sweep
};

/** The sweeps of a recording as the grabber assembles them, each handed to the map as it comes; its labels file is
  * labels/sweep_NNNN.txt, for the points of DIR/sweep_NNNN.pcd that `roomscan replay` writes. */
class RecordingToMap : public SweepConsumer
{
public:
  explicit RecordingToMap(MapRun& run) : run_(run) {}
  void consume(const pcl::PointCloud<PointScan>::ConstPtr& sweep) override
  {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "sweep_%04zu", run_.sweeps());
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::copyPointCloud(*sweep, xyz);
    run_.add(stem, stem, xyz);
  }
  std::size_t consumed() const override { return run_.sweeps(); }

private:
  MapRun& run_;
};

/** DIR and DIR/labels, created after checking that DIR may be written (--force) and that no output replaces an
  * input. A run that fails removes DIR again when it made it, so a failure leaves no partial map behind. */
class OutputDirectory
{
public:
  OutputDirectory(const MapOptions& o, std::vector<std::string> outputs, const std::vector<std::string>& inputs)
    : dir_(o.out)
  {
    if (std::filesystem::exists(o.out) && !o.force)
      throw std::invalid_argument("output directory '" + o.out + "' exists: give --force to write into it");
    created_ = !std::filesystem::exists(o.out);
    outputs.insert(outputs.end(), {o.out + "/poses.tum", o.out + "/map.json", o.out + "/map.pcd"});
    std::error_code ec;
    std::filesystem::create_directories(o.out + "/labels", ec);
    if (ec)
      throw IOError("cannot create directory '" + o.out + "/labels': " + ec.message());
    try {
      checkOutputs(outputs, inputs, o.force); // also: two inputs of one stem would write one labels file
    } catch (...) {
      removeIfCreated();
      throw;
    }
  }
  ~OutputDirectory()
  {
    if (!kept_)
      removeIfCreated();
  }
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  /** The run wrote its outputs: keep them. */
  void keep() { kept_ = true; }

private:
  void removeIfCreated() const
  {
    std::error_code ec;
    if (created_)
      std::filesystem::remove_all(dir_, ec);
  }

  std::string dir_;
  bool created_ = false, kept_ = false;
};

int
runMap(MapOptions& o)
{
  o.quiet = o.quiet || quiet();
  if (o.threads < 0)
    throw std::invalid_argument("--threads must be >= 0 (0 = all cores), got " + std::to_string(o.threads));
  if (!(o.map_voxel >= 0) || !std::isfinite(o.map_voxel))
    throw std::invalid_argument("--map-voxel must be >= 0 m (0 keeps every point), got " + std::to_string(o.map_voxel));
  if (o.sweeps.empty() == o.recording.empty())
    throw std::invalid_argument(o.sweeps.empty() ? "map needs SWEEP files or --recording DIR"
                                                 : "give SWEEP files or --recording DIR, not both");
  const UpOption up = parseUpOption(o.up);
  PlaneMapParams params;
  params.extraction.threads = o.threads;
  params.shapes = o.shapes;
  params.cylinders.up = up.automatic ? Eigen::Vector3f::Zero() : up.up; // (unknown: any axis is searched)
  params.validate();
  o.grabber.validate();
  // Everything that can fail on the input fails before the first sweep is read or DIR is touched.
  const Trajectory odometry = o.odometry.empty() ? Trajectory() : readOdometry(o.odometry, o.sweeps.size());

  if (!o.recording.empty()) {
    const std::string serial = o.recording + "/serial.bin", can = o.recording + "/can.log";
    auto grabber = TiltScannerGrabber::fromRecording(serial, can, o.grabber); // IOError for a missing file
    OutputDirectory dir(o, {}, {serial, can});
    MapRun run(o, params, odometry, 0);
    RecordingToMap consumer(run);
    acquireSweeps(*grabber, consumer);
    const int code = run.finish(up);
    dir.keep();
    return code;
  }
  std::vector<std::string> labels;
  for (const auto& s : o.sweeps)
    labels.push_back(o.out + "/labels/" + stemOf(s) + ".txt");
  if (o.shapes)
    for (const auto& s : o.sweeps)
      labels.push_back(o.out + "/labels/" + stemOf(s) + ".cylinders.txt");
  OutputDirectory dir(o, labels, o.sweeps);
  MapRun run(o, params, odometry, o.sweeps.size());
  for (const auto& input : o.sweeps)
    run.add(input, stemOf(input), *loadSensorCloud(input, "file", false, true).cloud);
  const int code = run.finish(up);
  dir.keep();
  return code;
}

} // namespace

Runner
addMap(CLI::App& sub)
{
  auto o = std::make_shared<MapOptions>();
  const PlaneMapParams defaults;
  sub.add_option("sweeps", o->sweeps, "The sweeps in the order they were taken (PCD, PLY or text; sensor frames)");
  sub.add_option("--recording", o->recording,
                 "Instead of SWEEP files: the sweeps of a device recording DIR (serial.bin and can.log, as `roomscan "
                 "simulate --record` or `roomscan record` write them) through the grabber; labels/sweep_NNNN.txt "
                 "number them as `roomscan replay` does");
  addAssemblerOptions(sub, o->grabber);
  sub.add_option("-o,--output", o->out, "Output directory: poses.tum, map.json, map.pcd, labels/<stem>.txt")
    ->required();
  sub.add_option("--odometry", o->odometry,
                 "TUM file, one pose per sweep in input order: the guess of each step (without it, each sweep is "
                 "searched within " +
                   shortest(defaults.max_step_translation) + " m, " + shortest(defaults.max_step_rotation_deg) +
                   " deg and " + shortest(defaults.max_step_height) + " m up or down of the last pose)");
  sub.add_flag("--classify", o->classify, "Classify the map planes (floor, ceiling, wall, door, table, ...)");
  sub.add_flag("--shapes", o->shapes,
               "Cylinder landmarks too (each sweep's cylinders fused across sweeps), and with --classify the cuboids "
               "of the map planes: map.json's cylinders and cuboids, labels/<stem>.cylinders.txt (per point the map "
               "cylinder id, -1 none)");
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
