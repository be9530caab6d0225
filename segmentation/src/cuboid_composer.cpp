// SPDX-License-Identifier: BSD-3-Clause
// CuboidComposer: the candidate faces and supports of a set of planes, then the stages in cuboid_*.cpp.
#include "cuboids/stages.h"

#include <roomscan/segmentation/cuboid_composer.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

/** Structure the box stands on or against, never one of its faces. */
bool
isStructure(PlaneClass label)
{
  return label == PlaneClass::floor || label == PlaneClass::ceiling || label == PlaneClass::wall ||
         label == PlaneClass::door || label == PlaneClass::window;
}

} // namespace

void
CuboidParams::validate() const
{
  const auto fail = [](const std::string& field, double value, const std::string& valid) {
    throw std::invalid_argument("roomscan::CuboidParams::validate: " + field + " = " + std::to_string(value) +
                                " is invalid (valid: " + valid + ")");
  };
  if (!(perpendicular_tolerance_deg > 0.0f && perpendicular_tolerance_deg < 45.0f))
    fail("perpendicular_tolerance_deg", perpendicular_tolerance_deg, "(0, 45) deg");
  if (!(edge_distance > 0.0f) || !std::isfinite(edge_distance))
    fail("edge_distance", edge_distance, "> 0 m");
  if (!(min_edge_overlap > 0.0f && min_edge_overlap <= 1.0f))
    fail("min_edge_overlap", min_edge_overlap, "(0, 1]");
  if (!(max_face_area > 0.0f))
    fail("max_face_area", max_face_area, "> 0 m^2");
  if (!(support_gap >= 0.0f) || !std::isfinite(support_gap))
    fail("support_gap", support_gap, ">= 0 m");
  if (!(lone_front_max_depth >= 0.0f) || !std::isfinite(lone_front_max_depth))
    fail("lone_front_max_depth", lone_front_max_depth, ">= 0 m");
  if (!(table_min_height >= 0.0f && table_max_height > table_min_height) || !std::isfinite(table_max_height))
    fail("table_max_height", table_max_height, "finite, > table_min_height >= 0 m");
  if (!(cupboard_min_height > 0.0f) || !std::isfinite(cupboard_min_height))
    fail("cupboard_min_height", cupboard_min_height, "> 0 m");
  if (!(detached_gap > 0.0f) || !std::isfinite(detached_gap))
    fail("detached_gap", detached_gap, "> 0 m");
  if (!(detached_share > 0.0f && detached_share < 0.5f))
    fail("detached_share", detached_share, "(0, 0.5)");
  if (!up.allFinite() || up.norm() < 1e-6f)
    fail("up", up.norm(), "finite and not zero");
}

namespace {

/** Whether plane is a facet of one of the cylinders (see CuboidComposer::setCylinders). */
bool
onACylinder(const Plane& plane, const std::vector<Cylinder>& cylinders, float margin)
{
  return std::any_of(cylinders.begin(), cylinders.end(), [&](const Cylinder& c) {
    const Eigen::Vector3f axis = c.axis.normalized(), to = plane.centroid - c.axis_point;
    const float along = to.dot(axis);
    return std::abs(plane.normal.dot(axis)) < 0.3f && (to - along * axis).norm() < c.radius + margin &&
           along > c.extent.x() - margin && along < c.extent.y() + margin;
  });
}

} // namespace

void
CuboidComposer::compose(const std::vector<Plane>& planes, std::vector<Cuboid>& cuboids) const
{
  cuboids.clear();
  const Eigen::Vector3f up = params_.up.normalized();
  const float tolerance = params_.perpendicular_tolerance_deg * static_cast<float>(M_PI) / 180.0f;
  const float cos_tol = std::cos(tolerance);
  cuboids::Supports supports{std::numeric_limits<float>::quiet_NaN(), {}};
  float floor_area = 0.0f;
  std::vector<bool> candidate(planes.size(), false);
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Plane& p = planes[i];
    if (!p.normal.allFinite() || !p.centroid.allFinite())
      continue;
    if (p.label == PlaneClass::floor && p.area() > floor_area) {
      floor_area = p.area();
      supports.floor_height = p.centroid.dot(up);
    }
    if (p.label == PlaneClass::wall)
      supports.walls.push_back(&p);
    // A box's faces are level or upright; a face tilted between (a sofa's back, a chair's) is none.
    const float tilt_cos = std::abs(p.normal.normalized().dot(up));
    const bool level_or_upright = tilt_cos >= cos_tol || tilt_cos <= std::sin(tolerance);
    candidate[i] = !isStructure(p.label) && level_or_upright && p.area() <= params_.max_face_area && p.area() > 0.0f &&
                   !onACylinder(p, cylinders_, params_.edge_distance);
  }
  for (const auto& group : cuboids::groupFaces(planes, candidate, params_)) {
    Cuboid c = cuboids::buildCuboid(planes, group, supports, cloud_.get(), params_);
    if ((c.size.array() < 0.02f).any() || !c.center.allFinite())
      continue; // a lone front with no wall behind it: no depth
    c.id = static_cast<int>(cuboids.size());
    cuboids.push_back(std::move(c));
  }
}

} // namespace roomscan
