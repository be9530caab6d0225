// SPDX-License-Identifier: BSD-3-Clause
// Uses the installed roomscan: a PointScan cloud, a Plane, and a built-in scene of the simulator (roomscan::sim).
#include <roomscan/plane.h>
#include <roomscan/point_types.h>
#include <roomscan/sim/scene.h>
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
  const roomscan::Scene office = roomscan::Scene::load("office");
  std::printf("roomscan %s: %zu points, distance %.1f, scene '%s' with %zu faces\n", ROOMSCAN_VERSION_STRING,
              cloud.size(), dist, office.name().c_str(), office.faces().size());
  return (cloud.size() == 722 && dist == 2.0f && !office.faces().empty()) ? 0 : 1;
}
