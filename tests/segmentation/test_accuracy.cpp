// SPDX-License-Identifier: BSD-3-Clause
// Accuracy floors (ctest label `accuracy`): GridPlaneSegmentation with its defaults on the evaluation set that
// roomscan_bench measures (office, corridor and hall, as simulated and in two random orientations each, at 1 cm and
// 3 cm noise), scored by SegComp against the simulator's ground truth.
//
// The floors sit a little under the values of the commit that set them (printed by this test), so that a slow drift
// fails here. When accuracy improves, raise the floor to just under the new value in the commit that improves it
// (the README's "Measured numbers" say which command prints the figures).
#include "evaluation_sweeps.h"

#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/segcomp.h>

#include <gtest/gtest.h>
#include <pcl/common/io.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <vector>

namespace {

struct Floors
{
  double mean_f1;        ///< mean SegComp F1 over the nine sweeps at least
  double min_f1;         ///< every sweep at least
  double mean_angle_deg; ///< mean angle between detected and true normals at most [deg]
  double min_correct;    ///< share of the ground-truth planes found correctly, at least
};

// Set at 0.960 / 0.889 / 0.20 deg (1 cm) and 0.869 / 0.625 / 0.27 deg (3 cm) mean F1 / min F1 / mean angle.
const std::map<double, Floors> kFloors = {
  {0.01, {0.95, 0.87, 0.25, 0.94}},
  {0.03, {0.85, 0.60, 0.32, 0.82}},
};

struct Score
{
  double f1 = 0, min_f1 = 1, angle = 0, correct = 0, truth = 0;
  int sweeps = 0, angle_sweeps = 0;
};

TEST(Accuracy, EvaluationSweepsStayAboveTheirFloors)
{
  std::map<double, Score> scores;
  const roomscan::SegComp segcomp;
  roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg; // defaults, one thread, reused as a robot would
  roomscan::evaluation::forEachSweep(3, [&](roomscan::evaluation::Sweep&& s) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::copyPointCloud(s.sweep.cloud, *cloud);
    seg.setInputCloud(cloud);
    std::vector<roomscan::Plane> planes;
    seg.extract(planes);
    std::vector<int> labels(cloud->size(), -1);
    for (const auto& pl : planes)
      for (auto i : pl.inliers)
        labels[i] = pl.id;
    const auto r = segcomp.compare(*cloud, labels, s.gt_labels);
    std::printf("  %-8s pose %d, noise %.2f: F1 %.3f, %zu of %zu correct, mean angle %.2f deg\n", s.scene.c_str(),
                s.pose, s.noise, r.f1, r.correct.size(), r.ground_truth_regions, r.mean_angle_deg);
    Score& sc = scores[s.noise];
    sc.f1 += r.f1;
    sc.min_f1 = std::min(sc.min_f1, r.f1);
    ++sc.sweeps;
    sc.correct += static_cast<double>(r.correct.size());
    sc.truth += static_cast<double>(r.ground_truth_regions);
    if (std::isfinite(r.mean_angle_deg)) {
      sc.angle += r.mean_angle_deg;
      ++sc.angle_sweeps;
    }
  });
  ASSERT_EQ(scores.size(), kFloors.size());
  for (const auto& [noise, floors] : kFloors) {
    const Score& sc = scores.at(noise);
    ASSERT_EQ(sc.sweeps, 9);
    ASSERT_GT(sc.angle_sweeps, 0);
    const double mean_f1 = sc.f1 / sc.sweeps, angle = sc.angle / sc.angle_sweeps, correct = sc.correct / sc.truth;
    std::printf("noise %.2f m: mean F1 %.3f (floor %.2f), min F1 %.3f (floor %.2f), mean angle %.3f deg (at most "
                "%.2f), %.3f of the true planes correct (floor %.2f)\n",
                noise, mean_f1, floors.mean_f1, sc.min_f1, floors.min_f1, angle, floors.mean_angle_deg, correct,
                floors.min_correct);
    EXPECT_GE(mean_f1, floors.mean_f1) << "noise " << noise;
    EXPECT_GE(sc.min_f1, floors.min_f1) << "noise " << noise;
    EXPECT_LE(angle, floors.mean_angle_deg) << "noise " << noise;
    EXPECT_GE(correct, floors.min_correct) << "noise " << noise;
  }
}

} // namespace
