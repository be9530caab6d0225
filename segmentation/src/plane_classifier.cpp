// SPDX-License-Identifier: BSD-3-Clause
// PlaneClassifier: geometric rules for room primitives, up estimation, landmark export.
#include <roomscan/segmentation/plane_classifier.h>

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

constexpr float kDegToRad = 0.017453292519943295f;
constexpr float kRadToDeg = 57.29577951308232f;

/** Linear 0 at `zero`, 1 at `one`, clamped (either direction). */
float
ramp(float x, float zero, float one)
{
  if (zero == one)
    return x >= one ? 1.0f : 0.0f;
  return std::clamp((x - zero) / (one - zero), 0.0f, 1.0f);
}

/** How far inside [lo, hi] x is: 0 at a bound, 1 a quarter of the range inside. */
float
rangeMargin(float x, float lo, float hi)
{
  const float q = 0.25f * (hi - lo);
  return q > 0.0f ? std::clamp(std::min(x - lo, hi - x) / q, 0.0f, 1.0f) : 1.0f;
}

float
confidence(std::initializer_list<float> margins, float cap = 1.0f)
{
  float sum = 0.0f;
  for (float m : margins)
    sum += m;
  const float c = 0.5f + 0.5f * sum / static_cast<float>(std::max<std::size_t>(1, margins.size()));
  return std::min(c, cap);
}

bool
finite(const Eigen::Vector3f& v)
{
  return v.allFinite();
}

/** What the rules need of one plane, in the up frame. */
struct Geometry
{
  bool valid = false;
  bool horizontal = false;
  bool vertical = false;
  float tilt_deg = 90.0f; // angle between normal and up
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  float height = 0.0f; // <up, centroid>
  float lo = 0.0f;     // height range of the corners
  float hi = 0.0f;
  Eigen::Vector3f along = Eigen::Vector3f::UnitX(); // horizontal in-plane axis
  float a0 = 0.0f;                                  // extent along `along`
  float a1 = 0.0f;
  float area = 0.0f;
  float side_min = 0.0f; // in-plane extents along u and v
  float side_max = 0.0f;
  std::vector<Eigen::Vector3f> corners;

  float width() const { return a1 - a0; }
  float extent() const { return hi - lo; }
};

std::vector<Eigen::Vector3f>
planeCorners(const Plane& p)
{
  std::vector<Eigen::Vector3f> c;
  const Eigen::Vector2f e = p.rect_max - p.rect_min;
  if (e.x() > 0.0f && e.y() > 0.0f) {
    for (const auto& k : p.rectangleCorners())
      c.push_back(k);
  } else if ((p.box_max.array() >= p.box_min.array()).all() && p.box_max != p.box_min) {
    for (int k = 0; k < 8; ++k)
      c.emplace_back(k & 1 ? p.box_max.x() : p.box_min.x(), k & 2 ? p.box_max.y() : p.box_min.y(),
                     k & 4 ? p.box_max.z() : p.box_min.z());
  } else {
    c.push_back(p.centroid);
  }
  return c;
}

/** Unit horizontal direction in a plane of normal n: up x n (u when the plane is horizontal). */
Eigen::Vector3f
horizontalAxis(const Eigen::Vector3f& up, const Eigen::Vector3f& n, const Eigen::Vector3f& fallback)
{
  const Eigen::Vector3f a = up.cross(n);
  if (a.norm() > 1e-3f)
    return a.normalized();
  const Eigen::Vector3f f = fallback - fallback.dot(up) * up;
  return f.norm() > 1e-6f ? f.normalized() : up.unitOrthogonal();
}

