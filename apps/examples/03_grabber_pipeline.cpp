// SPDX-License-Identifier: BSD-3-Clause
// Example 3: a TiltScannerGrabber replaying a recording; a callback smooths, extracts and prints each sweep.
// usage: 03_grabber_pipeline DIR   (DIR/serial.bin + DIR/can.log, e.g. from roomscan simulate --record DIR)
#include <roomscan/filters/scan_smoothing.h>
#include <roomscan/io/tilt_scanner_grabber.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>

int
main(int argc, char** argv)
{
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  auto grabber = roomscan::TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log");

  int sweeps = 0;
  // Called in the grabber's thread, once per sweep (see the threading contract of TiltScannerGrabber).
  std::function<roomscan::TiltScannerGrabber::sig_cb_sweep_scan> on_sweep =
    [&sweeps](const pcl::PointCloud<roomscan::PointScan>::ConstPtr& sweep) {
      roomscan::ScanSmoothing<roomscan::PointScan> smoothing;
      smoothing.setInputCloud(sweep);
      pcl::PointCloud<roomscan::PointScan>::Ptr smoothed(new pcl::PointCloud<roomscan::PointScan>);
      smoothing.filter(*smoothed);
      roomscan::GridPlaneSegmentation<roomscan::PointScan> seg;
      seg.setInputCloud(smoothed);
      std::vector<roomscan::Plane> planes;
      seg.extract(planes);
      std::printf("sweep %d: %u x %u, %zu planes\n", sweeps, sweep->width, sweep->height, planes.size());
      for (const auto& p : planes)
        std::printf("  plane %d: normal (%.3f %.3f %.3f), d %.3f m, %zu points\n", p.id, p.normal.x(), p.normal.y(),
                    p.normal.z(), p.d, p.inliers.size());
      ++sweeps;
    };
  grabber->registerCallback(on_sweep);
  grabber->start();
  while (grabber->isRunning()) // a recording ends by itself
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  grabber->stop();
  return sweeps > 0 ? 0 : 1;
}
