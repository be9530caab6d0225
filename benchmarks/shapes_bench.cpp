// SPDX-License-Identifier: BSD-3-Clause
// roomscan_bench --shapes: cylinders and cuboids from one sweep, against the simulator's truth, with PCL's cylinder
// RANSAC (SACSegmentationFromNormals, SACMODEL_CYLINDER, extract-and-remove) on the same points in the same run.
#include "shapes_bench.h"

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
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace roomscan::bench {

namespace {

using Clock = std::chrono::steady_clock;

double
msSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double
median(std::vector<double> v)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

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

/** PCL's peer: normals by radius search, then SACSegmentationFromNormals with SACMODEL_CYLINDER, taking the best
  * cylinder and removing its inliers until fewer than min_points remain or max_models are found. */
std::vector<Cylinder>
pclCylinders(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const pcl::IndicesPtr& indices, const CylinderParams& p,
             int max_models)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr points(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::copyPointCloud(*cloud, *indices, *points);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(points);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setRadiusSearch(p.normal_radius);
  ne.compute(*normals);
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
      c.inliers.push_back((*indices)[i]);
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

} // namespace

int
runShapesBench(int argc, char** argv)
{
  int runs = 5;
  bool with_pcl = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--no-pcl") == 0)
      with_pcl = false;
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  const char* scenes[] = {"office", "corridor", "hall", "objects"};
  const double noises[] = {0.01, 0.03};
  std::printf(
    "roomscan_bench --shapes: 4 scenes (office, corridor, hall, objects) x seeds 1-2, default poses, 1 thread; "
    "times are medians over %d runs (PCL: 1 run)\n\n",
    runs);
  std::printf(
    "| noise | method | cylinders found (recall) | precision | radius error mean / max [mm] | axis error "
    "mean / max [deg] | axis position error mean / max [mm] | time per sweep [ms] |\n|---|---|---|---|---|---|"
    "---|---|\n");
  std::vector<std::string> cuboid_rows, time_rows;
  for (const double noise : noises) {
    Tally ours, peer;
    std::vector<double> plane_ms, shape_ms, iou;
    int boxes = 0, boxes_ok = 0;
    for (const char* name : scenes) {
      const Scene scene = Scene::load(name);
      for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        VirtualTiltScanner::Params sp;
        sp.noise_sigma = noise;
        sp.seed = seed;
        const shapes_eval::ShapeSweep sweep = shapes_eval::simulateShapeSweep(scene, sp);
        auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
        pcl::copyPointCloud(*sweep.cloud, *cloud);
        GridPlaneSegmentation<pcl::PointXYZ> seg;
        seg.setInputCloud(cloud);
        std::vector<Plane> planes;
        std::vector<double> p_ms, c_ms;
        std::vector<Cylinder> found;
        std::vector<Cuboid> cuboids;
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
          composer.compose(planes, cuboids);
          c_ms.push_back(msSince(t0));
        }
        plane_ms.push_back(median(p_ms));
        shape_ms.push_back(median(c_ms));
        ours.add(shapes_eval::scoreCylinders(sweep, found), median(c_ms));
        if (with_pcl) {
          CylinderParams cp;
          cp.inlier_distance = std::max(cp.inlier_distance, 2.5f * seg.getStats().noise_sigma);
          const auto t0 = Clock::now();
          const auto theirs = pclCylinders(cloud, searchedPoints(*cloud, planes, cp.facet_max_width), cp, 10);
          peer.add(shapes_eval::scoreCylinders(sweep, theirs), msSince(t0));
        }
        for (const auto& f : shapes_eval::furnitureOf(scene, sweep)) {
          if (f.points < 300)
            continue;
          double best = 0.0;
          for (const auto& c : cuboids)
            best = std::max(
              best,
              shapes_eval::boxIoU({c.center.cast<double>(), c.size.cast<double>(), c.axes.cast<double>()}, f.box, 30));
          ++boxes;
          boxes_ok += best >= 0.8 ? 1 : 0;
          iou.push_back(best);
        }
      }
    }
    char label[16];
    std::snprintf(label, sizeof(label), "%.0f cm", noise * 100);
    printRow(label, "roomscan CylinderSegmentation (+ cuboids in the time)", ours);
    if (with_pcl)
      printRow(label, "pcl::SACSegmentationFromNormals, SACMODEL_CYLINDER loop", peer);
    char row[256];
    std::snprintf(row, sizeof(row), "| %s | %d | %d (%.2f) | %.2f |", label, boxes, boxes_ok,
                  boxes ? double(boxes_ok) / boxes : 0.0, mean(iou));
    cuboid_rows.push_back(row);
    std::snprintf(row, sizeof(row), "| %s | %.1f | %.1f | %+.0f %% |", label, median(plane_ms), median(shape_ms),
                  100.0 * median(shape_ms) / std::max(1e-9, median(plane_ms)));
    time_rows.push_back(row);
  }
  std::printf(
    "\nCylinders scored: true cylinders with >= 300 points in the sweep; a detection is a false positive when "
    "most of its inliers lie on no cylinder.\n\n| noise | furniture with >= 300 points | cuboid IoU >= 0.8 | "
    "mean best IoU |\n|---|---|---|---|\n");
  for (const auto& r : cuboid_rows)
    std::printf("%s\n", r.c_str());
  std::printf("\n| noise | planes, median per sweep [ms] | --shapes (cylinders + classify + cuboids) [ms] | added |\n"
              "|---|---|---|---|\n");
  for (const auto& r : time_rows)
    std::printf("%s\n", r.c_str());
  return 0;
}

} // namespace roomscan::bench
