// SPDX-License-Identifier: BSD-3-Clause
// Cylinder stage 1: a normal per point from the PCA of its neighbourhood.
#include "cylinders/stages.h"
#include "cylinders/voxel_grid.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <limits>

namespace roomscan::cylinders {

namespace {

constexpr std::size_t kPerVoxel = 8; ///< most neighbours taken from one voxel: plenty for a 3x3 covariance

/** The neighbour candidates shared by the points of one voxel, copied together, by the voxel they came from. */
struct Candidates
{
  struct Box
  {
    Eigen::Vector3f lo;     ///< the voxel's lowest corner [m]
    std::size_t begin, end; ///< its candidates in points
  };
  std::vector<Eigen::Vector3f> points;
  std::vector<Box> boxes;
};

/** The neighbour candidates of the points of voxel v (edge `size`): of each voxel around it at most kPerVoxel
  * points, evenly spaced (dense voxels near the sensor then cost no more than far ones), with the box of the voxel
  * each came from. */
void
gatherCandidates(const VoxelGrid& grid, const std::vector<Eigen::Vector3f>& points, int v, float size, Candidates& out)
{
  out.points.clear();
  out.boxes.clear();
  for (const int* n = grid.neighboursBegin(v); n != grid.neighboursEnd(v); ++n) {
    const std::size_t count = grid.memberCount(*n);
    const std::size_t step = std::max<std::size_t>(1, (count + kPerVoxel - 1) / kPerVoxel);
    const int* members = grid.membersBegin(*n);
    const Eigen::Vector3f lo = (points[members[0]] / size).array().floor().matrix() * size;
    out.boxes.push_back({lo, out.points.size(), 0});
    for (std::size_t k = 0; k < count; k += step)
      out.points.push_back(points[members[k]]);
    out.boxes.back().end = out.points.size();
  }
}

/** The normal at p from the candidates within radius (also the voxels' edge); NaN when fewer than 5. Voxels
  * whose box lies farther than radius are skipped: none of their points could count. */
Eigen::Vector3f
normalAt(const Eigen::Vector3f& p, const Candidates& candidates, float radius)
{
  const float r2 = radius * radius;
  // Moments about p itself, in double: the neighbourhood is small against the coordinates.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int count = 0;
  for (const auto& box : candidates.boxes) {
    const Eigen::Vector3f gap =
      (box.lo - p).cwiseMax(Eigen::Vector3f::Zero()).cwiseMax(p - box.lo - Eigen::Vector3f::Constant(radius));
    if (gap.squaredNorm() > 1.001f * r2) // (the margin covers the rounding of the box's corner)
      continue;
    for (std::size_t k = box.begin; k < box.end; ++k) {
      const Eigen::Vector3f d = candidates.points[k] - p;
      if (d.squaredNorm() > r2)
        continue;
      const Eigen::Vector3d dd = d.cast<double>();
      sum += dd;
      outer += dd * dd.transpose();
      ++count;
    }
  }
  if (count < 5)
    return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  return eig.eigenvectors().col(0).cast<float>().normalized();
}

} // namespace

std::vector<Eigen::Vector3f>
estimateNormals(const std::vector<Eigen::Vector3f>& points, const std::vector<std::vector<int>>& clusters, float radius)
{
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> normals(points.size(), nan);
  std::vector<char> wanted(points.size(), 0);
  for (const auto& cluster : clusters)
    for (const int i : cluster)
      wanted[i] = 1;
  std::vector<int> all(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    all[i] = static_cast<int>(i);
  // Voxels of edge radius: the neighbours within radius of a point lie in the 27 voxels around its own, and all
  // points of one voxel share that candidate list.
  const VoxelGrid grid(points, all, radius);
  Candidates candidates;
  for (std::size_t v = 0; v < grid.size(); ++v) {
    const int* first = grid.membersBegin(static_cast<int>(v));
    const int* last = grid.membersEnd(static_cast<int>(v));
    if (std::none_of(first, last, [&](int i) { return wanted[i] != 0; }))
      continue;
    gatherCandidates(grid, points, static_cast<int>(v), radius, candidates);
    for (const int* i = first; i != last; ++i)
      if (wanted[*i])
        normals[*i] = normalAt(points[*i], candidates, radius);
  }
  return normals;
}

} // namespace roomscan::cylinders
