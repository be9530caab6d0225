// SPDX-License-Identifier: BSD-3-Clause
// Golden test of CylinderSegmentation: the cylinders (inliers and the bit patterns of every number) found on a
// fixed set of sweeps must not change when the stages are made faster or reorganized.
//
// Re-recording, only when a change of output is intended (say why in the commit that does it):
//   ROOMSCAN_GOLDEN_PRINT=1 build/bin/test_cylinder_golden
// prints one `{"name", 0x...},` line per case; paste them into kGolden below.
#include "shapes_bench.h"

#include <roomscan/segmentation/cylinder_segmentation.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include "golden_fingerprint.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using roomscan::Cylinder;
using roomscan::CylinderParams;
using roomscan::PointScan;

using roomscan::testing::Fingerprint;

std::uint64_t
cylinderHash(const std::vector<Cylinder>& cylinders)
{
  Fingerprint f;
  f.integer(static_cast<std::int64_t>(cylinders.size()));
  for (const auto& c : cylinders) {
    f.integer(c.id);
    f.vector(c.axis_point);
    f.vector(c.axis);
    f.real(c.radius);
    f.vector(c.extent);
    f.real(c.rms);
    f.real(c.arc_deg);
    f.integer(static_cast<std::int64_t>(c.inliers.size()));
    for (const int i : c.inliers)
      f.integer(i);
  }
  return f.value();
}

struct Golden
{
  const char* name;
  std::uint64_t cylinders;
};

// Recorded after the organized sweep's normals came from image windows, the RANSAC's hypotheses along up were
// pre-checked on their own three points and scored by MSAC, and the verification asked the normals to turn with the
// arc (the change that made the shapes step 1.7 times faster); before, from main at b6f93dc.
const Golden kGolden[] = {
  {"objects_1cm", 0xDF153E6C50F07B46ULL}, {"objects_3cm", 0xE6FACAE64B2ADCCFULL},
  {"office_1cm", 0x27E21D3F4E2E433DULL},  {"corridor_1cm", 0xB3D3696FFB896FC7ULL},
  {"hall_1cm", 0xFF0D2B961E94182BULL},    {"objects_1cm_up_unknown", 0x41ACCADA95A10B86ULL},
};

std::uint64_t
golden(const std::string& name)
{
  for (const auto& g : kGolden)
    if (name == g.name)
      return g.cylinders;
  throw std::runtime_error("no golden hash for " + name);
}

/** Cylinders of a simulated sweep (seed 7) among the points its planes leave, up along +z unless up_unknown. */
void
checkCase(const std::string& scene_name, int cm, bool up_unknown = false)
{
  const std::string name = scene_name + "_" + std::to_string(cm) + "cm" + (up_unknown ? "_up_unknown" : "");
  const roomscan::Scene scene = roomscan::Scene::load(scene_name);
  roomscan::VirtualTiltScanner::Params p;
  p.noise_sigma = 0.01 * cm;
  p.seed = 7;
  const auto sweep = roomscan::shapes_eval::simulateShapeSweep(scene, p);
  roomscan::GridPlaneSegmentation<PointScan> seg;
  seg.setInputCloud(sweep.cloud);
  std::vector<roomscan::Plane> planes;
  seg.extract(planes);
  for (int threads : {1, 2}) {
    CylinderParams params;
    params.up = up_unknown ? Eigen::Vector3f(Eigen::Vector3f::Zero()) : Eigen::Vector3f(Eigen::Vector3f::UnitZ());
    params.inlier_distance = std::max(params.inlier_distance, 2.5f * static_cast<float>(p.noise_sigma));
    params.threads = threads;
    roomscan::CylinderSegmentation<PointScan> cyl;
    cyl.setParams(params);
    cyl.setInputCloud(sweep.cloud);
    cyl.setPlanes(planes);
    std::vector<Cylinder> found;
    cyl.segment(found);
    ASSERT_FALSE(found.empty()) << name << ": every case shows at least one cylinder";
    const std::uint64_t hash = cylinderHash(found);
    if (std::getenv("ROOMSCAN_GOLDEN_PRINT") && threads == 1)
      std::printf("  {\"%s\", 0x%016llXULL},\n", name.c_str(), static_cast<unsigned long long>(hash));
    EXPECT_EQ(hash, golden(name)) << name << " at " << threads << " threads: the cylinders changed";
  }
}

} // namespace

TEST(CylinderGolden, SimulatedSweeps)
{
  checkCase("objects", 1);
  checkCase("objects", 3);
  checkCase("office", 1);
  checkCase("corridor", 1);
  checkCase("hall", 1);
}

TEST(CylinderGolden, FreeAxesWhenUpIsUnknown)
{
  checkCase("objects", 1, true);
}
