// SPDX-License-Identifier: BSD-3-Clause
// Step 2: the plane of every cell, adapted to the measured sensor noise.
#include "cell_fitting.h"
#include "grid_keys.h"

#include <algorithm>
#include <cmath>

namespace roomscan {
namespace grid_plane {

namespace {

/** RANSAC + PCA per cell, in parallel; each cell draws from its own stream (seed, key). */
void
fitEveryCell(const CellGrid& grid, const GridPlaneParams& p, std::vector<CellResult>& cells)
{
  const int cell_count = grid.cells();
  const int threads = grid.threads;
  (void)threads; // (without OpenMP)
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (int c = 0; c < cell_count; ++c) {
    const int n = grid.count(c);
    cells[c] = CellResult{};
    if (n < p.min_points_per_cell)
      continue;
    cells[c] = fitCell(grid.cellPoints(c), n, p, mix64(p.seed ^ mix64(grid.keys[c] + 0x632BE59BD9B4E019ULL)));
  }
}

/** Widens the thresholds when they are too tight for the measured noise; returns whether they changed.
  * merge_distance stays: it is compared with cell and region centroids, whose noise falls with the square root of
  * their point counts (widening it let a wall absorb a door recessed 15 cm behind it). */
bool
widenToNoise(float noise_sigma, GridPlaneParams& p)
{
  if (!(p.adaptive_noise_factor > 0 && p.adaptive_noise_factor * noise_sigma > p.inlier_distance))
    return false;
  const float widen = std::min(p.adaptive_noise_factor * noise_sigma, 0.5f * p.cell_size) / p.inlier_distance;
  if (!(widen > 1))
    return false;
  p.inlier_distance *= widen;
  p.merge_angle_deg = std::max(p.merge_angle_deg, std::min(30.0f, p.merge_angle_deg * std::sqrt(widen)));
  return true;
}

/** Cell planes from the points the measured noise explains: the inlier band of a cell also holds the strips of the
  * surfaces that meet its plane at an edge (the wall behind a door jamb, the door in front of it, up to
  * inlier_distance deep), and they tilt a narrow surface's plane by many degrees. Each cell's plane is refitted from
  * the points within fit_noise_factor sigma of it until that set no longer changes (the strips shrink as the plane
  * straightens); inlier_distance keeps deciding membership everywhere else. */
void
refitInNoiseBand(const CellGrid& grid, const GridPlaneParams& p, float noise_sigma, std::vector<CellResult>& cells)
{
  const float fit_band =
    std::min(p.inlier_distance, std::max(0.1f * p.inlier_distance, p.fit_noise_factor * noise_sigma));
  if (!(p.fit_noise_factor > 0 && noise_sigma > 0 && fit_band < p.inlier_distance))
    return;
  const int cell_count = grid.cells();
  const int threads = grid.threads;
  (void)threads;
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (int c = 0; c < cell_count; ++c) {
    PlaneFit& f = cells[c].fit;
    double last = -1;
    const Eigen::Vector3f* pts = grid.cellPoints(c);
    const int n = grid.count(c);
    for (int it = 0; f.ok && it < 4; ++it) {
      // Converged when the set keeps its size: counting it is cheaper than summing it.
      if (it > 0 && bandCount(pts, n, f.normal, f.d, fit_band, f.centroid) == last)
        break;
      const Moments m = bandMoments(pts, n, f.normal, f.d, fit_band, f.centroid);
      if (m.n == last)
        break; // converged (as counted)
      const PlaneFit g = fitPca(m);
      if (!g.ok)
        break; // too few points explained by the noise: keep the plane of the full band
      f = g;
      last = m.n;
    }
  }
}

/** Evenly spaced points of cell c and its 26 neighbours, at most about max_points, into out. */
void
sampleNeighbourhood(const CellGrid& grid, int c, int max_points, std::vector<Eigen::Vector3f>& out)
{
  int nbs[27], total = 0;
  const int count = grid.neighbourhood(c, nbs);
  for (int q = 0; q < count; ++q)
    total += grid.count(nbs[q]);
  const int stride = std::max(1, total / max_points);
  out.clear();
  for (int q = 0, at = 0; q < count; ++q) { // (at: the points of the cells before; every stride-th of all)
    const int first = grid.start[nbs[q]], end = grid.start[nbs[q] + 1];
    for (int i = first + (stride - at % stride) % stride; i < end; i += stride)
      out.push_back(grid.points[i]);
    at += end - first;
  }
}

/** The plane that cell c's neighbourhood gives it (not ok when that plane does not explain the cell's points as
  * well as the noise does). */
CellResult
fitFromNeighbourhood(const CellGrid& grid, int c, const CellResult& own, const GridPlaneParams& p, float noise_sigma,
                     std::vector<Eigen::Vector3f>& nbh)
{
  // The neighbourhood's plane must explain the cell's points as well as the noise does (mean squared distance
  // below twice sigma^2): not a surface next to them within the inlier band (the wall beside a door jamb).
  constexpr float kNarrowResidual = 2.0f;
  constexpr int kNarrowPoints = 256;
  const float noise2 = noise_sigma * noise_sigma;
  const float sin_merge = std::sin(p.merge_angle_deg * static_cast<float>(M_PI) / 180.0f);
  CellResult wide;
  sampleNeighbourhood(grid, c, kNarrowPoints, nbh);
  const CellResult u =
    fitCell(nbh.data(), static_cast<int>(nbh.size()), p, mix64(p.seed ^ mix64(grid.keys[c] + 0x2545F4914F6CDD1DULL)));
  // A cell that is a line (longer than twice the noise) must lie in the plane: a line that leaves it is a scan
  // line on another surface (across a door jamb next to the door).
  if (!u.fit.ok || (own.fit.eigenvalues[2] > 4 * noise2 && std::abs(u.fit.normal.dot(own.fit.major)) > sin_merge))
    return wide;
  const int n = grid.count(c);
  float e2 = 0;
  const Moments m = bandMoments(grid.cellPoints(c), n, u.fit.normal, u.fit.d, p.inlier_distance, u.fit.centroid, &e2);
  if (2 * m.n < n || m.n < p.min_points_per_cell || e2 > kNarrowResidual * noise2 * m.n)
    return wide;
  wide.fit = u.fit; // the neighbourhood's orientation and spread, at the cell's own inliers
  wide.fit.centroid = (m.s / m.n).cast<float>();
  wide.fit.d = wide.fit.normal.dot(wide.fit.centroid);
  wide.inliers = static_cast<int>(m.n);
  return wide;
}

/** Cells too narrow for a plane of their own (one scan line; the dense blob where the scan lines converge, at the
  * wall that the scanner's tilt axis meets): across their major axis the points spread no more than the noise.
  * Their plane is the one their neighbourhood defines, kept when it passes the planarity test there and holds most
  * of the cell's points. */
void
fitNarrowCells(const CellGrid& grid, const GridPlaneParams& p, float noise_sigma, std::vector<CellResult>& cells)
{
  if (!(p.fit_narrow_cells && noise_sigma > 0))
    return;
  std::vector<int> narrow;
  for (int c = 0; c < grid.cells(); ++c)
    if (cells[c].narrow && cells[c].inliers >= p.min_points_per_cell)
      narrow.push_back(c);
  std::vector<CellResult> wide(narrow.size());
  const int threads = grid.threads;
  (void)threads;
#pragma omp parallel num_threads(threads)
  {
    std::vector<Eigen::Vector3f> nbh;
#pragma omp for schedule(dynamic, 4)
    for (std::size_t j = 0; j < narrow.size(); ++j)
      wide[j] = fitFromNeighbourhood(grid, narrow[j], cells[narrow[j]], p, noise_sigma, nbh);
  }
  for (std::size_t j = 0; j < narrow.size(); ++j)
    if (wide[j].fit.ok)
      cells[narrow[j]] = wide[j];
}

} // namespace

CellFits
fitCells(const CellGrid& grid, const GridPlaneParams& params)
{
  CellFits out;
  out.params = params;
  out.cells.resize(grid.cells());
  fitEveryCell(grid, out.params, out.cells);
  // Noise adaptation: the sensor's range noise, measured on the cells (robust to cells holding a second surface).
  // When the thresholds are too tight for it, they are widened and the cells fitted again.
  out.noise_sigma = estimateNoise(grid, out.cells);
  if (widenToNoise(out.noise_sigma, out.params))
    fitEveryCell(grid, out.params, out.cells);
  refitInNoiseBand(grid, out.params, out.noise_sigma, out.cells);
  fitNarrowCells(grid, out.params, out.noise_sigma, out.cells);
  return out;
}

} // namespace grid_plane
} // namespace roomscan
