// SPDX-License-Identifier: BSD-3-Clause
// Example 4: extract the planes of a PCD file and render cloud and planes to a PNG, off screen.
// usage: xvfb-run -a 04_render IN.pcd OUT.png
#include <roomscan/render/offscreen_renderer.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <pcl/io/pcd_io.h>

#include <cstdio>

int
main(int argc, char** argv)
{
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s IN.pcd OUT.png\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  if (pcl::io::loadPCDFile(argv[1], *cloud) < 0)
    return 1;
  roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setInputCloud(cloud);
  std::vector<roomscan::Plane> planes;
  seg.extract(planes);
  std::vector<int> labels(cloud->size(), -1);
  for (const auto& p : planes)
    for (auto i : p.inliers)
      labels[i] = p.id;

  roomscan::RenderOptions options;
  options.width = 800;
  options.height = 600;
  options.coloring = roomscan::RenderColoring::label;
  roomscan::OffscreenRenderer renderer;
  renderer.setOptions(options);
  renderer.setInputCloud(cloud);
  renderer.setLabels(labels);
  renderer.setPlanes(planes);
  renderer.renderToPNG(argv[2]); // throws roomscan::DeviceError without a display: run under xvfb-run -a
  std::printf("%zu planes -> %s\n", planes.size(), argv[2]);
  return 0;
}
