// SPDX-License-Identifier: BSD-3-Clause
// Benchmarks of the simulator: one default office sweep (target <= 20 ms, one thread) and rays/s against a
// 100k-triangle mesh (target >= 2M rays/s, one thread).
#include <roomscan/sim/ray_caster.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace {

/** One full sweep of a built-in scene, default scanner and noise, single-threaded. */
void
BM_SimulateSweep(benchmark::State& state, const std::string& scene_name)
{
  const auto scene = roomscan::Scene::load(scene_name);
  roomscan::VirtualTiltScanner::Params p;
  p.threads = 1;
  const roomscan::VirtualTiltScanner sim(scene, p);
  std::size_t beams = 0, valid = 0;
  for (auto _ : state) {
    const auto sweeps = sim.simulate(1);
    benchmark::DoNotOptimize(sweeps.data());
    beams = sweeps[0].cloud.size();
    valid = 0;
    for (const auto& q : sweeps[0].cloud)
      valid += std::isfinite(q.x) ? 1 : 0;
  }
  state.counters["beams"] = static_cast<double>(beams);
  state.counters["valid"] = static_cast<double>(valid);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * beams));
}

/** The lead-in-free sweep alone: the measurements between the first two turning points. */
void
BM_SimulateRangeOneSweep(benchmark::State& state)
{
  const auto scene = roomscan::Scene::load("office");
  roomscan::VirtualTiltScanner::Params p;
  p.threads = 1;
  const roomscan::VirtualTiltScanner sim(scene, p);
  const std::int64_t first = sim.turnMeasurement(0), count = sim.turnMeasurement(1) - first;
  for (auto _ : state) {
    const auto sweep = sim.simulateRange(first, count);
    benchmark::DoNotOptimize(sweep.cloud.points.data());
  }
  state.counters["beams"] = static_cast<double>(count * p.scanner.beams());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * count * p.scanner.beams()));
}

roomscan::Shape
triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  roomscan::Shape t;
  t.type = roomscan::Shape::Type::triangle;
  t.face = 0;
  t.o = a;
  t.e1 = b - a;
  t.e2 = c - a;
  return t;
}

/** A UV sphere of radius 2 m with 250 x 200 quads = 100,000 triangles (the pole rows are slivers). */
std::vector<roomscan::Shape>
sphereMesh()
{
  constexpr int kLon = 250, kLat = 200;
  auto vertex = [](int i, int j) {
    const double phi = 2.0 * M_PI * i / kLon, theta = M_PI * j / kLat;
    return Eigen::Vector3d(2.0 * std::sin(theta) * std::cos(phi), 2.0 * std::sin(theta) * std::sin(phi),
                           2.0 * std::cos(theta));
  };
  std::vector<roomscan::Shape> shapes;
  shapes.reserve(2 * kLon * kLat);
  for (int j = 0; j < kLat; ++j)
    for (int i = 0; i < kLon; ++i) {
      shapes.push_back(triangle(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)));
      shapes.push_back(triangle(vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1)));
    }
  return shapes;
}

/** A 10 x 10 m height field of 224 x 224 quads = 100,352 triangles with 0.3 m bumps. */
std::vector<roomscan::Shape>
terrainMesh()
{
  constexpr int kN = 224;
  auto vertex = [](int i, int j) {
    const double x = 10.0 * i / kN - 5.0, y = 10.0 * j / kN - 5.0;
    return Eigen::Vector3d(x, y, 0.3 * std::sin(1.7 * x) * std::cos(1.3 * y));
  };
  std::vector<roomscan::Shape> shapes;
  shapes.reserve(2 * kN * kN);
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      shapes.push_back(triangle(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)));
      shapes.push_back(triangle(vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1)));
    }
  return shapes;
}

struct Ray
{
  Eigen::Vector3d o, d;
};

/** Rays for each mesh: 0 = sphere from inside (every ray hits), 1 = sphere from outside (~half miss),
  * 2 = terrain from 1.5 m above, looking down within 80 deg of the vertical (a scanner over a floor). */
std::vector<Ray>
makeRays(int kind, std::size_t n)
{
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Ray> rays(n);
  for (auto& r : rays) {
    if (kind == 0) {
      r.o = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5;
      r.d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    } else if (kind == 1) {
      r.o = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * 6.0;
      r.d = (Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3.0 - r.o).normalized();
    } else {
      r.o = Eigen::Vector3d(u(rng) * 2.0, u(rng) * 2.0, 1.5);
      Eigen::Vector3d d(g(rng), g(rng), -std::abs(g(rng)));
      d.normalize();
      if (d.z() > -std::cos(80.0 * M_PI / 180.0))
        d = Eigen::Vector3d(d.x(), d.y(), -1.0).normalized();
      r.d = d;
    }
  }
  return rays;
}

void
BM_MeshRays(benchmark::State& state)
{
  const int kind = static_cast<int>(state.range(0));
  roomscan::RayCaster caster;
  caster.build(kind == 2 ? terrainMesh() : sphereMesh());
  const auto rays = makeRays(kind, 1 << 16);
  std::size_t hits = 0, k = 0;
  for (auto _ : state) {
    const Ray& r = rays[k++ & (rays.size() - 1)];
    const auto hit = caster.cast(r.o, r.d, 20.0);
    hits += hit.face >= 0 ? 1 : 0;
    benchmark::DoNotOptimize(hit);
  }
  state.counters["triangles"] = static_cast<double>(caster.size());
  state.counters["nodes"] = static_cast<double>(caster.nodeCount());
  state.counters["hit_rate"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
  state.counters["rays_per_s"] =
    benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

/** Building the hierarchies over a 100k-triangle mesh (binned SAH, collapse to 8-wide nodes). */
void
BM_BuildMesh(benchmark::State& state)
{
  const auto shapes = sphereMesh();
  for (auto _ : state) {
    roomscan::RayCaster caster;
    caster.build(shapes);
    benchmark::DoNotOptimize(caster.nodeCount());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * shapes.size()));
}

} // namespace

BENCHMARK_CAPTURE(BM_SimulateSweep, office, std::string("office"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateSweep, corridor, std::string("corridor"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateSweep, hall, std::string("hall"))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulateRangeOneSweep)->Unit(benchmark::kMillisecond);
// Arg: 0 = sphere from inside, 1 = sphere from outside, 2 = terrain from above
BENCHMARK(BM_MeshRays)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_BuildMesh)->Unit(benchmark::kMillisecond);
