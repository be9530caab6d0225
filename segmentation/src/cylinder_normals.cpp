// SPDX-License-Identifier: BSD-3-Clause
// Cylinder stage 1: a normal per point from the PCA of its neighbourhood.
#include "cylinders/stages.h"
#include "cylinders/voxel_hash.h"

#include <Eigen/Eigenvalues>

#include <limits>

namespace roomscan::cylinders {

namespace {
constexpr std::size_t kPerVoxel = 8; ///< most neighbours taken from one voxel: plenty for a 3x3 covariance
} // namespace

std::vector<Eigen::Vector3f>
estimateNormals(const std::vector<Eigen::Vector3f>& points, const std::vector<std::vector<int>>& clusters, float radius)
{
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> normals(points.size(), nan);
  const VoxelHash hash(points, radius);
  const float r2 = radius * radius;
  for (const auto& cluster : clusters)
    for (const int i : cluster) {
      const Eigen::Vector3f& p = points[i];
      // Moments about p itself, in double: the neighbourhood is small against the coordinates.
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
      int count = 0;
      hash.forNeighbours(
        p,
        [&](int j) {
          const Eigen::Vector3f d = points[j] - p;
          if (d.squaredNorm() > r2)
            return;
          const Eigen::Vector3d dd = d.cast<double>();
          sum += dd;
          outer += dd * dd.transpose();
          ++count;
        },
        kPerVoxel);
      if (count < 5)
        continue;
      const Eigen::Vector3d mean = sum / count;
      const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      normals[i] = eig.eigenvectors().col(0).cast<float>().normalized();
    }
  return normals;
}

} // namespace roomscan::cylinders
