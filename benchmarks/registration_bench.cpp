// SPDX-License-Identifier: BSD-3-Clause
// roomscan_bench --registration: the consecutive pairs of seeded random walks in the three built-in scenes, each
// registered by roomscan (with the odometry guess and without a guess) and by PCL's GICP, ICP with normals and NDT
// (with the guess), all in one single-threaded run; one table of errors against the simulator's truth and times.
#include "registration_bench.h"
#include "bench_timing.h"
#include "registration_peers.h"
#include "registration_real.h"

#include <roomscan/registration/plane_registration_pcl.h>
#include <roomscan/sim/random_walk.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <Eigen/Eigenvalues>

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/filters/filter.h>

#include <sched.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace roomscan {
namespace bench {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::uint64_t kWalkSeed = 19;    // the random walks (one per scene, the same at both noise levels)
constexpr std::uint64_t kOdometrySeed = 5; // the odometry drift
constexpr double kWithinDeg = 0.5;         // the "within 0.5 deg and 2 cm"
constexpr double kWithinM = 0.02;
constexpr std::size_t kSharedFacePoints = 200; // PlaneRegistrationParams::min_plane_points

using ScanCloud = pcl::PointCloud<PointScan>;

/** One consecutive pair of a walk: sweep k (source) against sweep k-1 (target). */
struct Pair
{
  ScanCloud::Ptr source, target;
  XyzCloud::Ptr source_xyz, target_xyz; ///< NaN-free copies for the peers
  Eigen::Isometry3d truth, odometry;    ///< source pose in the target frame: true, and as odometry guesses it
  /** The planar scene faces both sweeps see (kSharedFacePoints points or more in each) have normals of three
    * directions, so the planes alone can fix all six degrees of freedom: the pairs a method without a guess can
    * be asked to register. Decided from the simulator's truth, not from any method's result. */
  bool planes_fix_pose = false;
};

/** Errors and times of one row of the table: errors of the converged pairs only (a failed pair returns its guess,
  * or the identity without one, which says nothing of the method's accuracy); every pair counts in "within". */
struct Stats
{
  std::vector<double> rot_deg, trans_mm, ms, total_ms;
  int pairs = 0, within = 0, failed = 0, wrong = 0; ///< wrong: converged, but not within 0.5 deg and 2 cm
  int fixed = 0, fixed_within = 0;                  ///< pairs whose shared faces fix the pose, and those within

