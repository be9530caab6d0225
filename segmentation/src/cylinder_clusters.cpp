// SPDX-License-Identifier: BSD-3-Clause
// Cylinder stage 2: connected clusters of the candidate points over touching voxels.
#include "cylinders/stages.h"
#include "cylinders/voxel_hash.h"

#include <algorithm>
#include <unordered_map>

namespace roomscan::cylinders {

std::vector<std::vector<int>>
clusterPoints(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& subset, float distance,
              int min_points)
{
  // Voxels of the subset's finite points, in order of their first point (so the clusters' order is the points').
  const VoxelHash hash(points, subset, distance);
  std::vector<Eigen::Vector3i> cells;
  std::vector<const std::vector<int>*> members;
  std::unordered_map<const std::vector<int>*, int> cell_index;
  for (const int i : subset) {
    if (!points[i].allFinite())
      continue;
    const Eigen::Vector3i c = hash.cellOf(points[i]);
    const std::vector<int>* list = hash.find(c);
    if (cell_index.emplace(list, static_cast<int>(cells.size())).second) {
      cells.push_back(c);
      members.push_back(list);
    }
  }
  // Breadth-first over voxels: each is visited once, with its 26 neighbours.
  std::vector<int> cluster_of(cells.size(), -1);
  std::vector<std::vector<int>> clusters;
  std::vector<int> queue;
  for (std::size_t seed = 0; seed < cells.size(); ++seed) {
    if (cluster_of[seed] >= 0)
      continue;
    const int id = static_cast<int>(clusters.size());
    std::vector<int> cluster;
    queue.assign(1, static_cast<int>(seed));
    cluster_of[seed] = id;
    while (!queue.empty()) {
      const int v = queue.back();
      queue.pop_back();
      cluster.insert(cluster.end(), members[v]->begin(), members[v]->end());
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz)
            if (const auto* list = hash.find(cells[v] + Eigen::Vector3i(dx, dy, dz))) {
              int& other = cluster_of[cell_index.at(list)];
              if (other < 0) {
                other = id;
                queue.push_back(cell_index.at(list));
              }
            }
    }
    std::sort(cluster.begin(), cluster.end());
    clusters.push_back(std::move(cluster));
  }
  clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                [&](const std::vector<int>& c) { return static_cast<int>(c.size()) < min_points; }),
                 clusters.end());
  return clusters;
}

} // namespace roomscan::cylinders
