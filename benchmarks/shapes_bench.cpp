// SPDX-License-Identifier: BSD-3-Clause
// roomscan_bench --shapes: cylinders and cuboids from one sweep, against the simulator's truth, with two peers on the
// same points in the same run: PCL's cylinder RANSAC (SACSegmentationFromNormals, SACMODEL_CYLINDER,
// extract-and-remove) and, when CMake found CGAL, CGAL's Efficient RANSAC with cylinders (shapes_cgal_peer.h).
#include "shapes_bench.h"
#include "bench_timing.h"
#include "shapes_cgal_peer.h"

#include <roomscan/segmentation/cuboid_composer.h>
#include <roomscan/segmentation/cylinder_segmentation.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace roomscan::bench {

namespace {

/** Totals of one method at one noise level. */
struct Tally
{
  int truth = 0, hits = 0, detected = 0, false_positives = 0;
  std::vector<double> radius_mm, axis_deg, position_mm, ms;

  void add(const shapes_eval::CylinderScores& s, double time_ms)
  {
    detected += s.detected;
    false_positives += s.false_positives;
    for (const auto& m : s.matches) {
      ++truth;
      if (m.found < 0)
        continue;
      ++hits;
      radius_mm.push_back(1000.0 * m.radius_error);
      axis_deg.push_back(m.axis_error_deg);
      position_mm.push_back(1000.0 * m.position_error);
    }
    ms.push_back(time_ms);
  }
};

double
mean(const std::vector<double>& v)
{
  double s = 0.0;
  for (const double x : v)
    s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double
largest(const std::vector<double>& v)
{
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

/** The points CylinderSegmentation searches (no plane but a narrow one explains them), as indices. */
pcl::IndicesPtr
searchedPoints(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes, float facet_max_width)
{
  std::vector<bool> explained(cloud.size(), false);
  for (const auto& pl : planes)
    if (!(std::sqrt(12.0f * std::max(0.0f, pl.eigenvalues[1])) < facet_max_width))
      for (const auto i : pl.inliers)
        explained[i] = true;
  auto indices = std::make_shared<pcl::Indices>();
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!explained[i] && std::isfinite(cloud[i].x))
      indices->push_back(static_cast<int>(i));
  return indices;
}

/** The input both peers get: the searched points (copied out of the sweep), their normals and their indices in it. */
struct PeerInput
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr points;
  pcl::PointCloud<pcl::Normal>::Ptr normals; ///< NaN where a point has too few neighbours
  pcl::IndicesPtr index;                     ///< per point, its index in the sweep
};

/** Normals by PCL's NormalEstimation over a radius search among the searched points alone, flipped towards the
  * sensor origin (PCL's default viewpoint, copied from the sweep). */
PeerInput
peerInput(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const pcl::IndicesPtr& indices, float normal_radius)
{
  PeerInput in;
  in.index = indices;
  in.points.reset(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::copyPointCloud(*cloud, *indices, *in.points);
  in.normals.reset(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(in.points);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setRadiusSearch(normal_radius);
  ne.compute(*in.normals);
  return in;
}

/** PCL's peer: SACSegmentationFromNormals with SACMODEL_CYLINDER, taking the best cylinder and removing its inliers
  * until fewer than min_points remain or max_models are found. */
std::vector<Cylinder>
pclCylinders(const PeerInput& in, const CylinderParams& p, int max_models)
{
  const auto& points = in.points;
  const auto& normals = in.normals;
  std::vector<int> remaining;
  for (std::size_t i = 0; i < points->size(); ++i)
    if (std::isfinite(normals->points[i].normal_x))
      remaining.push_back(static_cast<int>(i));
  std::vector<Cylinder> out;
  std::srand(1); // PCL's sample consensus draws from rand()
  for (int m = 0; m < max_models && static_cast<int>(remaining.size()) >= p.min_points; ++m) {
    pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
    seg.setModelType(pcl::SACMODEL_CYLINDER);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setNormalDistanceWeight(0.1);
    seg.setMaxIterations(1000);
    seg.setDistanceThreshold(p.inlier_distance);
    seg.setRadiusLimits(p.min_radius, p.max_radius);
    seg.setInputCloud(points);
    seg.setInputNormals(normals);
    seg.setIndices(std::make_shared<pcl::Indices>(remaining.begin(), remaining.end()));
    pcl::ModelCoefficients coefficients;
    pcl::PointIndices inliers;
    seg.segment(inliers, coefficients);
    if (static_cast<int>(inliers.indices.size()) < p.min_points || coefficients.values.size() != 7)
      break;
    Cylinder c;
    c.axis_point = Eigen::Vector3f(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
    c.axis = Eigen::Vector3f(coefficients.values[3], coefficients.values[4], coefficients.values[5]).normalized();
    c.radius = coefficients.values[6];
    for (const int i : inliers.indices)
      c.inliers.push_back((*in.index)[i]);
    out.push_back(std::move(c));
    std::vector<int> sorted(inliers.indices.begin(), inliers.indices.end()), rest;
    std::sort(sorted.begin(), sorted.end());
    std::set_difference(remaining.begin(), remaining.end(), sorted.begin(), sorted.end(), std::back_inserter(rest));
    remaining.swap(rest);
  }
  return out;
}

void
printRow(const char* noise, const char* method, const Tally& t)
{
  std::printf("| %s | %s | %d / %d (%.2f) | %.2f | %.1f / %.1f | %.2f / %.2f | %.1f / %.1f | %.1f |\n", noise, method,
              t.hits, t.truth, t.truth ? double(t.hits) / t.truth : 0.0,
              t.detected ? double(t.detected - t.false_positives) / t.detected : 1.0, mean(t.radius_mm),
              largest(t.radius_mm), mean(t.axis_deg), largest(t.axis_deg), mean(t.position_mm), largest(t.position_mm),
              median(t.ms));
}

/** What --shapes runs and how often. */
struct ShapesOptions
{
  int runs = 5;            ///< timed runs of roomscan per sweep (the peers run once)
  int seeds = 2;           ///< sweeps per scene and noise level: simulator seeds 1..seeds
  bool with_pcl = true;    ///< --no-pcl drops PCL's row
  bool with_cgal = true;   ///< --no-cgal drops CGAL's two rows (cylinders alone; cylinders and planes)
  bool list_boxes = false; ///< --boxes: a row per piece of furniture and sweep
};

/** Totals of every method at one noise level. */
struct NoiseLevel
{
  Tally ours, pcl, cgal, cgal_planes;
  std::vector<double> plane_ms, shape_ms, iou;
  int boxes = 0, boxes_ok = 0;
  int seen_boxes = 0, seen_boxes_ok = 0; ///< of the boxes: those whose top and a side the sweep sees
  std::vector<std::string> box_rows;     ///< per piece of furniture, for --boxes
};

/** roomscan on one sweep, timed over runs: planes, then cylinders, classes and cuboids (the --shapes stage). */
void
runRoomscan(const shapes_eval::ShapeSweep& sweep, const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int runs,
            GridPlaneSegmentation<pcl::PointXYZ>& seg, std::vector<Plane>& planes, std::vector<Cuboid>& cuboids,
            NoiseLevel& level)
{
  std::vector<double> p_ms, c_ms;
  std::vector<Cylinder> found;
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    seg.extract(planes);
    p_ms.push_back(msSince(t0));
    t0 = Clock::now();
    CylinderParams cp;
    cp.up = Eigen::Vector3f::UnitZ();
    cp.inlier_distance = std::max(cp.inlier_distance, 2.5f * seg.getStats().noise_sigma);
    CylinderSegmentation<pcl::PointXYZ> cyl;
    cyl.setParams(cp);
    cyl.setInputCloud(cloud);
    cyl.setPlanes(planes);
    cyl.segment(found);
    PlaneClassifier classifier;
    classifier.classify(planes);
    CuboidComposer composer;
    composer.setInputCloud(cloud);
    composer.setCylinders(found);
    composer.compose(planes, cuboids);
    c_ms.push_back(msSince(t0));
  }
  level.plane_ms.push_back(median(p_ms));
  level.shape_ms.push_back(median(c_ms));
  level.ours.add(shapes_eval::scoreCylinders(sweep, found), median(c_ms));
}

/** The peers on the points roomscan's planes leave, each timed once from the point selection on (its normals
  * included), with roomscan's limits and the inlier distance it adapts to the sweep's noise. */
void
runPeers(const shapes_eval::ShapeSweep& sweep, const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
         const std::vector<Plane>& planes, float noise_sigma, const ShapesOptions& options, NoiseLevel& level)
{
  CylinderParams cp;
  cp.inlier_distance = std::max(cp.inlier_distance, 2.5f * noise_sigma);
  if (options.with_pcl) {
    const auto t0 = Clock::now();
    const PeerInput in = peerInput(cloud, searchedPoints(*cloud, planes, cp.facet_max_width), cp.normal_radius);
    const auto theirs = pclCylinders(in, cp, 10);
    level.pcl.add(shapes_eval::scoreCylinders(sweep, theirs), msSince(t0));
  }
#ifdef ROOMSCAN_HAVE_CGAL
  if (!options.with_cgal)
    return;
  for (const bool with_planes : {false, true}) {
    CgalPeerParams cgal;
    cgal.cluster_epsilon = cp.cluster_distance;
    cgal.with_planes = with_planes;
    const auto t0 = Clock::now();
    const PeerInput in = peerInput(cloud, searchedPoints(*cloud, planes, cp.facet_max_width), cp.normal_radius);
    const auto theirs = cgalCylinders(*in.points, *in.normals, *in.index, cp, cgal);
    (with_planes ? level.cgal_planes : level.cgal).add(shapes_eval::scoreCylinders(sweep, theirs), msSince(t0));
  }
#endif
}

/** "a x b x c" [m] */
std::string
sizeText(const Eigen::Vector3f& size)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.2f x %.2f x %.2f", size.x(), size.y(), size.z());
  return text;
}

/** The best IoU of roomscan's cuboids with each piece of furniture of >= 300 points; a row per piece for --boxes. */
void
scoreCuboids(const Scene& scene, const shapes_eval::ShapeSweep& sweep, const std::vector<Cuboid>& cuboids,
             const std::string& sweep_name, NoiseLevel& level)
{
  std::map<int, int> points_on; // scene face id -> the sweep's points on it
  for (const int face : sweep.faces)
    if (face >= 0)
      ++points_on[face];
  for (const auto& f : shapes_eval::furnitureOf(scene, sweep)) {
    if (f.points < 300)
      continue;
    double best = 0.0;
    const Cuboid* match = nullptr;
    for (const auto& c : cuboids) {
      const double iou =
        shapes_eval::boxIoU({c.center.cast<double>(), c.size.cast<double>(), c.axes.cast<double>()}, f.box, 30);
      if (iou > best) {
        best = iou;
        match = &c;
      }
    }
    const bool seen = shapes_eval::topAndSideSeen(scene, sweep.truth.boxes, f, points_on);
    ++level.boxes;
    level.boxes_ok += best >= 0.8 ? 1 : 0;
    level.seen_boxes += seen ? 1 : 0;
    level.seen_boxes_ok += seen && best >= 0.8 ? 1 : 0;
    level.iou.push_back(best);
    char row[256];
    std::snprintf(row, sizeof(row), "%s | %s | %zu | %s | %s | %s | %.2f |", sweep_name.c_str(), f.name.c_str(),
                  f.points, seen ? "yes" : "no", sizeText(f.box.size.cast<float>()).c_str(),
                  match ? sizeText(match->size).c_str() : "-", best);
    level.box_rows.push_back(row);
  }
}

/** Every scene and seed at one noise level. */
NoiseLevel
runNoiseLevel(double noise, const ShapesOptions& options)
{
  NoiseLevel level;
  for (const char* name : {"office", "corridor", "hall", "objects"}) {
    const Scene scene = Scene::load(name);
    for (int seed = 1; seed <= options.seeds; ++seed) {
      VirtualTiltScanner::Params sp;
      sp.noise_sigma = noise;
      sp.seed = static_cast<std::uint64_t>(seed);
      const shapes_eval::ShapeSweep sweep = shapes_eval::simulateShapeSweep(scene, sp);
      auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      pcl::copyPointCloud(*sweep.cloud, *cloud);
      GridPlaneSegmentation<pcl::PointXYZ> seg;
      seg.setInputCloud(cloud);
      std::vector<Plane> planes;
      std::vector<Cuboid> cuboids;
      runRoomscan(sweep, cloud, options.runs, seg, planes, cuboids, level);
      runPeers(sweep, cloud, planes, seg.getStats().noise_sigma, options, level);
      scoreCuboids(scene, sweep, cuboids, std::string(name) + " " + std::to_string(seed), level);
    }
  }
  return level;
}

} // namespace

int
runShapesBench(int argc, char** argv)
{
  ShapesOptions options;
  // A whole number from 1 to most, or a message and false.
  const auto count = [](const char* flag, const char* text, long most, int& out) {
    char* end = nullptr;
    const long value = std::strtol(text, &end, 10);
    if (end == text || *end != '\0' || value < 1 || value > most) {
      std::fprintf(stderr, "roomscan_bench --shapes: %s %s: expected a whole number from 1 to %ld\n", flag, text, most);
      return false;
    }
    out = static_cast<int>(value);
    return true;
  };
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
      if (!count("--runs", argv[++i], 1000, options.runs))
        return 2;
    } else if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) {
      if (!count("--seeds", argv[++i], 100, options.seeds))
        return 2;
    } else if (std::strcmp(argv[i], "--no-pcl") == 0)
      options.with_pcl = false;
    else if (std::strcmp(argv[i], "--no-cgal") == 0)
      options.with_cgal = false;
    else if (std::strcmp(argv[i], "--boxes") == 0)
      options.list_boxes = true;
    else if (std::strcmp(argv[i], "--shapes") != 0) {
      std::fprintf(
        stderr,
        "roomscan_bench --shapes: unknown option '%s' (valid: --runs N, --seeds N, --no-pcl, --no-cgal, --boxes)\n",
        argv[i]);
      return 2;
    }
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  std::printf(
    "roomscan_bench --shapes: 4 scenes (office, corridor, hall, objects) x seeds 1-%d, default poses, 1 thread; "
    "times are medians over %d runs (PCL, CGAL: 1 run)\n",
    options.seeds, options.runs);
