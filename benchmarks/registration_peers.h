// SPDX-License-Identifier: BSD-3-Clause
// The PCL peers of the registration bench: GICP, ICP with normals and NDT, each from a guess, on NaN-free clouds.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace roomscan {
namespace bench {

/** \brief Settings of the peers; the defaults are the ones the README's table states. */
struct PeerParams
{
  double voxel = 0.05;                 ///< VoxelGrid leaf of both clouds before registration [m]
  double max_correspondence = 0.2;     ///< GICP and ICP with normals: farthest pair of points [m]
  int normal_k = 15;                   ///< ICP with normals: NormalEstimation neighbours [points]
  int icp_iterations = 50;             ///< GICP and ICP with normals: iteration limit
  double icp_epsilon = 1e-8;           ///< ICP with normals: transformation epsilon [squared change]
  double ndt_resolution = 0.25;        ///< NDT cell size [m]
  double ndt_step = 0.05;              ///< NDT More-Thuente step size [m]
  double ndt_epsilon = 1e-5;           ///< NDT transformation epsilon [m]
  int ndt_iterations = 100;            ///< NDT iteration limit
  bool ndt_approximate_source = false; ///< NDT: ApproximateVoxelGrid on the source only (the tutorial's way)
};

/** \brief One peer's answer. */
struct PeerResult
{
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); ///< source in the target frame
  bool converged = false;
  double ms = 0.0; ///< wall time of everything the peer does: downsampling, normals, align() [ms]
};

using XyzCloud = pcl::PointCloud<pcl::PointXYZ>;

/** \brief The peers the bench runs, in table order. */
std::vector<std::string> peerNames();

/** \brief Runs peer `index` (of peerNames()) on source and target (NaN-free, each with its sensor_origin_) from
  * guess. */
PeerResult runPeer(int index, const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target,
                   const Eigen::Isometry3d& guess, const PeerParams& params);

} // namespace bench
} // namespace roomscan
