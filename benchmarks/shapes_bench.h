// SPDX-License-Identifier: BSD-3-Clause
// Cylinders and cuboids from one sweep: simulated sweeps with the truth of their solids, the scores against it
// (shared by roomscan_bench --shapes and the known-answer tests), and the bench's entry point.
#pragma once

#include <roomscan/point_types.h>
#include <roomscan/segmentation/cylinder_core.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace roomscan::shapes_eval {

/** \brief One simulated sweep with the truth of the scene's cylinders and boxes in the sweep's frame. */
struct ShapeSweep
{
  pcl::PointCloud<PointScan>::Ptr cloud;
  std::vector<int> faces;          ///< scene face id per point, -1 for no return
  SceneSolids truth;               ///< in the sweep's frame
  std::vector<int> truth_cylinder; ///< per point: the index of the cylinder whose side it hit, -1 else
};

/** \brief Simulates one sweep of scene at `position` (finite) and `yaw_deg`, optionally moved by T. */
inline ShapeSweep
simulateShapeSweep(const Scene& scene, VirtualTiltScanner::Params params,
                   const Eigen::Isometry3f& T = Eigen::Isometry3f::Identity())
{
  if (!params.position.allFinite())
    params.position = scene.defaultPosition();
  if (!std::isfinite(params.yaw_deg))
    params.yaw_deg = scene.defaultYaw() * 180.0 / M_PI;
  const VirtualTiltScanner sim(scene, params);
  SimulatedSweep sweep = sim.simulate(1)[0];
  std::vector<GroundTruthPlane> unused;
  if (!T.matrix().isIdentity())
    transformSweep(T, sweep, unused);
  ShapeSweep out;
  const Eigen::Isometry3d pose =
    Eigen::Translation3d(params.position) * Eigen::AngleAxisd(params.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d sensor = Eigen::Translation3d(sweep.cloud.sensor_origin_.head<3>().cast<double>()) *
                                   sweep.cloud.sensor_orientation_.cast<double>();
  out.truth = scene.solidsInFrame(pose * sensor.inverse());
  out.truth_cylinder.assign(sweep.faces.size(), -1);
  for (std::size_t i = 0; i < sweep.faces.size(); ++i) {
    const int c = sweep.faces[i] >= 0 ? scene.cylinderOfFace(sweep.faces[i]) : -1;
    if (c >= 0 && scene.solids().cylinders[c].side_face == sweep.faces[i])
      out.truth_cylinder[i] = c;
  }
  out.cloud = std::make_shared<pcl::PointCloud<PointScan>>(std::move(sweep.cloud));
  out.faces = std::move(sweep.faces);
  return out;
}

/** \brief How one true cylinder was found. */
struct CylinderMatch
{
  int truth = -1;               ///< index in ShapeSweep::truth.cylinders
  std::size_t truth_points = 0; ///< points of the sweep on its side
  int found = -1;               ///< index of the detected cylinder that matches it, -1: missed
  double radius_error = 0.0;    ///< |found - true| [m]
  double axis_error_deg = 0.0;  ///< angle between the axes [deg]
  double position_error = 0.0;  ///< distance of the found axis from the true one, at the true mid-height [m]
};

/** \brief Scores of the detected cylinders against the truth. */
struct CylinderScores
{
  std::vector<CylinderMatch> matches; ///< one per true cylinder with >= min_truth_points points
  int detected = 0;                   ///< detected cylinders
  int false_positives = 0; ///< detected cylinders mostly on no true cylinder's side, or on one already matched
};

/** \brief A detected cylinder matches the true cylinder that holds most of its inliers, when that is more than
  * half of them; true cylinders with fewer than min_truth_points points in the sweep are not scored. */
inline CylinderScores
scoreCylinders(const ShapeSweep& sweep, const std::vector<Cylinder>& found, std::size_t min_truth_points = 300)
{
  CylinderScores s;
  s.detected = static_cast<int>(found.size());
  std::vector<std::size_t> points(sweep.truth.cylinders.size(), 0);
  for (const int c : sweep.truth_cylinder)
    if (c >= 0)
      ++points[c];
  std::map<int, int> match_of_truth;
  for (std::size_t t = 0; t < points.size(); ++t)
    if (points[t] >= min_truth_points) {
      match_of_truth[static_cast<int>(t)] = static_cast<int>(s.matches.size());
      CylinderMatch m;
      m.truth = static_cast<int>(t);
      m.truth_points = points[t];
      s.matches.push_back(m);
    }
  for (std::size_t k = 0; k < found.size(); ++k) {
    std::map<int, std::size_t> votes;
    for (const int i : found[k].inliers)
      if (sweep.truth_cylinder[i] >= 0)
        ++votes[sweep.truth_cylinder[i]];
    int best = -1;
    std::size_t best_votes = 0;
    for (const auto& [t, v] : votes)
      if (v > best_votes) {
        best = t;
        best_votes = v;
      }
    if (best < 0 || 2 * best_votes <= found[k].inliers.size()) {
      ++s.false_positives;
      continue;
    }
    const auto it = match_of_truth.find(best);
    if (it == match_of_truth.end())
      continue; // a true cylinder too small to be scored: neither a hit nor a false positive
    CylinderMatch& m = s.matches[it->second];
    if (m.found >= 0) {
      ++s.false_positives; // a second cylinder on the same true one
      continue;
    }
    const SceneCylinder& truth = sweep.truth.cylinders[best];
    const Eigen::Vector3d axis = found[k].axis.cast<double>(), point = found[k].axis_point.cast<double>();
    const Eigen::Vector3d mid = truth.base + truth.axis * (truth.height / 2);
    const Eigen::Vector3d on_found = point + axis * axis.dot(mid - point);
    const Eigen::Vector3d off = on_found - truth.base;
    m.found = static_cast<int>(k);
    m.radius_error = std::abs(found[k].radius - truth.radius);
    m.axis_error_deg = std::acos(std::min(1.0, std::abs(axis.dot(truth.axis)))) * 180.0 / M_PI;
    m.position_error = (off - truth.axis * truth.axis.dot(off)).norm();
  }
  return s;
}

/** \brief An oriented box: centre, edge lengths and rows of unit axes (the form of roomscan::Cuboid). */
struct OrientedBox
{
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity(); ///< rows
};

inline bool
insideBox(const OrientedBox& b, const Eigen::Vector3d& p)
{
  const Eigen::Vector3d local = b.axes * (p - b.center);
  return (local.cwiseAbs().array() <= b.size.array() / 2 + 1e-12).all();
}

/** \brief Intersection over union of two oriented boxes, by a regular grid of samples (steps^3) in each: exact for
  * the volumes, within about 3/steps for the intersection. */
inline double
boxIoU(const OrientedBox& a, const OrientedBox& b, int steps = 40)
{
  const double va = a.size.prod(), vb = b.size.prod();
  if (!(va > 0.0) || !(vb > 0.0))
    return 0.0;
  const auto share_inside = [&](const OrientedBox& from, const OrientedBox& of) {
    std::size_t in = 0;
    for (int i = 0; i < steps; ++i)
      for (int j = 0; j < steps; ++j)
        for (int k = 0; k < steps; ++k) {
          const Eigen::Vector3d f((i + 0.5) / steps - 0.5, (j + 0.5) / steps - 0.5, (k + 0.5) / steps - 0.5);
          in += insideBox(of, from.center + from.axes.transpose() * f.cwiseProduct(from.size)) ? 1 : 0;
        }
    return static_cast<double>(in) / (static_cast<double>(steps) * steps * steps);
  };
  // Average the two estimates of the intersection's volume, one sampled in each box.
  const double inter = 0.5 * (share_inside(a, b) * va + share_inside(b, a) * vb);
  return inter / (va + vb - inter);
}

/** \brief The furniture of a scene: its boxes grouped by the id before the first '_' (a desk and its legs), each
  * group's bounding box in the frame of its first box (every box of a group turned alike), and its points. */
struct Furniture
{
  std::string name;
  OrientedBox box;
  std::size_t points = 0; ///< of the sweep on any of its boxes
};

/** \brief furnitureOf() of boxes (the scene's solids().boxes in some frame, in their order) and the scene face ids
  * of points (-1 none), for the points of several sweeps together. */
inline std::vector<Furniture>
furnitureOf(const Scene& scene, const std::vector<SceneBox>& boxes, const std::vector<int>& faces)
{
  std::vector<Furniture> out;
  std::map<std::string, std::size_t> index;
  std::vector<Eigen::Vector3d> lo, hi;
  for (const SceneBox& b : boxes) {
    const std::string group = b.id.substr(0, b.id.find('_'));
    if (!index.count(group)) {
      index[group] = out.size();
      Furniture f;
      f.name = group;
      f.box.axes = b.axes.transpose();
      out.push_back(f);
      lo.push_back(Eigen::Vector3d::Constant(INFINITY));
      hi.push_back(Eigen::Vector3d::Constant(-INFINITY));
    }
    const std::size_t g = index[group];
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d f((c & 1) ? 0.5 : -0.5, (c & 2) ? 0.5 : -0.5, (c & 4) ? 0.5 : -0.5);
      const Eigen::Vector3d corner = b.center + b.axes * f.cwiseProduct(b.size);
      lo[g] = lo[g].cwiseMin(out[g].box.axes * corner);
      hi[g] = hi[g].cwiseMax(out[g].box.axes * corner);
    }
  }
  for (std::size_t g = 0; g < out.size(); ++g) {
    out[g].box.center = out[g].box.axes.transpose() * (0.5 * (lo[g] + hi[g]));
    out[g].box.size = hi[g] - lo[g];
  }
  for (const int f : faces) {
    const int b = f >= 0 ? scene.boxOfFace(f) : -1;
    if (b >= 0)
      ++out[index[scene.solids().boxes[b].id.substr(0, scene.solids().boxes[b].id.find('_'))]].points;
  }
  return out;
}