  void add(const Eigen::Isometry3d& pose, const Pair& pair, bool converged, double ms_, double total)
  {
    const Eigen::Isometry3d& truth = pair.truth;
    const double r = Eigen::AngleAxisd(pose.linear().transpose() * truth.linear()).angle() / kDeg;
    const double t = (pose.translation() - truth.translation()).norm();
    const bool ok = converged && r <= kWithinDeg && t <= kWithinM;
    ++pairs;
    within += ok;
    fixed += pair.planes_fix_pose;
    fixed_within += pair.planes_fix_pose && ok;
    failed += !converged;
    wrong += converged && !ok;
    ms.push_back(ms_);
    total_ms.push_back(total);
    if (!converged)
      return;
    rot_deg.push_back(r);
    trans_mm.push_back(1000.0 * t);
  }
};

double
mean(const std::vector<double>& v)
{
  double s = 0;
  for (double x : v)
    s += x;
  return v.empty() ? 0.0 : s / double(v.size());
}

double
maxOf(const std::vector<double>& v)
{
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

/** Row key: scene, noise [m], guess ("odometry" or "none"), method. */
using Key = std::tuple<std::string, double, std::string, std::string>;

XyzCloud::Ptr
finiteXyz(const ScanCloud& cloud)
{
  auto xyz = std::make_shared<XyzCloud>();
  pcl::copyPointCloud(cloud, *xyz);
  xyz->is_dense = false;
  std::vector<int> kept;
  pcl::removeNaNFromPointCloud(*xyz, *xyz, kept);
  xyz->sensor_origin_ = cloud.sensor_origin_;
  return xyz;
}

/** Pair::planes_fix_pose from the truth labels of both sweeps: the planar faces with kSharedFacePoints points or
  * more in each, and whether their normals span three directions (the smallest eigenvalue of the sum of n n^T is
  * what a third direction 13 degrees out of the plane of the other two gives). */
bool
sharedFacesFixPose(const Scene& scene, const std::vector<int>& source, const std::vector<int>& target)
{
  std::vector<std::size_t> in_source(scene.faces().size(), 0), in_target(scene.faces().size(), 0);
  for (int f : source)
    if (f >= 0)
      ++in_source[std::size_t(f)];
  for (int f : target)
    if (f >= 0)
      ++in_target[std::size_t(f)];
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t f = 0; f < scene.faces().size(); ++f)
    if (scene.faces()[f].planar && in_source[f] >= kSharedFacePoints && in_target[f] >= kSharedFacePoints)
      scatter += scene.faces()[f].normal * scene.faces()[f].normal.transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues()[0] > 0.05;
}

/** The sweeps of a seeded random walk of `stops` stops in scene at range noise [m] and the odometry of the walk. */
std::vector<Pair>
walkPairs(const Scene& scene, double noise, int stops)
{
  const Eigen::Isometry3d start =
    Eigen::Translation3d(scene.defaultPosition()) * Eigen::AngleAxisd(scene.defaultYaw(), Eigen::Vector3d::UnitZ());
  const Trajectory walk = randomWalk(scene, start, stops, kWalkSeed);
  Trajectory poses = walk; // as the scanners stand: upright, the heading in degrees and back
  std::vector<ScanCloud::Ptr> sweeps;
  std::vector<std::vector<int>> faces; // the scene face of every point, -1 for none
  for (std::size_t k = 0; k < walk.size(); ++k) {
    VirtualTiltScanner::Params p;
    p.placeAt(walk[k].pose);
    p.noise_sigma = noise;
    p.seed = sweepSeed(kWalkSeed, k);
    p.threads = 1;
    const VirtualTiltScanner sim(scene, p);
    SimulatedSweep sweep = sim.simulate(1)[0];
    sweeps.push_back(std::make_shared<ScanCloud>(std::move(sweep.cloud)));
    faces.push_back(std::move(sweep.faces));
    poses[k].pose = p.standingPose();
  }
  const Trajectory odometry = simulateOdometry(poses, OdometryNoise(), kOdometrySeed);
  std::vector<Pair> pairs;
  for (std::size_t k = 1; k < sweeps.size(); ++k) {
    Pair pair;
    pair.source = sweeps[k];
    pair.target = sweeps[k - 1];
    pair.source_xyz = finiteXyz(*sweeps[k]);
    pair.target_xyz = finiteXyz(*sweeps[k - 1]);
    pair.truth = poses[k - 1].pose.inverse() * poses[k].pose;
    pair.odometry = odometry[k - 1].pose.inverse() * odometry[k].pose;
    pair.planes_fix_pose = sharedFacesFixPose(scene, faces[k], faces[k - 1]);
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

/** One roomscan registration: the pose (the final transformation, as align() gives it) and what it reported. */
struct RoomscanRun
{
  Eigen::Matrix4f matrix;
  PlaneRegistrationResult result;
  PlaneRegistrationTiming timing;
};

/** roomscan through its PCL face, a new object per pair: both extractions and registerPlanes() are timed. */
RoomscanRun
alignPair(const Pair& pair, const std::optional<Eigen::Isometry3d>& guess, int threads)
{
  PlaneRegistration<PointScan> reg;
  GridPlaneParams extraction;
  extraction.threads = threads;
  extraction.outline = OutlineType::hull; // as the PCL face extracts by default
  reg.setExtractionParams(extraction);
  reg.setIdentityIsGuess(guess.has_value());
  reg.setInputSource(pair.source);
  reg.setInputTarget(pair.target);
  ScanCloud aligned;
  reg.align(aligned, (guess ? *guess : Eigen::Isometry3d::Identity()).matrix().cast<float>());
  return {reg.getFinalTransformation(), reg.getResult(), reg.getTiming()};
}

/** The --registration-verbose lines of one run. */
void
printRun(const Pair& pair, const RoomscanRun& run, const char* label)
{
  Eigen::Isometry3d pose;
  pose.matrix() = run.matrix.cast<double>();
  const PlaneRegistrationResult& r = run.result;
  const PlaneRegistrationTiming& t = run.timing;
  const double rot = Eigen::AngleAxisd(pose.linear().transpose() * pair.truth.linear()).angle() / kDeg;
  const double mm = 1000.0 * (pose.translation() - pair.truth.translation()).norm();
  std::printf("  %s: %s %.4f deg %.2f mm, %d matched, explained %.2f, rms %.1f mm, %d rotations, %d hypotheses, "
              "register %.2f ms, extract %.1f + %.1f ms%s%s\n",
              label, r.converged ? "converged" : "FAILED", rot, mm, r.inlier_pairs, r.explained, 1000.0 * r.rms,
              r.rotations, r.hypotheses, t.register_planes, t.extract_source, t.extract_target,
              r.reason.empty() ? "" : ": ", r.reason.c_str());
  std::printf("    matched");
  for (const auto& [s, tt] : r.matched)
    std::printf(" %d-%d", s, tt);
  for (const auto& d : r.unconstrained_translation)
    std::printf(", free translation (%.2f %.2f %.2f)", d.x(), d.y(), d.z());
  for (const auto& d : r.unconstrained_rotation)
    std::printf(", free rotation (%.2f %.2f %.2f)", d.x(), d.y(), d.z());
  const Eigen::Vector3d dt = pose.translation() - pair.truth.translation();
  std::printf("; translation error (%.1f %.1f %.1f) mm, sigma (%.1f %.1f %.1f) mm\n", 1e3 * dt.x(), 1e3 * dt.y(),
              1e3 * dt.z(), 1e3 * std::sqrt(r.covariance(3, 3)), 1e3 * std::sqrt(r.covariance(4, 4)),
              1e3 * std::sqrt(r.covariance(5, 5)));
}

/** Runs roomscan on a pair with one extraction thread (timed, counted in stats) and again with two, which must give
  * the same bits; returns whether it did. */
bool
runRoomscan(const Pair& pair, const std::optional<Eigen::Isometry3d>& guess, Stats& stats, const char* label)
{
  const RoomscanRun run = alignPair(pair, guess, 1);
  Eigen::Isometry3d pose;
  pose.matrix() = run.matrix.cast<double>();
  const PlaneRegistrationTiming& t = run.timing;
  stats.add(pose, pair, run.result.converged, t.register_planes,
            t.extract_source + t.extract_target + t.register_planes);
  if (label != nullptr)
    printRun(pair, run, label);
  const RoomscanRun two = alignPair(pair, guess, 2);
  return two.result.converged == run.result.converged &&
         std::memcmp(two.matrix.data(), run.matrix.data(), sizeof(float) * 16) == 0;
}

/** The pairs of a walk the peers run on: `count` of them, evenly spread over the walk. */
std::vector<bool>
peerSubset(std::size_t pairs, int count)
{
  std::vector<bool> take(pairs, false);
  const std::size_t n = std::min<std::size_t>(pairs, std::size_t(std::max(count, 0)));
  for (std::size_t i = 0; i < n; ++i)
    take[i * pairs / n] = true;
  return take;
}

void
printTable(const std::map<Key, Stats>& rows, const std::vector<std::string>& scenes)
{
  std::printf("| scene | noise | guess | method | pairs | failed / wrong | rotation error mean / max [deg] | "
              "translation error mean / max [mm] | within 0.5 deg and 2 cm | of the pairs the planes fix | median time "
              "per pair [ms] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> methods = {"roomscan"};
  for (const auto& name : peerNames())
    methods.push_back(name);
  for (const auto& scene : scenes)
    for (double noise : {0.01, 0.03})
      for (const char* guess : {"odometry", "none"})
        for (const auto& method : methods) {
          const auto it = rows.find(Key{scene, noise, guess, method});
          if (it == rows.end())
            continue;
          const Stats& s = it->second;
          const auto roomscan = rows.find(Key{scene, noise, guess, "roomscan"});
          char time[96];
          if (method == "roomscan")
            std::snprintf(time, sizeof time, "register %.2f, total %.1f", median(s.ms), median(s.total_ms));
          else
            std::snprintf(time, sizeof time, "%.0f (%.0fx roomscan total)", median(s.ms),
                          median(s.ms) / median(roomscan->second.total_ms));
          std::printf("| %s | %.0f cm | %s | %s | %d | %d / %d | %.4f / %.4f | %.2f / %.2f | %d of %d (%.0f %%) | %d "
                      "of %d | %s |\n",
                      scene.c_str(), noise * 100.0, guess, method.c_str(), s.pairs, s.failed, s.wrong, mean(s.rot_deg),
                      maxOf(s.rot_deg), mean(s.trans_mm), maxOf(s.trans_mm), s.within, s.pairs,
                      100.0 * s.within / double(s.pairs), s.fixed_within, s.fixed, time);
        }
}

/** One thread: pinned to CPU 0 (the steadier of this VM's two) and OpenMP, where PCL uses it, held to one. */
void
singleThread()
{
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(0, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    std::printf("note: could not pin to CPU 0; running unpinned\n");
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
}

} // namespace

int
runRegistrationBench(const RegistrationBenchOptions& o)
{
  singleThread();
  const auto t0 = Clock::now();
  const PeerParams& peer = o.peer;
  std::printf("roomscan_bench --registration: random walks of %d stops (seed %llu) in each scene, odometry seed %llu "
              "(OdometryNoise defaults: 3 %% of each step, 1 deg); PCL peers on %d pair(s) per scene and noise, "
              "evenly spread; 1 thread\n\n",
              o.stops, static_cast<unsigned long long>(kWalkSeed), static_cast<unsigned long long>(kOdometrySeed),
              o.peer_pairs);
  const std::vector<std::string> scenes = {"office", "hall", "corridor"};
  std::map<Key, Stats> rows;
  int identical = 0, registrations = 0; // roomscan's poses with 2 extraction threads bit-identical to 1 thread's
  for (const auto& name : scenes) {
    const Scene scene = Scene::load(name);
    for (double noise : {0.01, 0.03}) {
      const std::vector<Pair> pairs = walkPairs(scene, noise, o.stops);
      const std::vector<bool> peers = peerSubset(pairs.size(), o.peer_pairs);
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (o.verbose)
          std::printf("%s %.0f cm, pair %zu%s:\n", name.c_str(), noise * 100.0, k,
                      pairs[k].planes_fix_pose ? "" : " (the shared faces leave a direction open)");
        identical += runRoomscan(pairs[k], pairs[k].odometry, rows[Key{name, noise, "odometry", "roomscan"}],
                                 o.verbose ? "odometry" : nullptr);
        identical +=
          runRoomscan(pairs[k], std::nullopt, rows[Key{name, noise, "none", "roomscan"}], o.verbose ? "none" : nullptr);
        registrations += 2;
        if (!peers[k])
          continue;
        for (int m = 0; m < int(peerNames().size()); ++m) {
          const PeerResult r = runPeer(m, pairs[k].source_xyz, pairs[k].target_xyz, pairs[k].odometry, peer);
          rows[Key{name, noise, "odometry", peerNames()[m]}].add(r.pose, pairs[k], r.converged, r.ms, r.ms);
        }
      }
    }
  }
  printTable(rows, scenes);
  std::printf("\nDeterminism: %d of %d roomscan registrations give the same pose bits with 2 extraction threads as "
              "with 1.\n",
              identical, registrations);
  std::printf("\nPeers: every cloud NaN-free and VoxelGrid-thinned to %.0f cm; GICP and ICP with normals: max "
              "correspondence %.2f m, %d iterations; ICP with normals: NormalEstimation k = %d, epsilon %g; NDT: "
              "resolution %.2f m, step %.2f, epsilon %g, %d iterations. Peer time = thinning + normals + align(). "
              "Peers need a guess: no \"none\" rows. Errors: of the converged pairs; failed = not converged "
              "(roomscan: \"cannot register\"), wrong = converged but not within 0.5 deg and 2 cm.\n",
              peer.voxel * 100, peer.max_correspondence, peer.icp_iterations, peer.normal_k, peer.icp_epsilon,
              peer.ndt_resolution, peer.ndt_step, peer.ndt_epsilon, peer.ndt_iterations);
  const int rc = runPclRooms(o.data_dir, o.out_dir);
  std::printf("\nwhole run: %.1f s\n", msSince(t0) / 1000.0);
  return rc;
}

int
registrationMain(int argc, char** argv)
{
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR); // the failures are counted in the table
  RegistrationBenchOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--registration")
      continue;
    if (a == "--registration-pairs" && i + 1 < argc)
      o.peer_pairs = std::atoi(argv[++i]);
    else if (a == "--registration-verbose")
      o.verbose = true;
    else if (a == "--registration-out" && i + 1 < argc)
      o.out_dir = argv[++i];
    else if (a == "--registration-data" && i + 1 < argc)
      o.data_dir = argv[++i];
    else if (a == "--registration-ndt" && i + 4 < argc) {
      o.peer.ndt_resolution = std::atof(argv[++i]);
      o.peer.ndt_step = std::atof(argv[++i]);
      o.peer.ndt_epsilon = std::atof(argv[++i]);
      o.peer.ndt_iterations = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: roomscan_bench --registration [--registration-pairs N] [--registration-out DIR] "
                           "[--registration-data DIR] [--registration-verbose]\n"
                           "       [--registration-ndt RESOLUTION STEP EPSILON ITERATIONS]\n");
      return 2;
    }
  }
  if (o.peer_pairs < 0) {
    std::fprintf(stderr, "--registration-pairs must be >= 0\n");
    return 2;
  }
  return runRegistrationBench(o);
}

} // namespace bench
} // namespace roomscan
