// SPDX-License-Identifier: BSD-3-Clause
// Example 2: ScanSmoothing feeding GridPlaneSegmentation.   usage: 02_smooth_then_extract SWEEP.pcd
#include <roomscan/filters/scan_smoothing.h>
#include <roomscan/point_types.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <pcl/io/pcd_io.h>

#include <cstdio>

int
main(int argc, char** argv)
{
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SWEEP.pcd (an organized PointScan sweep, e.g. from roomscan simulate)\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<roomscan::PointScan>::Ptr sweep(new pcl::PointCloud<roomscan::PointScan>);
  if (pcl::io::loadPCDFile(argv[1], *sweep) < 0)
    return 1;

  // Average the ranges of 5 neighbouring beams of each scan line, leaving depth edges sharp.
  roomscan::ScanSmoothing<roomscan::PointScan> smoothing;
  smoothing.setWindowSize(5);
  smoothing.setMaxRangeJump(0.05f);
  smoothing.setInputCloud(sweep);
  pcl::PointCloud<roomscan::PointScan>::Ptr smoothed(new pcl::PointCloud<roomscan::PointScan>);
  smoothing.filter(*smoothed);

  roomscan::GridPlaneSegmentation<roomscan::PointScan> seg;
  seg.setInputCloud(smoothed);
  std::vector<roomscan::Plane> planes;
  seg.extract(planes);
  for (const auto& p : planes)
    std::printf("plane %d: normal (%.3f %.3f %.3f), d %.3f m, %zu points, %.2f m2, rms %.1f mm\n", p.id, p.normal.x(),
                p.normal.y(), p.normal.z(), p.d, p.inliers.size(), p.area(), 1000 * p.rms);
  return planes.empty() ? 1 : 0;
}
