// SPDX-License-Identifier: BSD-3-Clause
// Auto up on simulated sweeps at random sensor orientations: the fraction of floor, ceiling and wall faces the
// classifier names right when it has to find up from the planes alone (PlaneClassifier::setAutoUp), for
// tests/segmentation/test_auto_up.cpp (the README's table and its floors). Its poses and its scoring of faces are
// those of tests/segmentation/test_room_primitives.cpp too.
#pragma once

#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>
#include <roomscan/scan_origin.h>

#include <pcl/common/io.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <Eigen/Geometry>

#include <map>
#include <random>
#include <string>
#include <vector>

namespace roomscan {
namespace evaluation {

/** A sensor pose in one of the built-in scenes (scanner at 1.0-1.4 m, as a robot carries it). */
struct ScenePose
{
  const char* scene;
  Eigen::Vector3d position;
  double yaw_deg;
};

inline const std::vector<ScenePose>&
classifierPoses()
{
  static const std::vector<ScenePose> poses = {
    {"office", {-1.5, 0.5, 1.4}, 0.0},    {"office", {0.3, -0.6, 1.2}, 25.0},   {"office", {-2.5, -1.0, 1.0}, -20.0},
    {"corridor", {-8.0, -0.2, 1.0}, 0.0}, {"corridor", {0.0, 0.0, 1.2}, 180.0}, {"corridor", {4.0, -0.3, 1.0}, 170.0},
    {"hall", {-1.0, 0.5, 1.0}, 0.0},      {"hall", {0.0, -2.0, 1.2}, 45.0},     {"hall", {-4.0, 2.0, 1.4}, -30.0},
  };
  return poses;
}

/** The ground-truth face holding most of a plane's inliers; -1 when that is no significant planar face. */
inline int
majorityFace(const Plane& plane, const std::vector<int>& gt_labels)
{
  std::map<int, int> votes;
  for (auto i : plane.inliers)
    ++votes[gt_labels[i]];
  const auto best =
    std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  return best == votes.end() ? -1 : best->first;
}

/** Whether a plane on a floor, ceiling or wall face is large enough to be told (10 cells each; a wall piece of less
  * than wall_min_area, e.g. seen only above a cupboard, is not told from furniture).
  */
inline bool
structuralFaceToTell(const GroundTruthPlane& truth, const Plane& plane, const PlaneClassifier::Params& params)
{
  return (truth.label == PlaneClass::floor || truth.label == PlaneClass::ceiling || truth.label == PlaneClass::wall) &&
         truth.cells >= 10 && plane.support_cells.size() >= 10 &&
         (truth.label != PlaneClass::wall || plane.area() >= params.wall_min_area);
}

/** Counts of one scene's floor, ceiling and wall faces (those large enough to be told: 10 cells, a wall of
  * wall_min_area) over all its orientations.
  */
struct UpCounts
{
  int faces = 0;   ///< scored faces
  int right = 0;   ///< given their class
  int unknown = 0; ///< called unknown (the classifier said it could not tell up)
  int wrong = 0;   ///< given another class
  int sweeps = 0;
  int axis_unknown = 0; ///< sweeps where the vertical axis was unclear
  int sign_unknown = 0; ///< sweeps where only the sign was unclear
  int up_off = 0;       ///< sweeps whose axis was known but more than 10 deg off the truth (or upside down)
};

/** A uniformly random rotation about the sensor (the sensor mounted any way up). */
inline Eigen::Isometry3f
randomOrientation(std::mt19937& rng, const Eigen::Vector3f& sensor)
{
  std::normal_distribution<float> n(0.0f, 1.0f);
  Eigen::Quaternionf q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return Eigen::Translation3f(sensor) * q * Eigen::Translation3f(-sensor);
}

/** Simulates every classifierPoses() pose (1 cm noise), turns it by `orientations` random rotations (the first
  * one is the identity), extracts, classifies with auto up, and scores per scene. With `tilt_axis` the classifier
  * knows the axis the rows nodded about, as `roomscan extract` finds it (findScanAxis()).
  */
inline std::map<std::string, UpCounts>
evaluateAutoUp(int orientations, unsigned seed, bool tilt_axis = true)
{
  std::mt19937 rng(seed);
  std::map<std::string, UpCounts> counts;
  std::map<std::string, Scene> scenes;
  GridPlaneSegmentation<PointScan> seg;
  for (const ScenePose& pose : classifierPoses()) {
    if (!scenes.count(pose.scene))
      scenes.emplace(pose.scene, Scene::load(pose.scene));
    VirtualTiltScanner::Params p;
    p.position = pose.position;
    p.yaw_deg = pose.yaw_deg;
    p.noise_sigma = 0.01;
    const VirtualTiltScanner sim(scenes.at(pose.scene), p);
    const SimulatedSweep simulated = sim.simulate(1)[0];
    for (int k = 0; k < orientations; ++k) {
      SimulatedSweep sweep = simulated;
      std::vector<GroundTruthPlane> gt;
      const Eigen::Isometry3f T =
        k == 0 ? Eigen::Isometry3f::Identity() : randomOrientation(rng, sweep.cloud.sensor_origin_.head<3>());
      transformSweep(T, sweep, gt);
      std::vector<int> labels;
      sim.groundTruth(sweep, labels, gt);
      auto cloud = std::make_shared<pcl::PointCloud<PointScan>>(sweep.cloud);
      seg.setInputCloud(cloud);
      std::vector<Plane> planes;
      seg.extract(planes);
      PlaneClassifier classifier;
      classifier.setAutoUp(true);
      classifier.setSensorOrigin(cloud->sensor_origin_.head<3>());
      if (tilt_axis) {
        pcl::PointCloud<pcl::PointXYZ> xyz;
        pcl::copyPointCloud(*cloud, xyz);
        classifier.setTiltAxis(tiltAxisOf(findScanAxis(xyz, cloud->sensor_origin_.head<3>())));
      }
      classifier.classify(planes);
      UpCounts& c = counts[pose.scene];
      const PlaneClassifier::UpEstimate& est = classifier.getInfo().up_estimate;
      ++c.sweeps;
      c.axis_unknown += est.axis_known ? 0 : 1;
      c.sign_unknown += est.axis_known && !est.sign_known ? 1 : 0;
      const Eigen::Vector3f true_up = T.linear() * Eigen::Vector3f::UnitZ();
      c.up_off += est.axis_known && est.up.dot(true_up) < std::cos(10.0f * 0.01745329f) ? 1 : 0;
      std::map<int, const GroundTruthPlane*> by_id;
      for (const auto& g : gt)
        by_id[g.id] = &g;
      for (const auto& pl : planes) {
        const int face = majorityFace(pl, labels);
        if (face < 0 || !structuralFaceToTell(*by_id.at(face), pl, classifier.getParams()))
          continue;
        const GroundTruthPlane& truth = *by_id.at(face);
        ++c.faces;
        c.right += pl.label == truth.label ? 1 : 0;
        c.unknown += pl.label == PlaneClass::unknown ? 1 : 0;
        c.wrong += pl.label != truth.label && pl.label != PlaneClass::unknown ? 1 : 0;
      }
    }
  }
  return counts;
}

} // namespace evaluation
} // namespace roomscan