inline std::vector<Furniture>
furnitureOf(const Scene& scene, const ShapeSweep& sweep)
{
  return furnitureOf(scene, sweep.truth.boxes, sweep.faces);
}

/** \brief Least points on a face for it to count as seen (topAndSideSeen). */
constexpr int kMinFacePoints = 100;

/** \brief Whether the points see the top of a piece of furniture and at least one of its sides: kMinFacePoints or
  * more points on the +z face of its highest box, and on a +-x or +-y face of any of its boxes (issue 21's target:
  * "every box whose top and at least one side the sweep sees"). \param[in] boxes as furnitureOf()'s
  * \param[in] points_on the points per scene face id */
inline bool
topAndSideSeen(const Scene& scene, const std::vector<SceneBox>& boxes, const Furniture& f,
               const std::map<int, int>& points_on)
{
  const auto on = [&](int face) {
    const auto it = points_on.find(face);
    return it == points_on.end() ? 0 : it->second;
  };
  const double top = (f.box.axes * f.box.center).z() + 0.5 * f.box.size.z();
  bool top_seen = false, side_seen = false;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const SceneBox& b = boxes[k];
    if (b.id.substr(0, b.id.find('_')) != f.name)
      continue;
    const int first = scene.solids().boxes[k].first_face; // +x -x +y -y +z -z
    for (int side = 0; side < 4; ++side)
      side_seen = side_seen || on(first + side) >= kMinFacePoints;
    const bool highest = std::abs((f.box.axes * b.center).z() + 0.5 * b.size.z() - top) < 0.02;
    top_seen = top_seen || (highest && on(first + 4) >= kMinFacePoints);
  }
  return top_seen && side_seen;
}

} // namespace roomscan::shapes_eval

namespace roomscan::bench {

/** \brief roomscan_bench --shapes [--runs N] [--no-pcl] [--no-cgal] [--boxes]: cylinders and cuboids against the simulator's
  * truth, PCL's cylinder RANSAC and (when built with CGAL) CGAL's Efficient RANSAC, printed as a table.
  * \return the process exit code */
int runShapesBench(int argc, char** argv);

} // namespace roomscan::bench
