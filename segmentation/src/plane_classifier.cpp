// SPDX-License-Identifier: BSD-3-Clause
// PlaneClassifier: geometric rules for room primitives, up estimation, landmark export.
#include <roomscan/segmentation/plane_classifier.h>

#include "classifier/geometry.h"
#include "classifier/rules.h"

#include <pcl/console/print.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

using classifier::horizontalAxis;
using classifier::kDegToRad;
using classifier::planeCorners;

void
checkRange(const char* field, float value, float lo, float hi, bool lo_open, bool hi_open)
{
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && (hi_open ? value < hi : value <= hi);
  if (!ok)
    throw std::invalid_argument(std::string("roomscan::PlaneClassifier::") + field + " is " + std::to_string(value) +
                                "; valid: " + (lo_open ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) +
                                (hi_open ? ")" : "]"));
}

void
checkPositive(const char* field, float value)
{
  checkRange(field, value, 0.0f, std::numeric_limits<float>::max(), true, false);
}

void
checkNonNegative(const char* field, float value)
{
  checkRange(field, value, 0.0f, std::numeric_limits<float>::max(), false, false);
}

void
checkOrder(const char* lo_field, float lo, const char* hi_field, float hi)
{
  if (!(lo <= hi))
    throw std::invalid_argument(std::string("roomscan::PlaneClassifier::") + lo_field + " (" + std::to_string(lo) +
                                ") must not exceed " + hi_field + " (" + std::to_string(hi) + ")");
}

nlohmann::json
json3(const Eigen::Vector3f& v)
{
  return {v.x(), v.y(), v.z()};
}

nlohmann::json
json2(const Eigen::Vector2f& v)
{
  return {v.x(), v.y()};
}

} // namespace

void
PlaneClassifier::Params::validate() const
{
  checkRange("horizontal_max_tilt", horizontal_max_tilt, 0.0f, 45.0f, true, true);
  checkRange("vertical_max_tilt", vertical_max_tilt, 0.0f, 45.0f, true, true);
  checkRange("parallel_max_angle", parallel_max_angle, 0.0f, 45.0f, true, true);
  checkRange("up_orthogonal_tolerance", up_orthogonal_tolerance, 0.0f, 45.0f, true, true);
  checkNonNegative("up_sensor_min_height", up_sensor_min_height);
  checkOrder("up_sensor_min_height", up_sensor_min_height, "up_sensor_max_height", up_sensor_max_height);
  checkOrder("min_room_height", min_room_height, "up_room_max_height", up_room_max_height);
  checkRange("floor_min_share", floor_min_share, 0.0f, 1.0f, false, false);
  checkNonNegative("floor_patch_max_depth", floor_patch_max_depth);
  checkRange("up_min_margin", up_min_margin, 0.0f, 1.0f, true, true);
  checkRange("up_no_floor_factor", up_no_floor_factor, 0.0f, 1.0f, true, false);
  checkRange("up_frame_prior", up_frame_prior, 1.0f, 10.0f, false, false);
  checkRange("up_frame_prior_angle", up_frame_prior_angle, 0.0f, 90.0f, true, true);
  checkRange("up_frame_veto", up_frame_veto, 1.0f, 100.0f, false, false);
  checkRange("up_frame_veto_no_axis", up_frame_veto_no_axis, 1.0f, 100.0f, false, false);
  checkRange("up_tilt_axis_angle", up_tilt_axis_angle, 0.0f, 90.0f, true, true);
  checkRange("up_tilt_axis_factor", up_tilt_axis_factor, 0.0f, 1.0f, true, false);
  checkPositive("floor_min_area", floor_min_area);
  checkPositive("ceiling_min_area", ceiling_min_area);
  checkNonNegative("floor_height_tolerance", floor_height_tolerance);
  checkPositive("min_room_height", min_room_height);
  checkPositive("wall_min_area", wall_min_area);
  checkNonNegative("wall_min_width", wall_min_width);
  checkNonNegative("wall_floor_gap", wall_floor_gap);
  checkNonNegative("wall_ceiling_gap", wall_ceiling_gap);
  checkPositive("wall_min_height", wall_min_height);
  checkPositive("wall_partial_min_height", wall_partial_min_height);
  checkPositive("wall_large_area", wall_large_area);
  checkPositive("wall_large_width", wall_large_width);
  checkPositive("wall_large_min_height", wall_large_min_height);
  checkPositive("cupboard_free_min_height", cupboard_free_min_height);
  checkNonNegative("wall_coplanar_distance", wall_coplanar_distance);
  checkPositive("wall_piece_min_area", wall_piece_min_area);
  checkNonNegative("wall_line_gap", wall_line_gap);
  checkPositive("door_min_width", door_min_width);
  checkOrder("door_min_width", door_min_width, "door_max_width", door_max_width);
  checkPositive("door_min_height", door_min_height);
  checkOrder("door_min_height", door_min_height, "door_max_height", door_max_height);
  checkNonNegative("door_floor_gap", door_floor_gap);
  checkNonNegative("door_max_recess", door_max_recess);
  checkNonNegative("door_max_protrusion", door_max_protrusion);
  checkNonNegative("window_min_depth", window_min_depth);
  checkOrder("window_min_depth", window_min_depth, "window_max_depth", window_max_depth);
  checkPositive("window_min_width", window_min_width);
  checkOrder("window_min_width", window_min_width, "window_max_width", window_max_width);
  checkPositive("window_min_height", window_min_height);
  checkOrder("window_min_height", window_min_height, "window_max_height", window_max_height);
  checkNonNegative("window_min_sill", window_min_sill);
  checkPositive("cupboard_min_width", cupboard_min_width);
  checkPositive("cupboard_min_height", cupboard_min_height);
  checkNonNegative("cupboard_floor_gap", cupboard_floor_gap);
  checkNonNegative("cupboard_min_top_gap", cupboard_min_top_gap);
  checkPositive("cupboard_max_wall_distance", cupboard_max_wall_distance);
  checkNonNegative("table_min_height", table_min_height);
  checkOrder("table_min_height", table_min_height, "table_max_height", table_max_height);
  checkPositive("table_min_area", table_min_area);
  checkOrder("table_min_area", table_min_area, "table_max_area", table_max_area);
  checkPositive("table_min_side", table_min_side);
  checkOrder("table_min_side", table_min_side, "table_max_side", table_max_side);
  checkPositive("up_min_area", up_min_area);
}

