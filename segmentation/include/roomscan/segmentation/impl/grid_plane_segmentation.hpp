// SPDX-License-Identifier: BSD-3-Clause
// Template body of GridPlaneSegmentation: adapts input_/indices_ to the PCL-free core.
#pragma once

#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <pcl/console/print.h>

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
  // Point k of the core is cloud point source[k]; when every point of the whole cloud is finite that is k
  // itself and no table is needed.
  const bool identity = fake_indices_ && n == input_->size();
  std::vector<Eigen::Vector3f>& points = points_;
  std::vector<pcl::index_t>& source = source_;
  points.clear();
  source.clear();
  points.reserve(n);
  if (!identity)
    source.reserve(n);
  for (const auto i : *indices_) {
    const PointT& p = (*input_)[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      points.emplace_back((Eigen::Vector3d(p.x, p.y, p.z) - mean).template cast<float>());
      if (!identity)
        source.push_back(i);
    }
  }
  const Eigen::Vector3f viewpoint =
    (input_->sensor_origin_.template head<3>().template cast<double>() - mean).template cast<float>();
  extractGridPlanes(points, viewpoint, params_, planes, &timing_, &stats_, &workspace_);
  // Back to the cloud's frame and indices.
  const Eigen::Vector3f m = mean.cast<float>();
  for (auto& pl : planes) {
    pl.d = static_cast<float>(pl.d + pl.normal.template cast<double>().dot(mean));
    pl.centroid += m;
    pl.box_min += m;
    pl.box_max += m;
    for (auto& v : pl.outline)
      v += m;
    if (!identity)
      for (auto& i : pl.inliers)
        i = source[i];
  }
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
