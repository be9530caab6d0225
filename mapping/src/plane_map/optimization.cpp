// SPDX-License-Identifier: BSD-3-Clause
#include "optimization.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <Eigen/Eigenvalues>

#include <array>
#include <map>
#include <memory>
#include <set>

namespace roomscan {
namespace plane_map {

namespace {

/** The exact point-to-plane cost of one observation's inliers (see optimizeMap), 4 residuals. */
struct ObservationCost
{
  double scale;      // sqrt(N) / sigma
  Eigen::Vector3d c; // centroid, sensor frame
  Eigen::Matrix3d L; // scatter = L L^T, sensor frame

  template<typename T>
  bool operator()(const T* q, const T* t, const T* n, const T* d, T* r) const
  {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(t), normal(n);
    const Eigen::Matrix<T, 3, 1> centre = rotation * c.cast<T>() + translation;
    const Eigen::Matrix<T, 3, 1> local = rotation.conjugate() * normal;
    r[0] = T(scale) * (normal.dot(centre) - d[0]);
    const Eigen::Matrix<T, 3, 1> spread = L.transpose().cast<T>() * local;
    for (int k = 0; k < 3; ++k)
      r[k + 1] = T(scale) * spread[k];
    return true;
  }
};

/** A weak prior towards a pose: 2 vec(q0^-1 q) and t - t0, over sigma. */
struct PosePrior
{
  Eigen::Quaterniond q0;
  Eigen::Vector3d t0;
  double inverse_sigma;

  template<typename T>
  bool operator()(const T* q, const T* t, T* r) const
  {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Quaternion<T> delta = q0.conjugate().cast<T>() * rotation;
    for (int k = 0; k < 3; ++k) {
      r[k] = T(2.0 * inverse_sigma) * delta.vec()[k];
      r[k + 3] = T(inverse_sigma) * (t[k] - T(t0[k]));
    }
    return true;
  }
};

Eigen::Matrix3d
squareRoot(const Eigen::Matrix3d& scatter)
{
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

} // namespace

Optimization
optimizeMap(const std::vector<MapPlane>& planes, const std::vector<MapPose>& poses, const PlaneMapParams& params)
{
  Optimization out;
  for (const MapPose& p : poses)
    out.poses[p.sweep] = p.pose;
  if (poses.empty())
    return out;
  // Pose blocks: quaternion (x, y, z, w, Eigen's order) and translation; stable addresses for Ceres.
  std::map<int, std::array<double, 7>> pose_blocks;
  for (const MapPose& p : poses) {
    const Eigen::Quaterniond q(p.pose.linear());
    pose_blocks[p.sweep] = {
      q.x(), q.y(), q.z(), q.w(), p.pose.translation().x(), p.pose.translation().y(), p.pose.translation().z()};
  }
  std::vector<std::array<double, 4>> plane_blocks;
  plane_blocks.reserve(planes.size());

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::EigenQuaternionManifold quaternion;
  ceres::SphereManifold<3> sphere;
  std::set<int> used;
  for (const MapPlane& m : planes) {
    if (m.sweeps.size() < 2)
      continue; // a plane one sweep saw says nothing about the poses
    plane_blocks.push_back({m.normal.x(), m.normal.y(), m.normal.z(), m.d});
    double* block = plane_blocks.back().data();
    for (const MapObservation& o : m.observations) {
      auto it = pose_blocks.find(o.sweep);
      if (it == pose_blocks.end())
        continue;
      auto* cost = new ceres::AutoDiffCostFunction<ObservationCost, 4, 4, 3, 3, 1>(
        new ObservationCost{std::sqrt(o.points) / o.sigma, o.centroid, squareRoot(o.scatter)});
      problem.AddResidualBlock(cost, nullptr, it->second.data(), it->second.data() + 4, block, block + 3);
      used.insert(o.sweep);
    }
    problem.SetManifold(block, &sphere);
  }
  if (used.size() < 2)
    return out;
  const int fixed = used.count(poses.front().sweep) ? poses.front().sweep : *used.begin();
  for (int sweep : used) {
    double* block = pose_blocks[sweep].data();
    problem.SetManifold(block, &quaternion);
    if (sweep == fixed) {
      problem.SetParameterBlockConstant(block);
      problem.SetParameterBlockConstant(block + 4);
      continue;
    }
    const Eigen::Isometry3d& start = out.poses[sweep];
    auto* prior = new ceres::AutoDiffCostFunction<PosePrior, 6, 4, 3>(
      new PosePrior{Eigen::Quaterniond(start.linear()), start.translation(), 1.0 / params.pose_prior_sigma});
    problem.AddResidualBlock(prior, nullptr, block, block + 4);
  }

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.num_threads = 1; // the same result at any --threads
  options.max_num_iterations = params.optimize_iterations;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.ran = true;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable())
    return out;
  for (int sweep : used) {
    const auto& b = pose_blocks[sweep];
    const Eigen::Quaterniond q(b[3], b[0], b[1], b[2]);
    out.poses[sweep] = Eigen::Translation3d(b[4], b[5], b[6]) * q.normalized();
  }
  return out;
}

} // namespace plane_map
} // namespace roomscan
