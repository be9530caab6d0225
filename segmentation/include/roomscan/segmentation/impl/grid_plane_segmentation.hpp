// SPDX-License-Identifier: BSD-3-Clause
// Template body of GridPlaneSegmentation: adapts input_/indices_ to the PCL-free core.
#pragma once

#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <pcl/console/print.h>

#include <chrono>
#include <cmath>

namespace roomscan {

template<typename PointT>
void
GridPlaneSegmentation<PointT>::extract(std::vector<Plane>& planes)
{
  planes.clear();
  timing_ = GridPlaneTiming{};
  stats_ = GridPlaneStats{};
  if (!initCompute()) {
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] No input cloud given.\n");
    return;
  }
  // Finite points of the indices, centred on their mean (in double) before anything is accumulated.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto i : *indices_) {
    const PointT& p = (*input_)[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      mean += Eigen::Vector3d(p.x, p.y, p.z);
      ++n;
    }
  }
  if (n < static_cast<std::size_t>(params_.min_points_per_cell)) {
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] %zu finite points: fewer than a cell needs (%d); no plane.\n",
             n, params_.min_points_per_cell);
    deinitCompute();
    return;
  }
  mean /= static_cast<double>(n);
  // The core takes the points centred and grouped by grid cell. Their cells first, from the centred coordinates
  // in batches; then every point is centred again (the same arithmetic) and written once, at its position in cell
  // order. No second copy of the cloud is made and the points are not permuted in place (random access).
  const auto t0 = std::chrono::steady_clock::now();
  auto centred = [&mean](const PointT& p) -> Eigen::Vector3f {
    return (Eigen::Vector3d(p.x, p.y, p.z) - mean).template cast<float>();
  };
  auto finite = [](const PointT& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); };
  GridCells grid(params_.cell_size, n);
  std::vector<int>& pos = workspace_.cell_of; // cell, then position in cell order, of every finite point
  pos.resize(n);
  {
    constexpr int kBatch = 1024;
    Eigen::Vector3f batch[kBatch];
    int filled = 0, done = 0;
    for (const auto i : *indices_) {
      const PointT& p = (*input_)[i];
      if (!finite(p))
        continue;
      batch[filled++] = centred(p);
      if (filled == kBatch) {
        grid.assign(batch, filled, pos.data() + done);
        done += filled;
        filled = 0;
      }
    }
    grid.assign(batch, filled, pos.data() + done);
  }
  grid.order(pos.data(), static_cast<int>(n));
  std::vector<Eigen::Vector3f>& points = points_;
  std::vector<pcl::index_t>& source = source_; // index into the cloud of every position
  points.resize(n);
  source.resize(n);
  {
    std::size_t k = 0;
    for (const auto i : *indices_) {
      const PointT& p = (*input_)[i];
      if (!finite(p))
        continue;
      points[pos[k]] = centred(p);
      source[pos[k]] = i;
      ++k;
    }
  }
  const double grid_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const Eigen::Vector3f viewpoint =
    (input_->sensor_origin_.template head<3>().template cast<double>() - mean).template cast<float>();
  extractGridPlanes(points, grid, viewpoint, params_, planes, &timing_, &stats_, &workspace_);
  timing_.grid += grid_ms;
  timing_.total += grid_ms;
  // Back to the cloud's frame and indices (ascending, as PCL's PointIndices).
  const Eigen::Vector3f m = mean.cast<float>();
  std::vector<int>& plane_of = workspace_.cell_of;
  plane_of.assign(input_->size(), -1);
  for (auto& pl : planes) {
    pl.d = static_cast<float>(pl.d + pl.normal.template cast<double>().dot(mean));
    pl.centroid += m;
    pl.box_min += m;
    pl.box_max += m;
    for (auto& v : pl.outline)
      v += m;
    for (const int k : pl.inliers)
      plane_of[source[k]] = pl.id;
    pl.inliers.clear();
  }
  for (std::size_t i = 0; i < plane_of.size(); ++i)
    if (plane_of[i] >= 0)
      planes[plane_of[i]].inliers.push_back(static_cast<int>(i));
  if (planes.empty())
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] No plane found in %zu points.\n", n);
  deinitCompute();
}

template<typename PointT>
void
GridPlaneSegmentation<PointT>::segment(std::vector<pcl::ModelCoefficients>& coefficients,
                                       std::vector<pcl::PointIndices>& inliers)
{
  std::vector<Plane> planes;
  extract(planes);
  coefficients.clear();
  inliers.clear();
  for (auto& pl : planes) {
    coefficients.push_back(pl.toCoefficients());
    coefficients.back().header = input_ ? input_->header : pcl::PCLHeader{};
    pcl::PointIndices idx;
    idx.header = coefficients.back().header;
    idx.indices = std::move(pl.inliers);
    inliers.push_back(std::move(idx));
  }
}

} // namespace roomscan

#define ROOMSCAN_INSTANTIATE_GridPlaneSegmentation(T) template class roomscan::GridPlaneSegmentation<T>;
