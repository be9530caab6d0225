// SPDX-License-Identifier: BSD-3-Clause
// The fixed set of simulated sweeps that roomscan_bench measures and the accuracy test (tests/segmentation/
// test_accuracy.cpp) holds to its floors: office, corridor and hall, each as simulated and in random orientations,
// at 1 cm and 3 cm range noise. One generator for both, so that the README's accuracy figures are what ctest checks.
#pragma once

#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace roomscan {
namespace evaluation {

/** A random rigid motion: a rotation by 0.3..3 rad about a random axis through pivot, then a shift of a few metres. */
inline Eigen::Isometry3f
randomPose(std::mt19937& rng, const Eigen::Vector3f& pivot)
{
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> angle(0.3f, 3.0f);
  const Eigen::Vector3f axis = Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized();
  return Eigen::Translation3f(2.0f * n(rng), 2.0f * n(rng), 2.0f * n(rng)) * Eigen::Translation3f(pivot) *
         Eigen::AngleAxisf(angle(rng), axis) * Eigen::Translation3f(-pivot);
}

/** One sweep of the set, with its ground truth in the frame the extractors see. */
struct Sweep
{
  std::string scene;
  double noise = 0;
  int pose = 0; ///< 0: as simulated; otherwise moved by randomPose()
  SimulatedSweep sweep;
  std::vector<int> gt_labels;
  std::vector<GroundTruthPlane> gt_planes;
};

inline Sweep
simulateSweep(const Scene& scene, double noise, int pose, std::uint64_t seed, std::mt19937& rng)
{
  VirtualTiltScanner::Params p;
  p.noise_sigma = noise;
  p.seed = seed;
  const VirtualTiltScanner sim(scene, p);
  Sweep s;
  s.scene = scene.name();
  s.noise = noise;
  s.pose = pose;
  s.sweep = sim.simulate(1)[0];
  if (pose > 0)
    transformSweep(randomPose(rng, s.sweep.cloud.sensor_origin_.head<3>()), s.sweep, s.gt_planes);
  sim.groundTruth(s.sweep, s.gt_labels, s.gt_planes);
  return s;
}

/** The noise levels of the set, in the order they are drawn. */
inline std::vector<double>
noiseLevels()
{
  return {0.01, 0.03};
}

/** The set: for each noise level, each scene and each of `poses` orientations (0 = as simulated), seeded 7, 8, ...
  * within a level; the orientations come from one generator seeded 2024 for all levels. When `each` is given it is
  * called with every sweep instead of keeping them all. */
template<typename Each>
void
forEachSweep(int poses, Each&& each)
{
  std::vector<Scene> scenes;
  for (const char* name : {"office", "corridor", "hall"})
    scenes.push_back(Scene::load(name));
  std::mt19937 rng(2024);
  for (double noise : noiseLevels()) {
    std::uint64_t index = 0;
    for (const auto& scene : scenes)
      for (int pose = 0; pose < poses; ++pose)
        each(simulateSweep(scene, noise, pose, 7 + index++, rng));
  }
}

} // namespace evaluation
} // namespace roomscan
