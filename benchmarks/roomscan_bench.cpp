// SPDX-License-Identifier: BSD-3-Clause
// Peer comparison: GridPlaneSegmentation against PCL's plane extractors on simulated ~96k-point sweeps.
//
// Usage: roomscan_bench [--quick] [--runs N] [--no-scale]
//        roomscan_bench --registration [--registration-pairs N] [--registration-out DIR] (registration_bench.h)
//        roomscan_bench --shapes [--runs N] [--seeds N] [--no-pcl] [--no-cgal] [--boxes] (shapes_bench.h)
// Everything runs in one process on the same sweeps: VirtualTiltScanner sweeps of the office, corridor and
// hall scenes, each moved into random orientations (transformSweep), at 1 cm and 3 cm range noise. Every
// method is timed on its own work only (cloud preparation such as NaN removal is done beforehand) and scored
// with SegComp (tolerance 0.8) against the simulator's ground-truth labels.
#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/segcomp.h>

#include "bench_timing.h"
#include "evaluation_sweeps.h"
#include "map_bench.h"
#include "registration_bench.h"
#include "shapes_bench.h"

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <new>
#include <random>
#include <string>
#include <vector>

// --- heap accounting: every operator new/delete of the process is counted (live and peak bytes) -----------
namespace {
std::atomic<std::size_t> g_live{0};
std::atomic<std::size_t> g_peak{0};

void*
countedAlloc(std::size_t size, std::size_t align)
{
  void* p = nullptr;
  if (align <= alignof(std::max_align_t))
    p = std::malloc(size ? size : 1);
  else if (posix_memalign(&p, align, size ? size : 1) != 0)
    p = nullptr;
  if (!p)
    throw std::bad_alloc();
  const std::size_t now = g_live.fetch_add(malloc_usable_size(p)) + malloc_usable_size(p);
  std::size_t peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
  return p;
}

void
countedFree(void* p)
{
  if (!p)
    return;
  g_live.fetch_sub(malloc_usable_size(p));
  std::free(p);
}
} // namespace

