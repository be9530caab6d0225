// SPDX-License-Identifier: BSD-3-Clause
// Uses the installed roomscan: a PointScan cloud and a Plane.
#include <roomscan/plane.h>
#include <roomscan/point_types.h>
#include <roomscan/version.h>

#include <pcl/point_cloud.h>

#include <cstdio>

int
main()
{
  pcl::PointCloud<roomscan::PointScan> cloud(361, 2);
  roomscan::Plane floor;
  floor.normal = Eigen::Vector3f::UnitZ();
  floor.d = -1.0f;
  const float dist = floor.distance(Eigen::Vector3f(0.0f, 0.0f, 1.0f));
  std::printf("roomscan %s: %zu points, distance %.1f\n", ROOMSCAN_VERSION_STRING, cloud.size(), dist);
  return (cloud.size() == 722 && dist == 2.0f) ? 0 : 1;
}
