// SPDX-License-Identifier: BSD-3-Clause
// Grid-based plane extraction (Weingarten et al. 2003, as in Wettach & Berns): the orchestrator. Each step is a
// function in a file of its own under grid_plane/, and takes what it needs by const reference:
//   1. grid.h               the points grouped by cubic cell, and each cell's neighbourhood
//   2. cell_fitting.h       RANSAC + PCA per cell, adapted to the measured sensor noise
//   3. region_growing.h     coplanar neighbouring cells joined into regions
//   4. refinement.h         every point to its nearest region plane; weak regions given up
//   5. visibility_merge.h   coplanar regions joined where the sensor could not see their gap
//   6. planes.h             groups with enough cells as planes: trimmed refit, bounds, outlines
//   7. depth_slabs.h        (depth cameras only) the slabs of one surface that depth quantization made, joined
// The inner loops are kernels (impl/grid_plane_kernels.h), with a scalar twin for each.
#include "grid_plane/cell_fitting.h"
#include "grid_plane/depth_slabs.h"
#include "grid_plane/grid.h"
#include "grid_plane/planes.h"
#include "grid_plane/refinement.h"
#include "grid_plane/region_growing.h"
#include "grid_plane/visibility_merge.h"

#include <roomscan/segmentation/grid_plane_core.h>

#include <pcl/console/print.h>

#include <chrono>
#include <optional>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace roomscan {

namespace {

using Clock = std::chrono::steady_clock;

double
msSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int
threadCount(const GridPlaneParams& p)
{
#ifdef _OPENMP
  return p.threads > 0 ? p.threads : omp_get_max_threads();
#else
  (void)p;
  return 1;
#endif
}

} // namespace

void
extractGridPlanes(const std::vector<Eigen::Vector3f>& points, const GridCells& cells, const Eigen::Vector3f& viewpoint,
                  const GridPlaneParams& params, std::vector<Plane>& planes, GridPlaneTiming* timing,
                  GridPlaneStats* stats, GridPlaneWorkspace* workspace)
{
  using namespace grid_plane;
  const auto t_start = Clock::now();
  GridPlaneTiming tm;
  GridPlaneStats st;
  planes.clear();
  st.points = points.size();
  GridPlaneWorkspace local_workspace;
  std::vector<int>& label = (workspace ? *workspace : local_workspace).cell_of; // region, then plane, per point

  // 1. The grid: the caller has grouped the points by cell (GridCells).
  auto t0 = Clock::now();
  const CellGrid grid(points, cells, viewpoint, threadCount(params));
  st.cells = static_cast<std::size_t>(grid.cells());
  tm.grid = msSince(t0);

  // 2. A plane per cell; the thresholds may be widened to the measured noise (fits->params from here on).
  t0 = Clock::now();
  GridPlaneParams cell_params = params;
  cell_params.cell_size = grid.cell_size;
  std::optional<CellFits> fits = fitCells(grid, cell_params);
  const GridPlaneParams p = fits->params;
  const float noise_sigma = fits->noise_sigma;
  st.noise_sigma = noise_sigma;
  st.inlier_distance = p.inlier_distance;
  st.merge_distance = p.merge_distance;
  st.merge_angle_deg = p.merge_angle_deg;
  for (const auto& c : fits->cells)
    st.planar_cells += c.fit.ok ? 1 : 0;
  tm.ransac = msSince(t0);

  // 3. Region growing.
  t0 = Clock::now();
  Regions regions = growRegions(grid, *fits);
  st.regions = static_cast<std::size_t>(regions.size());
  tm.grow = msSince(t0);

  // 4. Refinement. Its labels take the memory of the cell planes, which only the labelling without refinement
  //    still reads.
  t0 = Clock::now();
  std::vector<PlaneFit> region_planes = regionPlanes(*fits, regions);
  if (p.refine)
    fits.reset();
  const std::vector<CellResult> no_cells;
  RefinedRegions refined =
    refineRegions(grid, regions, std::move(region_planes), fits ? fits->cells : no_cells, p, noise_sigma, label);
  fits.reset();
  st.weak_regions = refined.weak_regions;
  tm.refine = msSince(t0);

  // 5. Visibility merge of coplanar regions.
  t0 = Clock::now();
  const MergedRegions merged = mergeHiddenGaps(grid, regions, refined, p);
  st.visibility_merges = merged.merges;
  st.kept_apart = merged.kept_apart;
  refined.samples = {}; // (used up, as are the regions' cells: the inlier lists of the planes take their memory)
  regions = {};
  tm.merge = msSince(t0);

  // 6. Planes.
  t0 = Clock::now();
  planes = buildPlanes(grid, refined, merged, p, noise_sigma, label);

  // 7. A depth camera's slabs (timed with the planes: the look for a quantization costs microseconds elsewhere).
  if (p.depth_quantization) {
    const DepthQuantization quant = detectDepthQuantization(points, grid.viewpoint);
    st.depth_axis = quant.axis;
    st.depth_step = quant.step;
    float band = p.inlier_distance;
    st.slab_merges = static_cast<std::size_t>(mergeDepthSlabs(grid, quant, p, planes, band));
    st.inlier_distance = band;
    if (quant.found())
      PCL_DEBUG("[roomscan::GridPlaneSegmentation] depth quantization along axis %d: levels %.3g * z^2 apart (%.0f %% "
                "of the gaps on the lattice); %zu slabs joined\n",
                quant.axis, quant.step, 100.0 * quant.share, st.slab_merges);
  }
  tm.planes = msSince(t0);

  tm.total = msSince(t_start);
  if (timing)
    *timing = tm;
  if (stats)
    *stats = st;
}

} // namespace roomscan
