// SPDX-License-Identifier: BSD-3-Clause
// Step 6: planes from the merged groups.
#include "planes.h"
#include "polygon.h"
#include "trimmed_refit.h"

#include <roomscan/polygon2d.h>
#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <algorithm>
#include <cmath>

namespace roomscan {
namespace grid_plane {

namespace {

/** The merged groups that are kept, with what their planes are fitted to. */
struct Groups
{
  std::vector<int> of_region;          ///< the kept group of every region, -1 for none
  std::vector<Moments> clear, all;     ///< per group: the moments its plane is fitted to, those of all its points
  std::vector<std::vector<int>> cells; ///< per group: its support cells, ascending, each once
};

Groups
keptGroups(const RefinedRegions& refined, const MergedRegions& merged, int min_cells)
{
  const int region_count = static_cast<int>(refined.planes.size());
  Groups all_groups;
  std::vector<int> group(region_count, -1);
  for (int i = 0; i < region_count; ++i) {
    const int root = merged.root[i];
    if (group[root] < 0) {
      group[root] = static_cast<int>(all_groups.clear.size());
      all_groups.clear.emplace_back();
      all_groups.all.emplace_back();
      all_groups.cells.emplace_back();
    }
    const int g = group[root];
    group[i] = g;
    all_groups.clear[g].add(refined.clear[i]);
    all_groups.all[g].add(refined.all[i]);
    all_groups.cells[g].insert(all_groups.cells[g].end(), refined.support[i].begin(), refined.support[i].end());
  }
  // A cell counts once for its group: the merged regions of a group share the cells along their borders (each
  // region keeps support wherever it holds enough points), and a cell counted twice would let a group of fewer
  // than min_cells cells pass as a plane.
  for (auto& gc : all_groups.cells) {
    std::sort(gc.begin(), gc.end());
    gc.erase(std::unique(gc.begin(), gc.end()), gc.end());
  }
  // Groups with too few cells get no plane; their points stay unlabelled.
  Groups kept;
  std::vector<int> keep(all_groups.clear.size(), -1);
  for (std::size_t g = 0; g < all_groups.clear.size(); ++g)
    if (static_cast<int>(all_groups.cells[g].size()) >= min_cells) {
      keep[g] = static_cast<int>(kept.clear.size());
      kept.clear.push_back(all_groups.clear[g]);
      kept.all.push_back(all_groups.all[g]);
      kept.cells.push_back(std::move(all_groups.cells[g]));
    }
  kept.of_region.resize(region_count);
  for (int i = 0; i < region_count; ++i)
    kept.of_region[i] = keep[group[i]];
  return kept;
}

} // namespace

void
boundPlane(const CellGrid& grid, const GridPlaneParams& p, Plane& pl)
{
  kernels::InlierBounds b;
  const kernels::PlaneFrame frame{pl.normal, pl.u, pl.v, pl.centroid, pl.d};
  const std::size_t n_in =
    kernels::simd::boundInliers(grid.points.data(), frame, p.inlier_distance, pl.inliers.data(), pl.inliers.size(), b);
  std::vector<Eigen::Vector2f> uv;
  if (p.outline != OutlineType::bbox) {
    uv.reserve(n_in);
    for (std::size_t j = 0; j < n_in; ++j)
      uv.push_back(pl.toPlane(grid.points[pl.inliers[j]]));
  }
  pl.inliers.resize(n_in);
  pl.box_min = b.box_min;
  pl.box_max = b.box_max;
  pl.rms = pl.inliers.empty() ? 0.0f : static_cast<float>(std::sqrt(b.sq / pl.inliers.size()));
  pl.rect_min = b.lo;
  pl.rect_max = b.hi;
  const bool flipped = pl.signedDistance(grid.viewpoint) < 0;
  pl.orientTowards(grid.viewpoint); // mirrors v (and the rectangle) when it flips the normal
  if (p.outline == OutlineType::bbox) {
    const auto c = pl.rectangleCorners();
    pl.outline.assign(c.begin(), c.end());
    return;
  }
  if (flipped)
    for (auto& q : uv)
      q.y() = -q.y();
  const std::vector<Eigen::Vector2f> poly =
    p.outline == OutlineType::hull ? convexHull2d(uv) : cellOutline(uv, p.cell_size);
  for (const auto& q : poly)
    pl.outline.push_back(pl.fromPlane(q));
}

std::vector<Plane>
buildPlanes(const CellGrid& grid, const RefinedRegions& refined, const MergedRegions& merged, const GridPlaneParams& p,
            float noise_sigma, std::vector<int>& label)
{
  const Groups groups = keptGroups(refined, merged, p.min_cells);
  const int kept = static_cast<int>(groups.clear.size());
  std::vector<Plane> planes(kept);
  for (int g = 0; g < kept; ++g) {
    const PlaneFit f = fitPca(groups.clear[g]);
    Plane& pl = planes[g];
    pl.normal = f.normal;
    pl.d = f.d;
    pl.centroid = f.centroid;
    pl.eigenvalues = f.eigenvalues;
    pl.setInPlaneAxes(f.major);
    for (int c : groups.cells[g])
      pl.support_cells.push_back(unpackKey(grid.keys[c]));
  }
  // Until the end, the inliers are positions in cell order (sequential access to the points).
  const int point_count = static_cast<int>(label.size());
#pragma omp parallel for schedule(static) num_threads(grid.threads)
  for (int k = 0; k < point_count; ++k)
    label[k] = label[k] >= 0 ? groups.of_region[label[k]] : -1;
  collectInliers(label.data(), label.size(), planes, grid.threads);
#pragma omp parallel num_threads(grid.threads)
  {
    std::vector<pcl::index_t> original; // scratch of the trimmed refit
#pragma omp for schedule(dynamic, 1)
    for (int g = 0; g < kept; ++g)
      trimmedRefit(grid, groups.all[g], groups.cells[g], p, noise_sigma, planes[g], original);
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(grid.threads)
  for (int g = 0; g < kept; ++g)
    boundPlane(grid, p, planes[g]);
  std::stable_sort(planes.begin(), planes.end(),
                   [](const Plane& a, const Plane& b) { return a.inliers.size() > b.inliers.size(); });
  planes.erase(std::remove_if(planes.begin(), planes.end(), [](const Plane& pl) { return pl.inliers.size() < 3; }),
               planes.end());
  for (int g = 0; g < static_cast<int>(planes.size()); ++g)
    planes[g].id = g;
  return planes;
}

} // namespace grid_plane
} // namespace roomscan
