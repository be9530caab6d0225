// SPDX-License-Identifier: BSD-3-Clause
// The PCL peers of the registration bench. Each is timed on all of its own work after NaN removal (downsampling,
// normals, align()), which is what roomscan's "total" (both extractions and the registration) compares with.
// GCC 12 warns inside Eigen code that PCL's GICP and ICP templates instantiate here (maybe-uninitialized in a 6x6
// JacobiSVD, array-bounds in SSE loads); the code is PCL's and Eigen's, not this file's.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Warray-bounds"

#include "registration_peers.h"
#include "bench_timing.h"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/approximate_voxel_grid.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>
#include <pcl/search/kdtree.h>

#include <chrono>
#include <functional>
#include <type_traits>

namespace roomscan {
namespace bench {
namespace {

XyzCloud::Ptr
voxelized(const XyzCloud::ConstPtr& cloud, double leaf)
{
  auto out = std::make_shared<XyzCloud>();
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(float(leaf), float(leaf), float(leaf));
  grid.setInputCloud(cloud);
  grid.filter(*out);
  out->sensor_origin_ = cloud->sensor_origin_;
  return out;
}

/** Points with normals oriented towards the cloud's sensor (k nearest neighbours). */
pcl::PointCloud<pcl::PointNormal>::Ptr
withNormals(const XyzCloud::ConstPtr& cloud, int k)
{
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  ne.setKSearch(k);
  const Eigen::Vector4f& o = cloud->sensor_origin_;
  ne.setViewPoint(o.x(), o.y(), o.z());
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  auto out = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  out->reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    if (!std::isfinite(normals[i].normal_x))
      continue; // too few neighbours: ICP with normals cannot use the point
    pcl::PointNormal p;
    p.getVector3fMap() = (*cloud)[i].getVector3fMap();
    p.getNormalVector3fMap() = normals[i].getNormalVector3fMap();
    p.curvature = normals[i].curvature;
    out->push_back(p);
  }
  return out;
}

template<typename Reg, typename Cloud>
PeerResult
align(Reg& reg, const Cloud& source, const Cloud& target, const Eigen::Isometry3d& guess)
{
  reg.setInputSource(source);
  reg.setInputTarget(target);
  std::remove_const_t<typename Cloud::element_type> aligned;
  reg.align(aligned, guess.matrix().cast<float>());
  PeerResult r;
  r.converged = reg.hasConverged();
  r.pose.matrix() = reg.getFinalTransformation().template cast<double>();
  return r;
}

PeerResult
gicp(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target, const Eigen::Isometry3d& guess,
     const PeerParams& p)
{
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setMaxCorrespondenceDistance(p.max_correspondence);
  reg.setMaximumIterations(p.icp_iterations);
  return align(reg, voxelized(source, p.voxel), voxelized(target, p.voxel), guess);
}

PeerResult
icpNormals(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target, const Eigen::Isometry3d& guess,
           const PeerParams& p)
{
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> reg;
  reg.setMaxCorrespondenceDistance(p.max_correspondence);
  reg.setMaximumIterations(p.icp_iterations);
  reg.setTransformationEpsilon(p.icp_epsilon);
  return align(reg, withNormals(voxelized(source, p.voxel), p.normal_k),
               withNormals(voxelized(target, p.voxel), p.normal_k), guess);
}

PeerResult
ndt(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target, const Eigen::Isometry3d& guess,
    const PeerParams& p)
{
  pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setResolution(float(p.ndt_resolution));
  reg.setStepSize(p.ndt_step);
  reg.setTransformationEpsilon(p.ndt_epsilon);
  reg.setMaximumIterations(p.ndt_iterations);
  if (!p.ndt_approximate_source)
    return align(reg, voxelized(source, p.voxel), voxelized(target, p.voxel), guess);
  // The NDT tutorial: only the source is thinned (ApproximateVoxelGrid), the target's cells hold all its points.
  auto thin = std::make_shared<XyzCloud>();
  pcl::ApproximateVoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(float(p.voxel), float(p.voxel), float(p.voxel));
  grid.setInputCloud(source);
  grid.filter(*thin);
  return align(reg, XyzCloud::ConstPtr(thin), target, guess);
}

} // namespace

std::vector<std::string>
peerNames()
{
  return {"pcl GICP", "pcl ICP with normals", "pcl NDT"};
}

PeerResult
runPeer(int index, const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target, const Eigen::Isometry3d& guess,
        const PeerParams& params)
{
  using Run = std::function<PeerResult(const XyzCloud::ConstPtr&, const XyzCloud::ConstPtr&, const Eigen::Isometry3d&,
                                       const PeerParams&)>;
  static const Run runs[] = {gicp, icpNormals, ndt};
  const auto t0 = Clock::now();
  PeerResult r = runs[index](source, target, guess, params);
  r.ms = msSince(t0);
  return r;
}

} // namespace bench
} // namespace roomscan
