// SPDX-License-Identifier: BSD-3-Clause
#include "closed_form.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace roomscan {
namespace plane_registration {

Eigen::Matrix3d
weightedRotation(const std::vector<Eigen::Vector3d>& source_normals, const std::vector<Eigen::Vector3d>& target_normals,
                 const std::vector<double>& weights)
{
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < source_normals.size(); ++k)
    h += weights[k] * source_normals[k] * target_normals[k].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * fix * svd.matrixU().transpose();
}

Eigen::Vector3d
offsetTranslation(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& deltas,
                  const std::vector<double>& weights, const Eigen::Vector3d& prior, double prior_weight)
{
  Eigen::Matrix3d a = prior_weight * Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = prior_weight * prior;
  for (std::size_t k = 0; k < normals.size(); ++k) {
    a += weights[k] * normals[k] * normals[k].transpose();
    b += weights[k] * deltas[k] * normals[k];
  }
  return a.ldlt().solve(b);
}

Eigen::Isometry3d
closedFormPose(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
               const std::vector<std::pair<int, int>>& pairs, const Eigen::Vector3d& prior)
{
  std::vector<Eigen::Vector3d> ns, nt;
  std::vector<double> w, deltas;
  for (const auto& [s, t] : pairs) {
    ns.push_back(source[s].normal);
    nt.push_back(target[t].normal);
    w.push_back(std::min(source[s].weight, target[t].weight));
    deltas.push_back(target[t].d - source[s].d);
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = weightedRotation(ns, nt, w);
  // Relative prior weight: the planes' own weights are ~1e6-1e9, so 1e-6 of the largest only fills the null space.
  const double prior_weight = 1e-9 * (*std::max_element(w.begin(), w.end()));
  pose.translation() = offsetTranslation(nt, deltas, w, prior, prior_weight);
  return pose;
}

double
rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b)
{
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) * 0.5, -1.0, 1.0);
  return std::acos(c);
}

} // namespace plane_registration
} // namespace roomscan
