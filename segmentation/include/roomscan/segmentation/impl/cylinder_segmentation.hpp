// SPDX-License-Identifier: BSD-3-Clause
// Template body of CylinderSegmentation: adapts input_/indices_ to the core (cylinder_core.h).
#pragma once

#include <roomscan/segmentation/cylinder_segmentation.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace roomscan {

template<typename PointT>
void
CylinderSegmentation<PointT>::setPlanes(const std::vector<Plane>& planes)
{
  planes_.clear();
  for (const auto& plane : planes)
    planes_.emplace_back(std::sqrt(12.0f * std::max(0.0f, plane.eigenvalues[1])), plane.inliers);
}

template<typename PointT>
void
CylinderSegmentation<PointT>::segment(std::vector<Cylinder>& cylinders)
{
  cylinders.clear();
  if (!initCompute() || input_->empty() || indices_->empty()) {
    PCL_WARN("[roomscan::CylinderSegmentation::segment] the input cloud or its indices are empty\n");
    deinitCompute();
    return;
  }
  // The searched points: finite, in the indices, on no plane but a narrow one.
  std::vector<char> taken(input_->size(), 0); // 1 = on a plane, 2 = already a searched point
  for (const auto& [width, inliers] : planes_)
    if (!(width < params_.facet_max_width))
      for (const auto i : inliers)
        if (i >= 0 && static_cast<std::size_t>(i) < taken.size())
          taken[i] = 1;
  std::vector<Eigen::Vector3f> points;
  std::vector<int> cloud_index;
  points.reserve(indices_->size());
  cloud_index.reserve(indices_->size());
  for (const auto i : *indices_) {
    const PointT& p = (*input_)[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || taken[i])
      continue; // (an index given twice is one point: one pixel holds one point)
    points.emplace_back(p.x, p.y, p.z);
    cloud_index.push_back(static_cast<int>(i));
    taken[i] = 2;
  }
  const Eigen::Vector3f viewpoint = params_.one_viewpoint
                                      ? Eigen::Vector3f(input_->sensor_origin_.template head<3>())
                                      : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  // An organized cloud's index is its pixel: normals come from image neighbours (ImageLayout).
  ImageLayout image;
  const bool organized = input_->isOrganized();
  if (organized) {
    image.width = static_cast<int>(input_->width);
    image.height = static_cast<int>(input_->height);
    image.pixel = cloud_index;
  }
  cylinders = detectCylinders(points, params_, viewpoint, organized ? &image : nullptr);
  for (auto& c : cylinders) {
    for (auto& i : c.inliers)
      i = cloud_index[i];
    std::sort(c.inliers.begin(), c.inliers.end());
  }
  deinitCompute();
}

template<typename PointT>
void
CylinderSegmentation<PointT>::segment(std::vector<pcl::ModelCoefficients>& coefficients,
                                      std::vector<pcl::PointIndices>& inliers)
{
  std::vector<Cylinder> cylinders;
  segment(cylinders);
  coefficients.assign(cylinders.size(), pcl::ModelCoefficients());
  inliers.assign(cylinders.size(), pcl::PointIndices());
  for (std::size_t k = 0; k < cylinders.size(); ++k) {
    const Cylinder& c = cylinders[k];
    coefficients[k].header = input_->header;
    coefficients[k].values = {c.axis_point.x(), c.axis_point.y(), c.axis_point.z(), c.axis.x(),
                              c.axis.y(),       c.axis.z(),       c.radius};
    inliers[k].header = input_->header;
    inliers[k].indices.assign(c.inliers.begin(), c.inliers.end());
  }
}

} // namespace roomscan

#define ROOMSCAN_INSTANTIATE_CylinderSegmentation(T) template class roomscan::CylinderSegmentation<T>;
