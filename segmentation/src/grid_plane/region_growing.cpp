// SPDX-License-Identifier: BSD-3-Clause
// Step 3: region growing.
#include "region_growing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace roomscan {
namespace grid_plane {

namespace {

/** The planar cells by curvature (smallest first), ties by key: a strict order, so any sort gives it. */
std::vector<int>
rankSeeds(const CellGrid& grid, const std::vector<CellResult>& cells)
{
  struct Seed
  {
    float curvature; // computed once per cell rather than per comparison
    std::uint64_t key;
    int cell;
    bool operator<(const Seed& o) const { return curvature < o.curvature || (curvature == o.curvature && key < o.key); }
  };
  std::vector<Seed> ranked;
  ranked.reserve(
    static_cast<std::size_t>(std::count_if(cells.begin(), cells.end(), [](const CellResult& r) { return r.fit.ok; })));
  for (int c = 0; c < grid.cells(); ++c)
    if (cells[c].fit.ok) {
      const auto& e = cells[c].fit.eigenvalues;
      ranked.push_back(Seed{e[0] / std::max(1e-20f, e.sum()), grid.keys[c], c});
    }
  std::sort(ranked.begin(), ranked.end());
  std::vector<int> seeds(ranked.size());
  for (std::size_t j = 0; j < ranked.size(); ++j)
    seeds[j] = ranked[j].cell;
  return seeds;
}

/** Grows region r from seed s (breadth first); queue is scratch. */
void
growFrom(const CellGrid& grid, const CellFits& fits, int s, float cos_merge, Regions& out, std::vector<int>& queue)
{
  const std::vector<CellResult>& cells = fits.cells;
  const int r = out.size();
  out.cells.emplace_back();
  std::vector<int>& members = out.cells.back();
  PlaneFit plane = cells[s].fit;
  // The growing region's plane is refitted from its cells' centroids (weighted by inlier count): cheap, and
  // enough to keep a long region from drifting along a slowly curving surface.
  Moments m;
  auto addCell = [&](int c) {
    out.region_of[c] = r;
    members.push_back(c);
    m.add(cells[c].fit.centroid.cast<double>(), cells[c].inliers);
  };
  addCell(s);
  queue.assign(1, s);
  std::size_t refit_at = 4;
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    int nbs[27];
    const int count = grid.neighbourhood(queue[qi], nbs); // (the cell itself is in a region)
    for (int q = 0; q < count; ++q) {
      const int nb = nbs[q];
      if (out.region_of[nb] >= 0 || !cells[nb].fit.ok)
        continue;
      const PlaneFit& f = cells[nb].fit;
      if (std::abs(f.normal.dot(plane.normal)) < cos_merge ||
          std::abs(plane.normal.dot(f.centroid) - plane.d) > fits.params.merge_distance)
        continue;
      addCell(nb);
      queue.push_back(nb);
    }
    if (members.size() >= refit_at) {
      // Refit the region plane from its cells' centroids once it has grown enough (and is not a line).
      const PlaneFit g = fitPca(m);
      if (g.ok && std::abs(g.normal.dot(plane.normal)) > cos_merge)
        plane = g;
      refit_at = members.size() * 2;
    }
  }
}

} // namespace

Regions
growRegions(const CellGrid& grid, const CellFits& fits)
{
  const float cos_merge = std::cos(fits.params.merge_angle_deg * static_cast<float>(M_PI) / 180.0f);
  Regions out;
  out.region_of.assign(grid.cells(), -1);
  std::vector<int> queue;
  for (int s : rankSeeds(grid, fits.cells))
    if (out.region_of[s] < 0)
      growFrom(grid, fits, s, cos_merge, out, queue);
  return out;
}

std::vector<PlaneFit>
regionPlanes(const CellFits& fits, const Regions& regions)
{
  std::vector<PlaneFit> planes(regions.size());
  for (int i = 0; i < regions.size(); ++i) {
    Moments m;
    for (int c : regions.cells[i])
      m.add(cellMoments(fits.cells[c]));
    planes[i] = fitPca(m);
  }
  return planes;
}

} // namespace grid_plane
} // namespace roomscan