#ifndef ROOMSCAN_HAVE_CGAL
  if (options.with_cgal)
    std::printf("CGAL Efficient_RANSAC rows skipped: this roomscan_bench was built without CGAL (CMake did not find "
                "it; install libcgal-dev and reconfigure)\n");
#endif
  std::printf(
    "\n| noise | method | cylinders found (recall) | precision | radius error mean / max [mm] | axis error "
    "mean / max [deg] | axis position error mean / max [mm] | time per sweep [ms] |\n|---|---|---|---|---|---|"
    "---|---|\n");
  std::vector<std::string> cuboid_rows, time_rows, box_rows;
  for (const double noise : {0.01, 0.03}) {
    const NoiseLevel level = runNoiseLevel(noise, options);
    char label[16];
    std::snprintf(label, sizeof(label), "%.0f cm", noise * 100);
    printRow(label, "roomscan CylinderSegmentation (+ cuboids in the time)", level.ours);
    if (options.with_pcl)
      printRow(label, "pcl::SACSegmentationFromNormals, SACMODEL_CYLINDER loop", level.pcl);
#ifdef ROOMSCAN_HAVE_CGAL
    if (options.with_cgal) {
      printRow(label, "CGAL Efficient_RANSAC, cylinders", level.cgal);
      printRow(label, "CGAL Efficient_RANSAC, cylinders + planes (planes not scored)", level.cgal_planes);
    }
#endif
    char row[256];
    std::snprintf(row, sizeof(row), "| %s | %d | %d (%.2f) | %.2f | %d | %d |", label, level.boxes, level.boxes_ok,
                  level.boxes ? double(level.boxes_ok) / level.boxes : 0.0, mean(level.iou), level.seen_boxes,
                  level.seen_boxes_ok);
    cuboid_rows.push_back(row);
    for (const auto& r : level.box_rows)
      box_rows.push_back("| " + std::string(label) + " " + r);
    const double plane_ms = median(level.plane_ms), shape_ms = median(level.shape_ms);
    std::snprintf(row, sizeof(row), "| %s | %.1f | %.1f | %+.0f %% |", label, plane_ms, shape_ms,
                  100.0 * shape_ms / std::max(1e-9, plane_ms));
    time_rows.push_back(row);
  }
  std::printf(
    "\nCylinders scored: true cylinders with >= 300 points in the sweep; a detection is a false positive when "
    "most of its inliers lie on no cylinder.\n\n| noise | furniture with >= 300 points | cuboid IoU >= 0.8 | "
    "mean best IoU | of them, top and a side seen (>= %d points each) | these with IoU >= 0.8 |\n"
    "|---|---|---|---|---|---|\n",
    shapes_eval::kMinFacePoints);
  for (const auto& r : cuboid_rows)
    std::printf("%s\n", r.c_str());
  if (options.list_boxes) {
    std::printf("\n| noise, sweep | furniture | points | top and a side seen | true size [m] | best cuboid [m] | IoU "
                "|\n|---|---|---|---|---|---|---|\n");
    for (const auto& r : box_rows)
      std::printf("%s\n", r.c_str());
  }
  std::printf("\n| noise | planes, median per sweep [ms] | --shapes (cylinders + classify + cuboids) [ms] | added |\n"
              "|---|---|---|---|\n");
  for (const auto& r : time_rows)
    std::printf("%s\n", r.c_str());
  return 0;
}

} // namespace roomscan::bench
