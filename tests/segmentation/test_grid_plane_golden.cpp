// SPDX-License-Identifier: BSD-3-Clause
// Golden test of GridPlaneSegmentation: the output (labels and the bit patterns of every plane's coefficients) on a
// fixed set of sweeps must not change when the code is reorganized.
//
// Re-recording, only when a change of output is intended (say why in the commit that does it):
//   ROOMSCAN_GOLDEN_PRINT=1 build/bin/test_grid_plane_golden --gtest_filter='*Golden*'
// prints one `{"name", 0x..., 0x...},` line per case; paste them into kGolden below.
#include <roomscan/cloud_io.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include "golden_fingerprint.h"

#include <gtest/gtest.h>
#include <pcl/common/io.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

using roomscan::testing::Fingerprint;

/** The labels: every plane's inliers (cloud indices, ascending) in plane order. */
std::uint64_t
labelHash(const std::vector<roomscan::Plane>& planes)
{
  Fingerprint f;
  f.integer(static_cast<std::int64_t>(planes.size()));
  for (const auto& pl : planes) {
    f.integer(static_cast<std::int64_t>(pl.inliers.size()));
    for (auto i : pl.inliers)
      f.integer(i);
  }
  return f.value();
}

/** Every number the extractor computes for a plane, by bit pattern. */
std::uint64_t
planeHash(const std::vector<roomscan::Plane>& planes)
{
  Fingerprint f;
  for (const auto& pl : planes) {
    f.integer(pl.id);
    f.vector(pl.normal);
    f.real(pl.d);
    f.vector(pl.centroid);
    f.vector(pl.eigenvalues);
    f.vector(pl.u);
    f.vector(pl.v);
    f.vector(pl.rect_min);
    f.vector(pl.rect_max);
    f.vector(pl.box_min);
    f.vector(pl.box_max);
    f.real(pl.rms);
    f.integer(static_cast<std::int64_t>(pl.outline.size()));
    for (const auto& q : pl.outline)
      f.vector(q);
    f.integer(static_cast<std::int64_t>(pl.support_cells.size()));
    for (const auto& c : pl.support_cells)
      for (int k = 0; k < 3; ++k)
        f.integer(c[k]);
  }
  return f.value();
}

struct Golden
{
  const char* name;
  std::uint64_t labels, planes;
};

// Recorded from main at b249e28 (before the extractor was split into stages).
const Golden kGolden[] = {
  {"office_1cm", 0x481D5A12199A1F18ULL, 0x38225EF73D365B7FULL},
  {"office_3cm", 0x58FF67974F394DA8ULL, 0xAF7767BCC2805D76ULL},
  {"corridor_1cm", 0xB188B556D76D2FADULL, 0x6DA7C39734FB3BA6ULL},
  {"corridor_3cm", 0xD06BAC4AD3D231D3ULL, 0x47F61E7D49799F7BULL},
  {"hall_1cm", 0x2905741C4B6957DAULL, 0xAD2534AF53A20AD1ULL},
  {"hall_3cm", 0x0748ADE7723D5950ULL, 0xF68E1463957094D4ULL},
  {"office_1cm_rotated", 0x15FC0A7EB210C9DDULL, 0x2C7AD0CBA8B5F82BULL},
  {"hall_3cm_rotated", 0xFFF9ADBAFE3631ABULL, 0x93F322A4C304D9D9ULL},
  {"office_1cm_hull", 0x481D5A12199A1F18ULL, 0x69EDFD1B8BF11753ULL},
  {"office_1cm_cells", 0x481D5A12199A1F18ULL, 0xBFAFC4C4BA847CC2ULL},
  {"office_3cm_one_pass_no_merge", 0x5918EDFEDB08C5E1ULL, 0x769B08CAC836CAC8ULL},
  {"corridor_1cm_no_refine_distance_sum", 0x897089D8E6070BEAULL, 0x477B1C99967DE0EAULL},
  {"real_dlut_A601", 0xBABEDAA6ED619E29ULL, 0x13608C6F65938C06ULL},
  // The ceiling, bent by the scanner's calibration into parts 2.5 deg apart, comes out as one plane here
  // (GridPlaneParams::bent_merge_angle_deg).
  {"real_pcl_room_scan1", 0x094182A13C0512EEULL, 0x8EC3AE2FDA96D6A1ULL},
};

const Golden&
golden(const std::string& name)
{
  for (const auto& g : kGolden)
    if (name == g.name)
      return g;
  throw std::runtime_error("no golden hashes for " + name);
}

