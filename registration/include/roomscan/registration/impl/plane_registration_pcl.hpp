// SPDX-License-Identifier: BSD-3-Clause
// Template body of PlaneRegistration<PointT> (explicitly instantiated in src/plane_registration_pcl.cpp).
#pragma once

#include <roomscan/registration/plane_registration_pcl.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <pcl/common/transforms.h>

#include <chrono>

namespace roomscan {

template<typename PointT>
PlaneRegistration<PointT>::PlaneRegistration()
{
  reg_name_ = "PlaneRegistration";
  // Hull outlines: the bounding rectangle of a partly seen desk reaches onto its coplanar neighbour.
  extraction_params_.outline = OutlineType::hull;
  result_.reason = "align() has not run";
}

template<typename PointT>
void
PlaneRegistration<PointT>::setInputSource(const PointCloudSourceConstPtr& cloud)
{
  Base::setInputSource(cloud);
  source_planes_.clear();
  have_source_planes_ = source_planes_given_ = false;
}

template<typename PointT>
void
PlaneRegistration<PointT>::setInputTarget(const PointCloudTargetConstPtr& cloud)
{
  Base::setInputTarget(cloud);
  // Planes need no kd-tree: tell pcl::Registration::initCompute not to build one (getFitnessScore() will).
  this->setSearchMethodTarget(typename Base::KdTreePtr(new typename Base::KdTree), true);
  tree_built_ = false;
  target_planes_.clear();
  have_target_planes_ = target_planes_given_ = false;
}

template<typename PointT>
void
PlaneRegistration<PointT>::setRegistrationParams(const PlaneRegistrationParams& params)
{
  params.validate();
  params_ = params;
}

template<typename PointT>
void
PlaneRegistration<PointT>::setExtractionParams(const GridPlaneParams& params)
{
  params.validate();
  extraction_params_ = params;
  // Extracted planes came from the old parameters; given ones stay.
  have_source_planes_ = have_source_planes_ && source_planes_given_;
  have_target_planes_ = have_target_planes_ && target_planes_given_;
}

template<typename PointT>
void
PlaneRegistration<PointT>::setSourcePlanes(const std::vector<Plane>& planes)
{
  source_planes_ = planes;
  have_source_planes_ = source_planes_given_ = true;
}

template<typename PointT>
void
PlaneRegistration<PointT>::setTargetPlanes(const std::vector<Plane>& planes)
{
  target_planes_ = planes;
  have_target_planes_ = target_planes_given_ = true;
}

template<typename PointT>
double
PlaneRegistration<PointT>::getFitnessScore(double max_range)
{
  if (!tree_built_ && target_) {
    this->tree_->setInputCloud(target_);
    tree_built_ = true;
  }
  return Base::getFitnessScore(max_range);
}

template<typename PointT>
std::vector<Plane>
PlaneRegistration<PointT>::extract(const typename PointCloudSource::ConstPtr& cloud,
                                   const pcl::IndicesConstPtr& indices, double& ms) const
{
  const auto start = std::chrono::steady_clock::now();
  GridPlaneSegmentation<PointT> seg;
  seg.setParams(extraction_params_);
  seg.setInputCloud(cloud);
  if (indices)
    seg.setIndices(indices);
  std::vector<Plane> planes;
  seg.extract(planes);
  ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return planes;
}

template<typename PointT>
void
PlaneRegistration<PointT>::computeTransformation(PointCloudSource& output, const Matrix4& guess)
{
  timing_ = {};
  if (!have_source_planes_) {
    // Only a real subset of the source goes to the extractor: indices_ covers all points unless the user set some.
    const bool subset = indices_ && indices_->size() != input_->size();
    source_planes_ = extract(input_, subset ? indices_ : pcl::IndicesConstPtr(), timing_.extract_source);
    have_source_planes_ = true;
  }
  if (!have_target_planes_) {
    target_planes_ = extract(target_, pcl::IndicesConstPtr(), timing_.extract_target);
    have_target_planes_ = true;
  }
  std::optional<Eigen::Isometry3d> prior;
  if (identity_is_guess_ || !guess.isIdentity(0.0f))
    prior = Eigen::Isometry3d(guess.template cast<double>());
  const auto start = std::chrono::steady_clock::now();
  result_ = registerPlanes(source_planes_, target_planes_, params_, prior);
  timing_.register_planes = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  converged_ = result_.converged;
  if (!converged_) {
    PCL_WARN("[roomscan::%s::computeTransformation] cannot register: %s\n", reg_name_.c_str(), result_.reason.c_str());
    final_transformation_ = transformation_ = guess;
  } else
    final_transformation_ = transformation_ = result_.pose.matrix().template cast<float>();
  pcl::transformPointCloud(output, output, final_transformation_);
}

} // namespace roomscan

#define ROOMSCAN_INSTANTIATE_PlaneRegistration(T) template class roomscan::PlaneRegistration<T>;
