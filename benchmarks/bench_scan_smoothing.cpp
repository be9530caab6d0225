// SPDX-License-Identifier: BSD-3-Clause
// Benchmark of ScanSmoothing on one 361 x 267 tilting-laser sweep of a box room (target: <= 1 ms, one thread).
#include <roomscan/filters/scan_smoothing.h>
#include <roomscan/point_types.h>

#include <benchmark/benchmark.h>
#include <pcl/common/io.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

namespace {

constexpr int kBeams = 361;
constexpr int kLines = 267;
constexpr float kMirrorOffset = 0.1f;

/** A sweep of a 6 x 5.5 x 2.5 m box room: 1 cm range noise, 2 % missing returns, tilt -60..+60 deg and
  * interpolated per beam from the firing time as TILT_UNIT.md describes (every beam has its own tilt).
  */
pcl::PointCloud<roomscan::PointScan>
roomSweep()
{
  std::mt19937 rng(42);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const Eigen::Vector3f lo(-2.0f, -3.0f, -0.8f), hi(4.0f, 2.5f, 1.7f);
  pcl::PointCloud<roomscan::PointScan> cloud(kBeams, kLines);
  cloud.is_dense = false;
  const double step = 120.0 / (kLines - 1) * M_PI / 180.0; // tilt per measurement [rad]
  for (int row = 0; row < kLines; ++row) {
    for (int beam = 0; beam < kBeams; ++beam) {
      const double fired = (beam % 2 ? 1.0 : 0.0) + beam * 0.5 / 360.0; // [mirror periods] after the start
      const float tilt = static_cast<float>(-60.0 * M_PI / 180.0 + step * (row + fired / 2.0));
      const float c = std::cos(tilt), s = std::sin(tilt);
      const Eigen::Vector3f centre(-kMirrorOffset * s, 0.0f, kMirrorOffset * c);
      const float a = static_cast<float>(beam * 0.5 * M_PI / 180.0);
      const Eigen::Vector3f d0(std::sin(a), -std::cos(a), 0.0f);
      const Eigen::Vector3f dir(d0.x() * c - d0.z() * s, d0.y(), d0.x() * s + d0.z() * c);
      float t = std::numeric_limits<float>::max();
      for (int k = 0; k < 3; ++k)
        if (dir[k] != 0.0f)
          t = std::min(t, ((dir[k] > 0.0f ? hi[k] : lo[k]) - centre[k]) / dir[k]);
      auto& p = cloud.at(beam, row);
      p.tilt = tilt;
      p.beam = static_cast<std::uint16_t>(beam);
      p.line = static_cast<std::uint32_t>(row);
      if (unit(rng) < 0.02f || t > 8.0f) {
        p.x = p.y = p.z = p.range = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      p.range = t + noise(rng);
      p.getVector3fMap() = centre + p.range * dir;
    }
  }
  return cloud;
}

template<typename PointT>
void
BM_ScanSmoothing(benchmark::State& state)
{
  auto input = std::make_shared<pcl::PointCloud<PointT>>();
  pcl::copyPointCloud(roomSweep(), *input);
  roomscan::ScanSmoothingParams params;
  params.window_size = static_cast<int>(state.range(0));
  if (state.range(1) == 0)
    params.max_range_jump = std::numeric_limits<float>::infinity();
  params.mirror_offset = state.range(2) ? kMirrorOffset : 0.0f;
  roomscan::ScanSmoothing<PointT> smoothing(params);
  smoothing.setInputCloud(input);
  pcl::PointCloud<PointT> output;
  for (auto _ : state) {
    smoothing.filter(output);
    benchmark::DoNotOptimize(output.points.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBeams * kLines);
}

/** The floor: copying the cloud, which any out-of-place filter does. */
template<typename PointT>
void
BM_CopyCloud(benchmark::State& state)
{
  pcl::PointCloud<PointT> input, output;
  pcl::copyPointCloud(roomSweep(), input);
  for (auto _ : state) {
    output = input;
    benchmark::DoNotOptimize(output.points.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBeams * kLines);
}

void
BM_ScanSmoothingCore(benchmark::State& state)
{
  const auto sweep = roomSweep();
  std::vector<float> ranges(sweep.size()), smoothed(sweep.size());
  for (std::size_t i = 0; i < sweep.size(); ++i)
    ranges[i] = sweep[i].range;
  roomscan::ScanSmoothingParams params;
  params.window_size = static_cast<int>(state.range(0));
  for (auto _ : state) {
    for (std::size_t row = 0; row < ranges.size(); row += kBeams)
      roomscan::smoothScanLine(ranges.data() + row, kBeams, params, smoothed.data() + row);
    benchmark::DoNotOptimize(smoothed.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBeams * kLines);
}

} // namespace

// Args: {window_size, edge-aware (1) or plain average (0), mirror offset 0.1 m (1) or 0 (0; PointScan only)}
BENCHMARK_TEMPLATE(BM_ScanSmoothing, pcl::PointXYZ)
  ->Args({5, 1, 0})
  ->Args({5, 0, 0})
  ->Args({11, 1, 0})
  ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_ScanSmoothing, pcl::PointXYZI)->Args({5, 1, 0})->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_ScanSmoothing, roomscan::PointScan)
  ->Args({5, 1, 0})
  ->Args({5, 1, 1})
  ->Args({5, 0, 1})
  ->Args({11, 1, 1})
  ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ScanSmoothingCore)->Arg(5)->Arg(11)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_CopyCloud, pcl::PointXYZ)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_CopyCloud, roomscan::PointScan)->Unit(benchmark::kMicrosecond);
