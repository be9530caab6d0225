// SPDX-License-Identifier: BSD-3-Clause
// Example 6: the sweeps of a path in, one map of plane landmarks out: each sweep's pose in the frame of the first
// and the map's planes, each known from every stop that saw it.   usage: 06_map_a_path SWEEP.pcd...
#include <roomscan/mapping/plane_map.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdio>

int
main(int argc, char** argv)
{
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SWEEP.pcd...\n", argv[0]);
    return 2;
  }
  roomscan::PlaneMap map; // extracts each sweep's planes with GridPlaneSegmentation (hull outlines)
  for (int k = 1; k < argc; ++k) {
    pcl::PointCloud<pcl::PointXYZ> sweep;
    if (pcl::io::loadPCDFile(argv[k], sweep) < 0)
      return 1;
    // No odometry here: each sweep is searched near the last pose. With odometry pass the guess
    // last_pose * odometry[last]^-1 * odometry[k] as the second argument.
    const roomscan::PlaneMapSweepResult r = map.addSweep(sweep);
    if (!r.converged) {
      std::printf("sweep %d skipped: %s\n", k - 1, r.reason.c_str());
      continue;
    }
    const Eigen::Vector3d t = r.pose.translation();
    std::printf("sweep %d at %.3f %.3f %.3f: %d planes, %d joined map planes, %d new\n", k - 1, t.x(), t.y(), t.z(),
                r.planes, r.joined, r.created);
  }
  map.classify(); // on all the evidence; up = +z of the first sweep
  for (const roomscan::MapPlane& p : map.getPlanes())
    std::printf("plane %d: %-8s normal %6.3f %6.3f %6.3f d %6.3f, %.2f m^2, seen by %zu sweeps\n", p.id,
                roomscan::toString(p.label).c_str(), p.normal.x(), p.normal.y(), p.normal.z(), p.d, p.area,
                p.sweeps.size());
  // map.save("map.json") keeps it; PlaneMap::load() resumes it.
  return 0;
}
