// SPDX-License-Identifier: BSD-3-Clause
// CPU time of GridPlaneSegmentation on one simulated sweep of each default scene, 1 thread (target <= 5 ms).
// roomscan_bench measures wall time next to the peers; this one counts CPU time, which another process on the
// machine does not inflate, so that changes can be compared while the machine is busy.
#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <benchmark/benchmark.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/point_types.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/** The default sweep of a built-in scene at the given noise [m], noise seed 11 (not one of roomscan_bench's sweeps, which
  * are seeded 7 + their index in evaluation_sweeps.h). */
Cloud::ConstPtr
sweep(const std::string& scene_name, double noise)
{
  static std::map<std::pair<std::string, double>, Cloud::Ptr> cache;
  Cloud::Ptr& cloud = cache[{scene_name, noise}];
  if (!cloud) {
    roomscan::VirtualTiltScanner::Params p;
    p.noise_sigma = noise;
    p.seed = 11;
    const roomscan::Scene scene = roomscan::Scene::load(scene_name); // the scanner keeps a reference to it
    const roomscan::VirtualTiltScanner sim(scene, p);
    const roomscan::SimulatedSweep s = sim.simulate(1)[0];
    cloud = std::make_shared<Cloud>();
    pcl::copyPointCloud(s.cloud, *cloud);
  }
  return cloud;
}

void
BM_GridPlaneSegmentation(benchmark::State& state, const std::string& scene_name, double noise)
{
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  const Cloud::ConstPtr cloud = sweep(scene_name, noise);
  roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg; // reused, as a robot segmenting sweep after sweep would
  seg.setNumberOfThreads(1);
  seg.setInputCloud(cloud);
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  for (auto _ : state) {
    seg.segment(coefficients, inliers);
    benchmark::DoNotOptimize(inliers.data());
  }
  state.counters["planes"] = static_cast<double>(coefficients.size());
  state.counters["points"] = static_cast<double>(cloud->size());
}

} // namespace

BENCHMARK_CAPTURE(BM_GridPlaneSegmentation, office_1cm, std::string("office"), 0.01)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GridPlaneSegmentation, corridor_1cm, std::string("corridor"), 0.01)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GridPlaneSegmentation, hall_1cm, std::string("hall"), 0.01)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GridPlaneSegmentation, office_3cm, std::string("office"), 0.03)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
