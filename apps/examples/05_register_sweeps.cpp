// SPDX-License-Identifier: BSD-3-Clause
// Example 5: two sweeps in, the pose of the first in the frame of the second, the way pcl::IterativeClosestPoint is
// used, but on the sweeps' planes.   usage: 05_register_sweeps SOURCE.pcd TARGET.pcd
#include <roomscan/registration/plane_registration_pcl.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdio>

int
main(int argc, char** argv)
{
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SOURCE.pcd TARGET.pcd\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr source(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::PointXYZ>::Ptr target(new pcl::PointCloud<pcl::PointXYZ>);
  if (pcl::io::loadPCDFile(argv[1], *source) < 0 || pcl::io::loadPCDFile(argv[2], *target) < 0)
    return 1;

  roomscan::PlaneRegistration<pcl::PointXYZ> reg; // extracts the planes of both with GridPlaneSegmentation
  reg.setInputSource(source);
  reg.setInputTarget(target);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  reg.align(aligned); // no guess: every hypothesis is searched; align(aligned, odometry) searches around one
  if (!reg.hasConverged()) {
    std::fprintf(stderr, "cannot register: %s\n", reg.getResult().reason.c_str());
    return 3;
  }
  const Eigen::Matrix4f pose = reg.getFinalTransformation(); // maps source points into the target frame
  std::printf("translation %.4f %.4f %.4f, %zu planes matched\n", pose(0, 3), pose(1, 3), pose(2, 3),
              reg.getResult().matched.size());
  for (int i = 0; i < 3; ++i)
    std::printf("%9.6f %9.6f %9.6f\n", pose(i, 0), pose(i, 1), pose(i, 2));
  return 0;
}