Geometry
measure(const Plane& p, const Eigen::Vector3f& up, const PlaneClassifier::Params& params)
{
  Geometry g;
  if (!finite(p.normal) || !finite(p.centroid) || p.normal.norm() < 1e-6f || !finite(p.u) || !finite(p.v))
    return g;
  g.normal = p.normal.normalized();
  g.centroid = p.centroid;
  g.corners = planeCorners(p);
  for (const auto& c : g.corners)
    if (!finite(c))
      return g;
  g.area = p.area();
  if (!std::isfinite(g.area))
    return g;
  g.valid = true;
  g.tilt_deg = std::acos(std::min(1.0f, std::abs(g.normal.dot(up)))) * kRadToDeg;
  g.horizontal = g.tilt_deg <= params.horizontal_max_tilt;
  g.vertical = g.tilt_deg >= 90.0f - params.vertical_max_tilt;
  g.height = up.dot(p.centroid);
  g.along = horizontalAxis(up, g.normal, p.u);
  g.lo = g.a0 = std::numeric_limits<float>::max();
  g.hi = g.a1 = std::numeric_limits<float>::lowest();
  float u0 = g.lo, u1 = g.hi, v0 = g.lo, v1 = g.hi;
  for (const auto& c : g.corners) {
    const float h = up.dot(c), a = g.along.dot(c), cu = p.u.dot(c), cv = p.v.dot(c);
    g.lo = std::min(g.lo, h);
    g.hi = std::max(g.hi, h);
    g.a0 = std::min(g.a0, a);
    g.a1 = std::max(g.a1, a);
    u0 = std::min(u0, cu);
    u1 = std::max(u1, cu);
    v0 = std::min(v0, cv);
    v1 = std::max(v1, cv);
  }
  g.side_min = std::min(u1 - u0, v1 - v0);
  g.side_max = std::max(u1 - u0, v1 - v0);
  return g;
}

/** Relations of a plane to a (wall) plane. */
struct Relation
{
  float angle_deg = 90.0f; // between the normals, sign ignored
  float offset = 0.0f;     // signed distance of the plane's centroid from the wall plane (+ = in front)
  float gap = 0.0f;        // horizontal gap between the two along the wall (0 when they overlap)
};