void*
operator new(std::size_t n)
{
  return countedAlloc(n, 0);
}
void*
operator new[](std::size_t n)
{
  return countedAlloc(n, 0);
}
void*
operator new(std::size_t n, std::align_val_t a)
{
  return countedAlloc(n, static_cast<std::size_t>(a));
}
void*
operator new[](std::size_t n, std::align_val_t a)
{
  return countedAlloc(n, static_cast<std::size_t>(a));
}
void*
operator new(std::size_t n, const std::nothrow_t&) noexcept
{
  try {
    return countedAlloc(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void*
operator new[](std::size_t n, const std::nothrow_t&) noexcept
{
  try {
    return countedAlloc(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void
operator delete(void* p) noexcept
{
  countedFree(p);
}
void
operator delete[](void* p) noexcept
{
  countedFree(p);
}
void
operator delete(void* p, std::size_t) noexcept
{
  countedFree(p);
}
void
operator delete[](void* p, std::size_t) noexcept
{
  countedFree(p);
}
void
operator delete(void* p, std::align_val_t) noexcept
{
  countedFree(p);
}
void
operator delete[](void* p, std::align_val_t) noexcept
{
  countedFree(p);
}
void
operator delete(void* p, std::size_t, std::align_val_t) noexcept
{
  countedFree(p);
}
void
operator delete[](void* p, std::size_t, std::align_val_t) noexcept
{
  countedFree(p);
}

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using roomscan::bench::Clock;
using roomscan::bench::median;
using roomscan::bench::msSince;

constexpr int kMinPlanePoints = 400; // PCL methods: smallest plane / cluster kept
constexpr int kMaxSacPlanes = 60;    // safety stop of the extract-and-remove loop

/** Parameters of the PCL peers (chosen by a small sweep on the --quick set, see the report). */
struct PeerParams
{
  double rg_smoothness_deg = 5.0;  ///< RegionGrowing smoothness threshold [deg]
  double rg_curvature = 1.0;       ///< RegionGrowing curvature threshold
  double omps_depth_change = 0.02; ///< IntegralImageNormalEstimation max depth change factor
  double omps_smoothing = 10.0;    ///< IntegralImageNormalEstimation normal smoothing size [pixels]
  double omps_angle_deg = 5.0;     ///< OrganizedMultiPlaneSegmentation angular threshold [deg]
  double omps_distance = 0.05;     ///< OrganizedMultiPlaneSegmentation distance threshold [m]
};
PeerParams g_peer;
bool g_verbose = false;
std::string g_dump_dir; // --dump DIR: write every sweep (PCD, ground-truth labels and plane names) there
std::vector<roomscan::GridPlaneTiming> g_stage_times; // roomscan, 1 thread: per run, printed with --verbose

/** Peak resident set since the last reset [kB] (VmHWM), -1 when unavailable. */
long
readStatusKb(const char* field)
{
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(field);
  while (std::getline(in, line))
    if (line.compare(0, n, field) == 0)
      return std::atol(line.c_str() + n + 1);
  return -1;
}

/** Releases free heap pages and resets the peak RSS to the current RSS; returns the current RSS [kB]. */
long
resetPeakRss()
{
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
  return readStatusKb("VmRSS:");
}

/** One benchmark input: the organized sweep, its finite points, and the ground truth. */
struct Sample
{
  std::string scene;
  double noise = 0.0;
  int pose = 0;
  Cloud::Ptr organized;     // width = beams, height = measurements, NaN for no return
  Cloud::Ptr dense;         // finite points only
  std::vector<int> to_full; // dense index -> organized index
  std::vector<int> gt;      // ground-truth label per organized point
};

/** The benchmark input of one sweep of the evaluation set (evaluation_sweeps.h). */
Sample
makeSample(roomscan::evaluation::Sweep&& e)
{
  roomscan::SimulatedSweep& sweep = e.sweep;
  const std::vector<roomscan::GroundTruthPlane>& planes = e.gt_planes;
  Sample s;
  s.scene = e.scene;
  s.noise = e.noise;
  s.pose = e.pose;
  s.gt = std::move(e.gt_labels);
  if (!g_dump_dir.empty()) { // the sweep as `roomscan simulate` writes it, for `roomscan extract` / `eval`
    char base[64];
    std::snprintf(base, sizeof(base), "/%s_%d_%.2f", s.scene.c_str(), s.pose, s.noise);
    const std::string stem = g_dump_dir + base;
    pcl::io::savePCDFileBinary(stem + ".pcd", sweep.cloud);
    std::ofstream gt(stem + ".gt");
    for (int l : s.gt)
      gt << l << "\n";
    std::ofstream js(stem + ".gt.json");
    js << "{\"planes\": [";
    for (std::size_t k = 0; k < planes.size(); ++k)
      js << (k ? ", " : "") << "{\"id\": " << planes[k].id << ", \"name\": \"" << planes[k].name
         << "\", \"points\": " << planes[k].points
         << ", \"significant\": " << (planes[k].significant ? "true" : "false") << "}";
    js << "]}\n";
  }
  s.organized = std::make_shared<Cloud>();
  pcl::copyPointCloud(sweep.cloud, *s.organized);
  s.dense = std::make_shared<Cloud>();
  s.dense->sensor_origin_ = s.organized->sensor_origin_;
  s.dense->sensor_orientation_ = s.organized->sensor_orientation_;
  for (std::size_t i = 0; i < s.organized->size(); ++i)
    if (pcl::isFinite((*s.organized)[i])) {
      s.dense->push_back((*s.organized)[i]);
      s.to_full.push_back(static_cast<int>(i));
    }
  return s;
}

/** A method: runs on the sample, returns its wall time [ms] and a label per organized point. */
using Method = std::function<double(const Sample&, std::vector<int>&)>;

/** Changes the default parameters (an ablation row); its name keeps the segmenters of different rows apart. */
struct Variant
{
  std::string name;
  std::function<void(roomscan::GridPlaneParams&)> change;
};

double
runRoomscan(const Sample& s, std::vector<int>& labels, int threads, bool fresh = false,
            const Variant* variant = nullptr, bool cold = false)
{
  // One segmenter per thread count (and variant), reused from sweep to sweep as a robot would (its buffers stay
  // allocated); `fresh` makes a new one per sweep.
  static std::map<std::pair<int, std::string>, roomscan::GridPlaneSegmentation<pcl::PointXYZ>> kept;
  roomscan::GridPlaneSegmentation<pcl::PointXYZ> new_one;
  roomscan::GridPlaneSegmentation<pcl::PointXYZ>& seg =
    fresh ? new_one : kept[{threads, variant ? variant->name : std::string()}];
  if (variant) { // (set up before the clock starts)
    roomscan::GridPlaneParams params;
    variant->change(params);
    seg.setParams(params);
  }
  if (cold) // the first call of a process: the heap's free pages go back to the system (touched again they fault)
    malloc_trim(0);
  const auto t0 = Clock::now();
  seg.setNumberOfThreads(threads);
  seg.setInputCloud(s.organized);
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  seg.segment(coefficients, inliers);
  const double ms = msSince(t0);
  if (threads == 1 && !variant && !cold)
    g_stage_times.push_back(seg.getTiming());
  labels.assign(s.organized->size(), -1);
  for (std::size_t k = 0; k < inliers.size(); ++k)
    for (auto i : inliers[k].indices)
      labels[i] = static_cast<int>(k);
  return ms;
}

/** The ablation rows: each of roomscan's additions to the paper's steps off in turn, then all of them off (grid, cell
  * RANSAC + PCA, region growing, small-region removal, the final trimmed refit, bounding boxes). */
const std::vector<Variant>&
ablationVariants()
{
  static const std::vector<Variant> variants = {
    {"without refinement", [](roomscan::GridPlaneParams& q) { q.refine = false; }},
    {"one refinement pass", [](roomscan::GridPlaneParams& q) { q.refine_passes = 1; }},
    {"without visibility merge", [](roomscan::GridPlaneParams& q) { q.visibility_merge = false; }},
    {"without noise adaptation", [](roomscan::GridPlaneParams& q) { q.adaptive_noise_factor = 0; }},
    {"without noise-band refit", [](roomscan::GridPlaneParams& q) { q.fit_noise_factor = 0; }},
    {"without narrow-cell fit", [](roomscan::GridPlaneParams& q) { q.fit_narrow_cells = false; }},
    {"without plane-gain test", [](roomscan::GridPlaneParams& q) { q.min_plane_gain = 0; }},
    {"without ray-noise bound", [](roomscan::GridPlaneParams& q) { q.ray_noise_factor = 0; }},
    {"with all eight off",
     [](roomscan::GridPlaneParams& q) {
       q.refine = false;
       q.visibility_merge = false;
       q.adaptive_noise_factor = 0;
       q.fit_noise_factor = 0;
       q.fit_narrow_cells = false;
       q.min_plane_gain = 0;
       q.ray_noise_factor = 0;
     }},
  };
  return variants;
}

/** The usual loop: fit the largest plane, label and remove its inliers, repeat while planes are large. */
double
runSac(const Sample& s, std::vector<int>& labels)
{
  std::vector<int> dense_label(s.dense->size(), -1);
  const auto t0 = Clock::now();
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setOptimizeCoefficients(true);
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(0.05);
  sac.setMaxIterations(1000);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  auto remaining = std::make_shared<Cloud>(*s.dense);
  std::vector<int> ids(s.dense->size()); // remaining index -> dense index
  for (std::size_t i = 0; i < ids.size(); ++i)
    ids[i] = static_cast<int>(i);
  auto inliers = std::make_shared<pcl::PointIndices>();
  pcl::ModelCoefficients coefficients;
  for (int plane = 0; plane < kMaxSacPlanes && remaining->size() >= static_cast<std::size_t>(kMinPlanePoints);
       ++plane) {
    sac.setInputCloud(remaining);
    sac.segment(*inliers, coefficients);
    if (inliers->indices.size() < static_cast<std::size_t>(kMinPlanePoints))
      break;
    std::vector<char> taken(remaining->size(), 0);
    for (auto i : inliers->indices) {
      dense_label[ids[i]] = plane;
      taken[i] = 1;
    }
    auto next = std::make_shared<Cloud>();
    extract.setInputCloud(remaining);
    extract.setIndices(inliers);
    extract.setNegative(true);
    extract.filter(*next);
    std::size_t k = 0;
    for (std::size_t i = 0; i < taken.size(); ++i)
      if (!taken[i])
        ids[k++] = ids[i];
    ids.resize(k);
    remaining = next;
  }
  const double ms = msSince(t0);
  labels.assign(s.organized->size(), -1);
  for (std::size_t i = 0; i < dense_label.size(); ++i)
    labels[s.to_full[i]] = dense_label[i];
  return ms;
}

/** Normals by NormalEstimation (k = 20), then RegionGrowing; the normal time is included. */
double
runRegionGrowing(const Sample& s, std::vector<int>& labels)
{
  const auto t0 = Clock::now();
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setSearchMethod(tree);
  ne.setInputCloud(s.dense);
  ne.setKSearch(20);
  ne.compute(*normals);
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
  rg.setMinClusterSize(kMinPlanePoints);
  rg.setMaxClusterSize(100000000);
  rg.setSearchMethod(tree);
  rg.setNumberOfNeighbours(30);
  rg.setInputCloud(s.dense);
  rg.setInputNormals(normals);
  rg.setSmoothnessThreshold(static_cast<float>(g_peer.rg_smoothness_deg * M_PI / 180.0));
  rg.setCurvatureThreshold(static_cast<float>(g_peer.rg_curvature));
  std::vector<pcl::PointIndices> clusters;
  rg.extract(clusters);
  const double ms = msSince(t0);
  labels.assign(s.organized->size(), -1);
  for (std::size_t k = 0; k < clusters.size(); ++k)
    for (auto i : clusters[k].indices)
      labels[s.to_full[i]] = static_cast<int>(k);
  return ms;
}

/** On the organized cloud: IntegralImageNormalEstimation, then OrganizedMultiPlaneSegmentation. */
double
runOrganized(const Sample& s, std::vector<int>& labels)
{
  const auto t0 = Clock::now();
  auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(static_cast<float>(g_peer.omps_depth_change));
  ne.setNormalSmoothingSize(static_cast<float>(g_peer.omps_smoothing));
  ne.setInputCloud(s.organized);
  ne.compute(*normals);
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(kMinPlanePoints);
  mps.setAngularThreshold(g_peer.omps_angle_deg * M_PI / 180.0);
  mps.setDistanceThreshold(g_peer.omps_distance);
  mps.setInputNormals(normals);
  mps.setInputCloud(s.organized);
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  mps.segment(coefficients, inliers);
  const double ms = msSince(t0);
  labels.assign(s.organized->size(), -1);
  for (std::size_t k = 0; k < inliers.size(); ++k)
    for (auto i : inliers[k].indices)
      labels[i] = static_cast<int>(k);
  return ms;
}

struct Row
{
  std::string name;
  Method run;
  int runs = 1;
};

struct Options
{
  bool quick = false;
  bool scale = true;
  bool ablation = false; // rows of roomscan with one of its additions to the paper's steps off, then all
  int runs = 0;          // 0 = default per method
  std::string only;      // run only the methods whose name contains this
};

void
printLoad()
{
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  std::printf("load average: %s %s %s\n", a.c_str(), b.c_str(), c.c_str());
}

/** Times every method on every sample of one noise level and prints the table. */
void
compare(const std::vector<Sample>& samples, const std::vector<Row>& rows)
{
  const roomscan::SegComp segcomp;
  std::printf("\nnoise %.0f cm: %zu sweeps (%s), mean %.0f finite points per sweep\n", samples[0].noise * 100,
              samples.size(), "office/corridor/hall x orientations", [&] {
                double n = 0;
                for (const auto& s : samples)
                  n += static_cast<double>(s.dense->size());
                return n / static_cast<double>(samples.size());
              }());
  std::printf("  %-44s %10s %10s %9s %7s %7s %7s %9s\n", "method", "median ms", "min ms", "x roomscan", "F1", "min F1",
              "planes", "angle deg");
  double reference = std::nan("");
  for (const auto& row : rows) {
    std::vector<double> times, f1s, angles;
    double planes = 0;
    for (const auto& s : samples) {
      std::vector<int> labels;
      for (int r = 0; r < row.runs; ++r)
        times.push_back(row.run(s, labels));
      const auto res = segcomp.compare(*s.organized, labels, s.gt);
      f1s.push_back(res.f1);
      if (std::isfinite(res.mean_angle_deg))
        angles.push_back(res.mean_angle_deg);
      planes += static_cast<double>(res.detected_regions);
      if (g_verbose)
        std::printf("    %-8s pose %d: F1 %.3f  gt %zu det %zu correct %zu over %zu under %zu missed %zu noise %zu "
                    "dontcare %zu\n",
                    s.scene.c_str(), s.pose, res.f1, res.ground_truth_regions, res.detected_regions, res.correct.size(),
                    res.over.size(), res.under.size(), res.missed.size(), res.noise.size(), res.dont_care.size());
    }
    const double med = median(times);
    if (std::isnan(reference))
      reference = med;
    double f1 = 0, angle = 0;
    for (double v : f1s)
      f1 += v;
    for (double v : angles)
      angle += v;
    std::printf("  %-44s %10.2f %10.2f %9.1fx %7.3f %7.3f %7.1f %9.2f\n", row.name.c_str(), med,
                *std::min_element(times.begin(), times.end()), med / reference, f1 / static_cast<double>(f1s.size()),
                *std::min_element(f1s.begin(), f1s.end()), planes / static_cast<double>(samples.size()),
                angles.empty() ? std::nan("") : angle / static_cast<double>(angles.size()));
    if (g_verbose && !g_stage_times.empty()) {
      std::printf("    stages, median ms:");
      for (auto [name, field] : {std::pair{"grid", &roomscan::GridPlaneTiming::grid},
                                 {"ransac", &roomscan::GridPlaneTiming::ransac},
                                 {"grow", &roomscan::GridPlaneTiming::grow},
                                 {"refine", &roomscan::GridPlaneTiming::refine},
                                 {"merge", &roomscan::GridPlaneTiming::merge},
                                 {"planes", &roomscan::GridPlaneTiming::planes},
                                 {"total", &roomscan::GridPlaneTiming::total}}) {
        std::vector<double> v;
        for (const auto& t : g_stage_times)
          v.push_back(t.*field);
        std::printf(" %s %.2f", name, median(v));
      }
      std::printf("\n");
      g_stage_times.clear();
    }
    std::fflush(stdout);
  }
}

/** Scale rows: roomscan alone on many sweeps laid out side by side (a 3D lattice, 25 m apart). */
void
scaleRows(const std::vector<roomscan::Scene>& scenes, const std::vector<std::size_t>& targets, int runs, bool ablation)
{
  std::printf("\nscale (roomscan, default params, 1 cm noise; copies of different sweeps 25 m apart, one sensor "
              "origin):\n");
  std::printf("  %-10s %12s %8s %10s %10s %10s %12s %12s %12s %10s\n", "threads", "points", "sweeps", "median ms",
              "min ms", "first ms", "cloud MB", "heap+ MB", "RSS+ MB", "RSS+/cloud");
  std::vector<Cloud> sweeps;
  for (std::size_t k = 0; k < 6; ++k) {
    roomscan::VirtualTiltScanner::Params p;
    p.noise_sigma = 0.01;
    p.seed = 1000 + k;
    const roomscan::VirtualTiltScanner sim(scenes[k % scenes.size()], p);
    Cloud c;
    pcl::copyPointCloud(sim.simulate(1)[0].cloud, c);
    sweeps.push_back(std::move(c));
  }
  for (std::size_t target : targets) {
    auto cloud = std::make_shared<Cloud>();
    cloud->reserve(target + sweeps[0].size());
    int copies = 0;
    while (cloud->size() < target) {
      const Cloud& src = sweeps[copies % sweeps.size()];
      const Eigen::Vector3f offset(25.0f * (copies % 5), 25.0f * ((copies / 5) % 5), 25.0f * (copies / 25));
      for (const auto& q : src)
        if (pcl::isFinite(q)) {
          pcl::PointXYZ p;
          p.getVector3fMap() = q.getVector3fMap() + offset;
          cloud->push_back(p);
        }
      ++copies;
    }
    cloud->sensor_origin_ = sweeps[0].sensor_origin_;
    const double cloud_mb = static_cast<double>(cloud->size() * sizeof(pcl::PointXYZ)) / 1048576.0;
    // 1 and 2 threads with the defaults; with --ablation also 1 thread with all additions off (the last variant).
    for (int config = 0; config < (ablation ? 3 : 2); ++config) {
      const int threads = config == 1 ? 2 : 1;
      roomscan::GridPlaneParams params;
      if (config == 2)
        ablationVariants().back().change(params);
      std::vector<double> times;
      double heap_mb = 0, rss_mb = 0, cold_ms = 0;
      roomscan::GridPlaneSegmentation<pcl::PointXYZ> kept; // runs after the first reuse its buffers
      for (int r = 0; r <= runs + 1; ++r) { // 0: a new segmenter; 1: warms `kept` up, untimed; then the runs
        const long rss0 = resetPeakRss();
        const std::size_t live0 = g_live.load();
        g_peak.store(live0);
        std::vector<int> labels;
        const auto t0 = Clock::now();
        roomscan::GridPlaneSegmentation<pcl::PointXYZ> fresh;
        roomscan::GridPlaneSegmentation<pcl::PointXYZ>& seg = r == 0 ? fresh : kept;
        seg.setParams(params);
        seg.setNumberOfThreads(threads);
        seg.setInputCloud(cloud);
        std::vector<pcl::ModelCoefficients> coefficients;
        std::vector<pcl::PointIndices> inliers;
        seg.segment(coefficients, inliers);
        if (r == 0)
          cold_ms = msSince(t0);
        else if (r > 1)
          times.push_back(msSince(t0));
        if (g_verbose) {
          const auto& t = seg.getTiming();
          std::printf("    stages ms: grid %.1f ransac %.1f grow %.1f refine %.1f merge %.1f total %.1f; planes %zu\n",
                      t.grid, t.ransac, t.grow, t.refine, t.merge, t.total, coefficients.size());
        }
        if (r > 0)
          continue; // memory: measured on the fresh segmenter, which allocates everything it needs
        const long hwm = readStatusKb("VmHWM:");
        heap_mb = static_cast<double>(g_peak.load() - live0) / 1048576.0;
        if (rss0 > 0 && hwm > 0)
          rss_mb = static_cast<double>(hwm - rss0) / 1024.0;
      }
      std::printf("  %-10s %12zu %8d %10.1f %10.1f %10.1f %12.1f %12.1f %12.1f %10.2f\n",
                  config == 2 ? "1, 8 off" : std::to_string(threads).c_str(), cloud->size(), copies, median(times),
                  *std::min_element(times.begin(), times.end()), cold_ms, cloud_mb, heap_mb, rss_mb, rss_mb / cloud_mb);
      std::fflush(stdout);
    }
  }
  std::printf(
    "  median/min: the same segmenter object reused (as from sweep to sweep); first ms and memory: a new one\n");
  if (ablation)
    std::printf("  1, 8 off: one thread with the eight additions to the paper's steps off (see the ablation rows)\n");
  std::printf("  heap+ = peak of operator-new bytes live during segment() minus before (includes the output\n"
              "  PointIndices); RSS+ = VmHWM after segment() minus VmRSS before (malloc_trim + clear_refs reset);\n"
              "  cloud MB = points x sizeof(pcl::PointXYZ) (16 B).\n");
}

} // namespace

int
main(int argc, char** argv)
{
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--registration") == 0)
      return roomscan::bench::registrationMain(argc, argv); // a mode of its own: the registration table
    if (std::strcmp(argv[i], "--map") == 0)
      return roomscan::bench::mapMain(argc, argv); // the mapping table
    if (std::strcmp(argv[i], "--shapes") == 0)
      return roomscan::bench::runShapesBench(argc, argv); // cylinders and cuboids (shapes_bench.h)
  }
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick")
      o.quick = true;
    else if (a == "--ablation")
      o.ablation = true;
    else if (a == "--no-scale")
      o.scale = false;
    else if (a == "--runs" && i + 1 < argc)
      o.runs = std::atoi(argv[++i]);
    else if (a == "--verbose")
      g_verbose = true;
    else if (a == "--dump" && i + 1 < argc)
      g_dump_dir = argv[++i];
    else if (a == "--only" && i + 1 < argc)
      o.only = argv[++i];
    else if (a == "--rg" && i + 2 < argc) {
      g_peer.rg_smoothness_deg = std::atof(argv[++i]);
      g_peer.rg_curvature = std::atof(argv[++i]);
    } else if (a == "--omps" && i + 4 < argc) {
      g_peer.omps_depth_change = std::atof(argv[++i]);
      g_peer.omps_smoothing = std::atof(argv[++i]);
      g_peer.omps_angle_deg = std::atof(argv[++i]);
      g_peer.omps_distance = std::atof(argv[++i]);
    } else {
      std::fprintf(
        stderr,
        "usage: roomscan_bench [--quick] [--runs N] [--no-scale] [--ablation] [--verbose] [--only NAME] [--dump DIR]\n"
        "       [--rg SMOOTH_DEG CURV] [--omps DEPTH_CHANGE SMOOTHING ANGLE_DEG DISTANCE]\n"
        "       roomscan_bench --registration [--registration-pairs N] [--registration-out DIR]\n"
        "       roomscan_bench --map [--map-stops N] [--map-seed S]\n");
      return 2;
    }
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  const int poses = o.quick ? 1 : 3; // pose 0 = as simulated, then random orientations
  const int fast_runs = o.runs > 0 ? o.runs : (o.quick ? 3 : 7);
  const int slow_runs = o.runs > 0 ? o.runs : (o.quick ? 1 : 3);
  std::vector<Row> rows = {
    {"roomscan GridPlaneSegmentation, 1 thread",
     [](const Sample& s, std::vector<int>& l) { return runRoomscan(s, l, 1); }, fast_runs},
    {"roomscan GridPlaneSegmentation, 1 thread, new object per sweep",
     [](const Sample& s, std::vector<int>& l) { return runRoomscan(s, l, 1, true); }, fast_runs},
    {"roomscan GridPlaneSegmentation, 1 thread, first call (new object, fresh heap pages)",
     [](const Sample& s, std::vector<int>& l) { return runRoomscan(s, l, 1, true, nullptr, true); }, fast_runs},
    {"roomscan GridPlaneSegmentation, 2 threads",
     [](const Sample& s, std::vector<int>& l) { return runRoomscan(s, l, 2); }, fast_runs},
    {"pcl::SACSegmentation loop (RANSAC 0.05 m)", runSac, slow_runs},
    {"pcl::RegionGrowing + NormalEstimation k=20", runRegionGrowing, slow_runs},
    {"pcl::OrganizedMultiPlaneSeg + IntegralImage", runOrganized, slow_runs},
  };

  if (o.ablation) {
    rows.resize(1); // roomscan with its defaults, the reference of the ratios
    for (const Variant& v : ablationVariants())
      rows.push_back({"roomscan " + v.name,
                      [&v](const Sample& s, std::vector<int>& l) { return runRoomscan(s, l, 1, false, &v); },
                      fast_runs});
  }
  if (!o.only.empty())
    rows.erase(
      std::remove_if(rows.begin(), rows.end(), [&](const Row& r) { return r.name.find(o.only) == std::string::npos; }),
      rows.end());
  std::vector<roomscan::Scene> scenes;
  for (const char* name : {"office", "corridor", "hall"})
    scenes.push_back(roomscan::Scene::load(name));
  std::printf("roomscan_bench%s: %d orientation(s) per scene, %d runs (roomscan) / %d runs (PCL) per sweep\n",
              o.quick ? " --quick" : "", poses, fast_runs, slow_runs);
  printLoad();
  std::vector<Sample> samples; // one noise level at a time
  roomscan::evaluation::forEachSweep(poses, [&](roomscan::evaluation::Sweep&& e) {
    samples.push_back(makeSample(std::move(e)));
    if (samples.size() == 3 * static_cast<std::size_t>(poses)) {
      compare(samples, rows);
      samples.clear();
    }
  });
  printLoad();
  if (o.scale) {
    std::vector<std::size_t> targets = {1000000};
    if (!o.quick)
      targets.push_back(10000000);
    scaleRows(scenes, targets, o.quick ? 1 : 3, o.ablation);
    printLoad();
  }
  return 0;
}