void
PlaneClassifier::setParams(const Params& params)
{
  params.validate();
  params_ = params;
}

void
PlaneClassifier::setUp(const Eigen::Vector3f& up)
{
  if (!up.allFinite() || up.norm() < 1e-6f)
    throw std::invalid_argument("roomscan::PlaneClassifier::setUp: up is (" + std::to_string(up.x()) + ", " +
                                std::to_string(up.y()) + ", " + std::to_string(up.z()) +
                                "); valid: any finite non-zero vector");
  up_ = up.normalized();
}

std::optional<Eigen::Vector3f>
PlaneClassifier::estimateUp(const std::vector<Plane>& planes, const Eigen::Vector3f& prior) const
{
  const std::vector<classifier::Family> groups =
    classifier::normalFamilies(planes, params_.up_min_area, params_.parallel_max_angle);
  const float sin_orth = std::sin(params_.up_orthogonal_tolerance * kDegToRad);
  auto orthogonal = [&](const classifier::Family& x, const classifier::Family& y) {
    return std::abs(x.sum.normalized().dot(y.sum.normalized())) <= sin_orth;
  };
  // The dominant group with an orthogonal partner, its largest partner, and a third axis if there is one.
  int c1 = -1, c2 = -1, c3 = -1;
  for (std::size_t i = 0; i < groups.size(); ++i)
    for (std::size_t j = 0; j < groups.size(); ++j)
      if (i != j && orthogonal(groups[i], groups[j]) && (c1 < 0 || groups[i].area > groups[c1].area))
        c1 = static_cast<int>(i);
  if (c1 < 0)
    return std::nullopt;
  for (std::size_t j = 0; j < groups.size(); ++j)
    if (static_cast<int>(j) != c1 && orthogonal(groups[c1], groups[j]) && (c2 < 0 || groups[j].area > groups[c2].area))
      c2 = static_cast<int>(j);
  for (std::size_t k = 0; k < groups.size(); ++k)
    if (static_cast<int>(k) != c1 && static_cast<int>(k) != c2 && orthogonal(groups[c1], groups[k]) &&
        orthogonal(groups[c2], groups[k]) && (c3 < 0 || groups[k].area > groups[c3].area))
      c3 = static_cast<int>(k);
  int best = c1;
  for (int c : {c2, c3})
    if (c >= 0 && groups[c].largest > groups[best].largest)
      best = c;
  Eigen::Vector3f up = groups[best].sum.normalized();
  if (up.dot(prior) < 0.0f)
    up = -up;
  return up;
}

