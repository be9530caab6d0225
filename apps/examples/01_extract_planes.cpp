// SPDX-License-Identifier: BSD-3-Clause
// Example 1: a PCD file in, GridPlaneSegmentation, the planes out.   usage: 01_extract_planes IN.pcd
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdio>

int
main(int argc, char** argv)
{
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s IN.pcd\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  if (pcl::io::loadPCDFile(argv[1], *cloud) < 0)
    return 1;

  roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg; // the seed paper's parameters by default
  seg.setInputCloud(cloud);
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  seg.segment(coefficients, inliers);

  for (std::size_t i = 0; i < coefficients.size(); ++i) {
    const auto& c = coefficients[i].values;
    std::printf("plane %zu: %.3f x + %.3f y + %.3f z + %.3f = 0, %zu points\n", i, c[0], c[1], c[2], c[3],
                inliers[i].indices.size());
  }
  return coefficients.empty() ? 1 : 0;
}