/** A simulated sweep of a built-in scene, optionally moved off the axes by a fixed rigid motion. */
Cloud::Ptr
simulated(const std::string& scene, double noise, bool rotated)
{
  roomscan::VirtualTiltScanner::Params p;
  p.noise_sigma = noise;
  p.seed = 7;
  const roomscan::Scene world = roomscan::Scene::load(scene); // (the scanner keeps a reference to it)
  const roomscan::VirtualTiltScanner sim(world, p);
  roomscan::SimulatedSweep sweep = sim.simulate(1)[0];
  if (rotated) {
    const Eigen::Vector3f pivot = sweep.cloud.sensor_origin_.head<3>();
    const Eigen::Isometry3f T = Eigen::Translation3f(1.3f, -0.7f, 2.1f) * Eigen::Translation3f(pivot) *
                                Eigen::AngleAxisf(0.9f, Eigen::Vector3f(1, 2, 3).normalized()) *
                                Eigen::Translation3f(-pivot);
    std::vector<roomscan::GroundTruthPlane> planes;
    roomscan::transformSweep(T, sweep, planes);
  }
  auto cloud = std::make_shared<Cloud>();
  pcl::copyPointCloud(sweep.cloud, *cloud);
  return cloud;
}

void
checkCase(const std::string& name, const Cloud::Ptr& cloud,
          const std::function<void(roomscan::GridPlaneParams&)>& change = {})
{
  const Golden& g = golden(name);
  for (int threads : {1, 2}) {
    roomscan::GridPlaneParams params;
    params.seed = 5;
    if (change)
      change(params);
    params.threads = threads;
    roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg;
    seg.setParams(params);
    seg.setInputCloud(cloud);
    std::vector<roomscan::Plane> planes;
    seg.extract(planes);
    ASSERT_FALSE(planes.empty()) << name;
    const std::uint64_t labels = labelHash(planes), coefficients = planeHash(planes);
    if (std::getenv("ROOMSCAN_GOLDEN_PRINT") && threads == 1)
      std::printf("  {\"%s\", 0x%016llXULL, 0x%016llXULL},\n", name.c_str(), static_cast<unsigned long long>(labels),
                  static_cast<unsigned long long>(coefficients));
    EXPECT_EQ(labels, g.labels) << name << " at " << threads << " threads: the labels changed";
    EXPECT_EQ(coefficients, g.planes) << name << " at " << threads << " threads: the plane coefficients changed";
  }
}

TEST(GridPlaneGolden, SimulatedSweepsAtDefaults)
{
  for (const char* scene : {"office", "corridor", "hall"})
    for (int cm : {1, 3})
      checkCase(std::string(scene) + "_" + std::to_string(cm) + "cm", simulated(scene, 0.01 * cm, false));
}

TEST(GridPlaneGolden, RotatedSweeps)
{
  checkCase("office_1cm_rotated", simulated("office", 0.01, true));
  checkCase("hall_3cm_rotated", simulated("hall", 0.03, true));
}

TEST(GridPlaneGolden, OtherOutlinesAndStages)
{
  const Cloud::Ptr office_1cm = simulated("office", 0.01, false);
  checkCase("office_1cm_hull", office_1cm, [](auto& p) { p.outline = roomscan::OutlineType::hull; });
  checkCase("office_1cm_cells", office_1cm, [](auto& p) { p.outline = roomscan::OutlineType::cells; });
  checkCase("office_3cm_one_pass_no_merge", simulated("office", 0.03, false), [](auto& p) {
    p.refine_passes = 1;
    p.visibility_merge = false;
  });
  checkCase("corridor_1cm_no_refine_distance_sum", simulated("corridor", 0.01, false), [](auto& p) {
    p.refine = false;
    p.score = roomscan::RansacScore::distance_sum;
  });
}

TEST(GridPlaneGolden, RealScans)
{
  const std::string dir = ROOMSCAN_SHARED_DATA_DIR;
  if (!std::filesystem::exists(dir + "/dlut/A601.pcd") || !std::filesystem::exists(dir + "/pcl_rooms/room_scan1.pcd"))
    GTEST_SKIP() << "the real scans of " << dir << " are absent";
  for (const auto& [name, file] : {std::pair<std::string, std::string>{"real_dlut_A601", "/dlut/A601.pcd"},
                                   {"real_pcl_room_scan1", "/pcl_rooms/room_scan1.pcd"}}) {
    auto cloud = std::make_shared<Cloud>();
    roomscan::loadXYZ(dir + file, *cloud);
    checkCase(name, cloud);
  }
}

} // namespace