void
PlaneClassifier::classify(std::vector<Plane>& planes)
{
  info_ = Info{};
  info_.up = up_;
  if (auto_up_) {
    info_.up_estimate = estimateUpFromRoom(planes);
    info_.up_source = info_.up_estimate.axis_known ? UpSource::planes : UpSource::none;
    info_.up = info_.up_estimate.up;
    info_.up_estimated = info_.up_estimate.axis_known;
  } else if (estimate_up_) {
    if (const auto est = estimateUp(planes, up_)) {
      info_.up = *est;
      info_.up_estimated = true;
      info_.up_source = UpSource::orthogonal;
    } else if (!planes.empty()) {
      PCL_WARN("[roomscan::PlaneClassifier::classify] No mutually orthogonal large planes: up not estimated, "
               "using (%g, %g, %g)\n",
               up_.x(), up_.y(), up_.z());
    }
  }
  classifier::RuleResult r = classifier::applyRules(planes, info_.up, sensor_origin_, params_);
  const bool axis_known = !auto_up_ || info_.up_estimate.axis_known;
  const bool sign_known = !auto_up_ || info_.up_estimate.sign_known;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    // Without the axis no class is sure; without the sign only walls are (they read the same upside down).
    const bool sure = axis_known && (sign_known || r.label[i] == PlaneClass::wall);
    planes[i].label = sure ? r.label[i] : PlaneClass::unknown;
    planes[i].label_confidence = sure ? r.confidence[i] : 0.0f;
    if (!sure)
      r.host[i] = -1;
  }
  info_.host = std::move(r.host);
  if (sign_known) {
    info_.floor_height = r.floor_height;
    info_.ceiling_height = r.ceiling_height;
  }
}

FloorPlanFrame
FloorPlanFrame::fromUp(const Eigen::Vector3f& up)
{
  FloorPlanFrame f;
  f.up = up.normalized();
  Eigen::Vector3f x = Eigen::Vector3f::UnitX();
  if (std::abs(x.dot(f.up)) > std::cos(30.0f * kDegToRad))
    x = Eigen::Vector3f::UnitY();
  f.x_axis = (x - x.dot(f.up) * f.up).normalized();
  f.y_axis = f.up.cross(f.x_axis);
  return f;
}

FloorPlanLine
floorPlanLine(const Plane& plane, const FloorPlanFrame& frame)
{
  FloorPlanLine line;
  const Eigen::Vector3f n = plane.normal.normalized();
  const Eigen::Vector3f along = horizontalAxis(frame.up, n, plane.u);
  float t0 = std::numeric_limits<float>::max(), t1 = std::numeric_limits<float>::lowest();
  for (const auto& c : planeCorners(plane)) {
    const float t = along.dot(c - plane.centroid);
    t0 = std::min(t0, t);
    t1 = std::max(t1, t);
  }
  const Eigen::Vector2f c2 = frame.toFloor(plane.centroid), a2 = frame.toFloor(along).normalized();
  line.start = c2 + t0 * a2;
  line.end = c2 + t1 * a2;
  const Eigen::Vector2f n2 = frame.toFloor(n);
  line.normal = n2.norm() > 1e-6f ? Eigen::Vector2f(n2.normalized()) : Eigen::Vector2f(-a2.y(), a2.x());
  line.offset = line.normal.dot(c2);
  return line;
}

nlohmann::json
landmarksToJson(const std::vector<Plane>& planes, const Eigen::Vector3f& up, bool include_other)
{
  const FloorPlanFrame frame = FloorPlanFrame::fromUp(up);
  nlohmann::json out;
  out["up"] = json3(frame.up);
  out["floor_frame"] = {{"x_axis", json3(frame.x_axis)}, {"y_axis", json3(frame.y_axis)}};
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : planes) {
    if (p.label == PlaneClass::unknown || (p.label == PlaneClass::other && !include_other))
      continue;
    nlohmann::json j;
    j["id"] = p.id;
    j["class"] = toString(p.label);
    j["confidence"] = p.label_confidence;
    j["plane"] = {{"normal", json3(p.normal)}, {"d", p.d}};
    j["centroid"] = json3(p.centroid);
    nlohmann::json corners = nlohmann::json::array();
    for (const auto& c : p.rectangleCorners())
      corners.push_back(json3(c));
    j["rectangle"] = {{"u", json3(p.u)},
                      {"v", json3(p.v)},
                      {"min", json2(p.rect_min)},
                      {"max", json2(p.rect_max)},
                      {"corners", corners}};
    j["area"] = p.area();
    switch (p.label) {
      case PlaneClass::floor:
      case PlaneClass::ceiling:
      case PlaneClass::table:
        j["height"] = frame.up.dot(p.centroid);
        break;
      case PlaneClass::wall:
      case PlaneClass::door:
      case PlaneClass::window:
      case PlaneClass::cupboard: {
        const FloorPlanLine l = floorPlanLine(p, frame);
        j["floor_line"] = {
          {"start", json2(l.start)}, {"end", json2(l.end)}, {"normal", json2(l.normal)}, {"offset", l.offset}};
        break;
      }
      default:
        break;
    }
    list.push_back(j);
  }
  out["landmarks"] = list;
  return out;
}

} // namespace roomscan
