// SPDX-License-Identifier: BSD-3-Clause
// labelByNearestPlane: every point to the nearest plane whose grown bounding rectangle holds its projection.
#include <roomscan/plane_labels.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

bool
finite(const pcl::PointXYZ& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

} // namespace

std::vector<int>
labelByNearestPlane(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes, float max_distance,
                    float rect_margin)
{
  if (!(max_distance > 0.0f))
    throw std::invalid_argument("roomscan::labelByNearestPlane: max_distance = " + std::to_string(max_distance) +
                                " m; valid: > 0");
  if (!(rect_margin >= 0.0f))
    throw std::invalid_argument("roomscan::labelByNearestPlane: rect_margin = " + std::to_string(rect_margin) +
                                " m; valid: >= 0");
  std::vector<int> labels(cloud.size(), -1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& pt = cloud[i];
    if (!finite(pt))
      continue;
    const Eigen::Vector3f p = pt.getVector3fMap();
    float best = max_distance;
    for (std::size_t k = 0; k < planes.size(); ++k) {
      const Plane& plane = planes[k];
      const float dist = plane.distance(p);
      if (!(dist <= best))
        continue;
      const Eigen::Vector2f ab = plane.toPlane(p);
      if ((ab.array() < plane.rect_min.array() - rect_margin).any() ||
          (ab.array() > plane.rect_max.array() + rect_margin).any())
        continue;
      best = dist;
      labels[i] = planeColorLabel(plane, k);
    }
  }
  return labels;
}

} // namespace roomscan