Relation
relate(const Geometry& wall, const Geometry& g)
{
  Relation r;
  r.angle_deg = std::acos(std::min(1.0f, std::abs(wall.normal.dot(g.normal)))) * kRadToDeg;
  r.offset = wall.normal.dot(g.centroid - wall.centroid);
  float b0 = std::numeric_limits<float>::max(), b1 = std::numeric_limits<float>::lowest();
  for (const auto& c : g.corners) {
    const float a = wall.along.dot(c);
    b0 = std::min(b0, a);
    b1 = std::max(b1, a);
  }
  r.gap = std::max(0.0f, std::max(b0 - wall.a1, wall.a0 - b1));
  return r;
}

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
  struct Group
  {
    Eigen::Vector3f first;                         // normal of its largest plane
    Eigen::Vector3f sum = Eigen::Vector3f::Zero(); // area-weighted, sign-aligned normals
    float area = 0.0f;
    float largest = 0.0f;
  };
  std::vector<std::pair<float, Eigen::Vector3f>> large; // (area, unit normal)
  for (const auto& p : planes) {
    const float a = p.area();
    if (std::isfinite(a) && a >= params_.up_min_area && p.normal.allFinite() && p.normal.norm() > 1e-6f)
      large.emplace_back(a, p.normal.normalized());
  }
  std::stable_sort(large.begin(), large.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  const float cos_parallel = std::cos(params_.parallel_max_angle * kDegToRad);
  std::vector<Group> groups;
  for (const auto& [a, n] : large) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const Group& g) { return std::abs(g.sum.normalized().dot(n)) >= cos_parallel; });
    if (it == groups.end()) {
      groups.push_back(Group{n});
      it = groups.end() - 1;
      it->largest = a;
    }
    it->sum += a * (n.dot(it->first) >= 0.0f ? n : Eigen::Vector3f(-n));
    it->area += a;
  }
  const float sin_orth = std::sin(params_.up_orthogonal_tolerance * kDegToRad);
  auto orthogonal = [&](const Group& x, const Group& y) {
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
  const Params& P = params_;
  info_ = Info{};
  info_.up = up_;
  if (estimate_up_) {
    if (const auto est = estimateUp(planes, up_)) {
      info_.up = *est;
      info_.up_estimated = true;
    } else if (!planes.empty()) {
      PCL_WARN("[roomscan::PlaneClassifier::classify] No mutually orthogonal large planes: up not estimated, "
               "using (%g, %g, %g)\n",
               up_.x(), up_.y(), up_.z());
    }
  }
  const Eigen::Vector3f up = info_.up;
  const std::size_t n = planes.size();
  info_.host.assign(n, -1);
  std::vector<Geometry> geo(n);
  for (std::size_t i = 0; i < n; ++i) {
    geo[i] = measure(planes[i], up, P);
    planes[i].label = PlaneClass::unknown;
    planes[i].label_confidence = 0.0f;
  }
  auto unlabelled = [&](std::size_t i) { return geo[i].valid && planes[i].label == PlaneClass::unknown; };
  auto set = [&](std::size_t i, PlaneClass c, float conf, int host = -1) {
    planes[i].label = c;
    planes[i].label_confidence = conf;
    info_.host[i] = host;
  };
  const float sensor_h = up.dot(sensor_origin_);
  const float tilt_h = P.horizontal_max_tilt, tilt_v = P.vertical_max_tilt;
  auto tiltMarginH = [&](const Geometry& g) { return ramp(g.tilt_deg, tilt_h, 0.0f); };
  auto tiltMarginV = [&](const Geometry& g) { return ramp(g.tilt_deg, 90.0f - tilt_v, 90.0f); };

  // 1., 2. floor and ceiling, each with its pieces
  auto levelWithPieces = [&](PlaneClass c, int main, float min_area) {
    const float h = geo[main].height;
    set(main, c, confidence({tiltMarginH(geo[main]), ramp(geo[main].area, min_area, 3.0f * min_area)}));
    for (std::size_t i = 0; i < n; ++i)
      if (unlabelled(i) && geo[i].horizontal && std::abs(geo[i].height - h) <= P.floor_height_tolerance)
        set(
          i, c,
          confidence({tiltMarginH(geo[i]), ramp(std::abs(geo[i].height - h), P.floor_height_tolerance, 0.0f)}, 0.75f));
    return h;
  };
  int floor_idx = -1, ceiling_idx = -1;
  for (std::size_t i = 0; i < n; ++i)
    if (unlabelled(i) && geo[i].horizontal && geo[i].area >= P.floor_min_area && geo[i].height < sensor_h &&
        (floor_idx < 0 || geo[i].height < geo[floor_idx].height))
      floor_idx = static_cast<int>(i);
  if (floor_idx >= 0)
    info_.floor_height = levelWithPieces(PlaneClass::floor, floor_idx, P.floor_min_area);
  for (std::size_t i = 0; i < n; ++i)
    if (unlabelled(i) && geo[i].horizontal && geo[i].area >= P.ceiling_min_area && geo[i].height > sensor_h &&
        (!info_.floor_height || geo[i].height - *info_.floor_height >= P.min_room_height) &&
        (ceiling_idx < 0 || geo[i].height > geo[ceiling_idx].height))
      ceiling_idx = static_cast<int>(i);
  if (ceiling_idx >= 0)
    info_.ceiling_height = levelWithPieces(PlaneClass::ceiling, ceiling_idx, P.ceiling_min_area);
  const std::optional<float> floor_h = info_.floor_height, ceiling_h = info_.ceiling_height;

  // 3. wall candidates
  std::vector<bool> candidate(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const Geometry& g = geo[i];
    if (!unlabelled(i) || !g.vertical || g.area < P.wall_min_area || g.width() < P.wall_min_width)
      continue;
    const bool floor_ok = !floor_h || g.lo - *floor_h <= P.wall_floor_gap;
    const bool ceiling_ok = !ceiling_h || *ceiling_h - g.hi <= P.wall_ceiling_gap;
    // A wall seen only in part (far away, beyond the range at the floor or ceiling) is still a wall when
    // it is taller than furniture.
    const bool tall = g.extent() >= P.wall_min_height;
    const bool extent_ok = (floor_h && ceiling_h) || tall;
    const bool large = g.area >= P.wall_large_area && g.width() >= P.wall_large_width &&
                       g.extent() >= P.wall_large_min_height; // bigger than furniture
    candidate[i] = (floor_ok && ceiling_ok && extent_ok) || g.extent() >= P.wall_partial_min_height || large;
  }
  // 4. a candidate standing in front of a larger, taller parallel one is furniture
  std::vector<bool> wall = candidate;
  for (std::size_t i = 0; i < n; ++i) {
    if (!candidate[i])
      continue;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || !candidate[j] || geo[j].area <= geo[i].area)
        continue;
      const Relation r = relate(geo[j], geo[i]);
      if (r.angle_deg <= P.parallel_max_angle && r.offset > P.wall_coplanar_distance &&
          r.offset <= P.cupboard_max_wall_distance && r.gap <= P.wall_line_gap &&
          geo[j].hi - geo[i].hi >= P.cupboard_min_top_gap) {
        wall[i] = false;
        break;
      }
    }
  }
  // 5. doors: door-sized planes by a wider wall that is not door-sized itself
  std::vector<bool> door_shaped(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const Geometry& g = geo[i];
    door_shaped[i] = unlabelled(i) && g.vertical && g.width() >= P.door_min_width && g.width() <= P.door_max_width &&
                     g.extent() >= P.door_min_height && g.extent() <= P.door_max_height &&
                     (!floor_h || g.lo - *floor_h <= P.door_floor_gap);
  }
  std::vector<int> door_host(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!door_shaped[i])
      continue;
    float best = std::numeric_limits<float>::max();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || !wall[j] || door_shaped[j] || geo[j].width() <= geo[i].width())
        continue;
      const Relation r = relate(geo[j], geo[i]);
      if (r.angle_deg <= P.parallel_max_angle && r.offset >= -P.door_max_recess && r.offset <= P.door_max_protrusion &&
          r.gap <= P.wall_line_gap && std::abs(r.offset) < best) {
        best = std::abs(r.offset);
        door_host[i] = static_cast<int>(j);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (door_host[i] < 0)
      continue;
    const Geometry& g = geo[i];
    const Relation r = relate(geo[door_host[i]], g);
    set(i, PlaneClass::door,
        confidence({tiltMarginV(g), ramp(r.angle_deg, P.parallel_max_angle, 0.0f),
                    rangeMargin(g.width(), P.door_min_width, P.door_max_width),
                    rangeMargin(g.extent(), P.door_min_height, P.door_max_height)}),
        door_host[i]);
    wall[i] = false;
  }
  std::vector<std::size_t> walls;
  for (std::size_t i = 0; i < n; ++i) {
    if (!wall[i])
      continue;
    const Geometry& g = geo[i];
    const float floor_m = floor_h ? ramp(g.lo - *floor_h, P.wall_floor_gap, 0.0f)
                                  : ramp(g.extent(), P.wall_min_height, 1.3f * P.wall_min_height);
    const float ceiling_m = ceiling_h ? ramp(*ceiling_h - g.hi, P.wall_ceiling_gap, 0.0f)
                                      : ramp(g.extent(), P.wall_min_height, 1.3f * P.wall_min_height);
    set(i, PlaneClass::wall,
        confidence({tiltMarginV(g), ramp(g.area, P.wall_min_area, 3.0f * P.wall_min_area), floor_m, ceiling_m}));
    walls.push_back(i);
  }
  // The wall a plane relates to best by `accept` (smallest |offset|), -1 if none.
  auto findWall = [&](std::size_t i, auto accept) {
    int host = -1;
    float best = std::numeric_limits<float>::max();
    for (std::size_t j : walls) {
      const Relation r = relate(geo[j], geo[i]);
      if (j != i && r.gap <= P.wall_line_gap && accept(j, r) && std::abs(r.offset) < best) {
        best = std::abs(r.offset);
        host = static_cast<int>(j);
      }
    }
    return host;
  };

  // 6. windows: recessed behind a wall, not reaching the floor
  for (std::size_t i = 0; i < n; ++i) {
    const Geometry& g = geo[i];
    if (!unlabelled(i) || !g.vertical || g.width() < P.window_min_width || g.width() > P.window_max_width ||
        g.extent() < P.window_min_height || g.extent() > P.window_max_height)
      continue;
    const int host = findWall(i, [&](std::size_t j, const Relation& r) {
      const float bottom = floor_h ? *floor_h : geo[j].lo;
      return r.angle_deg <= P.parallel_max_angle && r.offset <= -P.window_min_depth &&
             r.offset >= -P.window_max_depth && g.lo - bottom >= P.window_min_sill;
    });
    if (host >= 0) {
      const Relation r = relate(geo[host], g);
      set(i, PlaneClass::window,
          confidence({tiltMarginV(g), ramp(r.angle_deg, P.parallel_max_angle, 0.0f),
                      rangeMargin(-r.offset, P.window_min_depth, P.window_max_depth)}),
          host);
    }
  }
  // 7. wall pieces: coplanar with a wall, reaching its bottom or top, or above furniture height
  for (std::size_t i = 0; i < n; ++i) {
    const Geometry& g = geo[i];
    if (!unlabelled(i) || !g.vertical || g.area < P.wall_piece_min_area)
      continue;
    const int host = findWall(i, [&](std::size_t j, const Relation& r) {
      const float bottom = floor_h ? *floor_h : geo[j].lo, top = ceiling_h ? *ceiling_h : geo[j].hi;
      return r.angle_deg <= P.parallel_max_angle && std::abs(r.offset) <= P.wall_coplanar_distance &&
             (g.lo - bottom <= P.wall_floor_gap || top - g.hi <= P.wall_ceiling_gap ||
              g.hi - bottom >= P.wall_partial_min_height);
    });
    if (host >= 0) {
      const Relation r = relate(geo[host], g);
      set(i, PlaneClass::wall,
          confidence({tiltMarginV(g), ramp(std::abs(r.offset), P.wall_coplanar_distance, 0.0f)}, 0.75f), host);
    }
  }
  // 8. cupboards: standing on the floor in front of a wall, not reaching the ceiling
  for (std::size_t i = 0; floor_h && i < n; ++i) {
    const Geometry& g = geo[i];
    if (!unlabelled(i) || !g.vertical || g.width() < P.cupboard_min_width || g.extent() < P.cupboard_min_height ||
        g.lo - *floor_h > P.cupboard_floor_gap)
      continue;
    const int host = findWall(i, [&](std::size_t j, const Relation& r) {
      const float top = ceiling_h ? *ceiling_h : geo[j].hi;
      return r.offset > 0.0f && r.offset <= P.cupboard_max_wall_distance && top - g.hi >= P.cupboard_min_top_gap;
    });
    if (host >= 0) {
      const float top = ceiling_h ? *ceiling_h : geo[host].hi;
      set(i, PlaneClass::cupboard,
          confidence({tiltMarginV(g), ramp(g.lo - *floor_h, P.cupboard_floor_gap, 0.0f),
                      ramp(top - g.hi, P.cupboard_min_top_gap, 2.0f * P.cupboard_min_top_gap)}),
          host);
    }
  }
  // 8b. free-standing furniture faces: on the floor, taller than desks, well below the ceiling, not wider
  //     than a cupboard (the sides of cupboards, cabinets across a corridor)
  for (std::size_t i = 0; floor_h && i < n; ++i) {
    const Geometry& g = geo[i];
    if (!unlabelled(i) || !g.vertical || g.extent() < P.cupboard_free_min_height ||
        g.width() > P.cupboard_free_max_width || g.lo - *floor_h > P.cupboard_floor_gap ||
        (ceiling_h && *ceiling_h - g.hi < P.cupboard_min_top_gap))
      continue;
    const int behind = findWall(i, [&](std::size_t, const Relation& r) {
      return r.angle_deg <= P.parallel_max_angle && r.offset < -P.wall_coplanar_distance;
    });
    if (behind >= 0)
      continue; // set into or behind a wall (a recess, an opening): not furniture
    set(i, PlaneClass::cupboard,
        confidence({tiltMarginV(g), ramp(g.lo - *floor_h, P.cupboard_floor_gap, 0.0f)}, 0.75f));
  }
  // 9. tables
  for (std::size_t i = 0; floor_h && i < n; ++i) {
    const Geometry& g = geo[i];
    const float above = g.height - (floor_h ? *floor_h : 0.0f);
    if (unlabelled(i) && g.horizontal && above >= P.table_min_height && above <= P.table_max_height &&
        g.area >= P.table_min_area && g.area <= P.table_max_area && g.side_min >= P.table_min_side &&
        g.side_max <= P.table_max_side)
      set(i, PlaneClass::table,
          confidence({tiltMarginH(g), rangeMargin(above, P.table_min_height, P.table_max_height),
                      rangeMargin(g.area, P.table_min_area, P.table_max_area)}));
  }
  // 10. the rest
  for (std::size_t i = 0; i < n; ++i)
    if (planes[i].label == PlaneClass::unknown)
      set(i, PlaneClass::other, geo[i].valid && !geo[i].horizontal && !geo[i].vertical ? 1.0f : 0.5f);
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
