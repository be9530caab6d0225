// SPDX-License-Identifier: BSD-3-Clause
// PlaneClassifier's rules 1 to 10, one method per rule, for one up direction.
#include "rules.h"

#include "geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roomscan::classifier {

namespace {

class Rules
{
public:
  Rules(const std::vector<Plane>& planes, const Eigen::Vector3f& up, const Eigen::Vector3f& sensor_origin,
        const PlaneClassifier::Params& params, bool patches)
    : P(params), n_(planes.size()), sensor_h_(up.dot(sensor_origin)), patches_(patches)
  {
    geo_.reserve(n_);
    for (const auto& p : planes)
      geo_.push_back(measure(p, up, P));
    r_.label.assign(n_, PlaneClass::unknown);
    r_.confidence.assign(n_, 0.0f);
    r_.host.assign(n_, -1);
  }

  RuleResult run()
  {
    floorAndCeiling();
    std::vector<bool> wall = wallCandidates();
    dropFurnitureInFront(wall);
    doors(wall);
    walls(wall);
    windows();
    wallPieces();
    cupboards();
    freeStandingFaces();
    tables();
    rest();
    return std::move(r_);
  }

private:
  bool unlabelled(std::size_t i) const { return geo_[i].valid && r_.label[i] == PlaneClass::unknown; }
  void set(std::size_t i, PlaneClass c, float conf, int host = -1)
  {
    r_.label[i] = c;
    r_.confidence[i] = conf;
    r_.host[i] = host;
  }
  float tiltMarginH(const Geometry& g) const { return ramp(g.tilt_deg, P.horizontal_max_tilt, 0.0f); }
  float tiltMarginV(const Geometry& g) const { return ramp(g.tilt_deg, 90.0f - P.vertical_max_tilt, 90.0f); }

  float levelWithPieces(PlaneClass c, std::size_t main, float min_area);
  bool belowTheFloor(std::size_t i) const;
  void floorAndCeiling();
  std::vector<bool> wallCandidates() const;
  void dropFurnitureInFront(std::vector<bool>& wall) const;
  void doors(std::vector<bool>& wall);
  void walls(const std::vector<bool>& wall);
  template<typename Accept>
  int findWall(std::size_t i, Accept accept) const;
  void windows();
  void wallPieces();
  void cupboards();
  void freeStandingFaces();
  void tables();
  void rest();

  const PlaneClassifier::Params& P;
  std::size_t n_;
  float sensor_h_;
  bool patches_; // rule 1 tells patches below the floor from it
  std::vector<Geometry> geo_;
  std::vector<std::size_t> walls_; // the planes labelled wall by rule 5
  RuleResult r_;
};

/** A floor or ceiling plane and the horizontal planes at its height (the level seen in pieces). */
float
Rules::levelWithPieces(PlaneClass c, std::size_t main, float min_area)
{
  const float h = geo_[main].height;
  set(main, c, confidence({tiltMarginH(geo_[main]), ramp(geo_[main].area, min_area, 3.0f * min_area)}));
  for (std::size_t i = 0; i < n_; ++i)
    if (unlabelled(i) && geo_[i].horizontal && std::abs(geo_[i].height - h) <= P.floor_height_tolerance)
      set(
        i, c,
        confidence({tiltMarginH(geo_[i]), ramp(std::abs(geo_[i].height - h), P.floor_height_tolerance, 0.0f)}, 0.75f));
  return h;
}

/** A patch just below a much larger horizontal plane (a step down, a drain, a pit): that one is the floor. */
bool
Rules::belowTheFloor(std::size_t i) const
{
  for (std::size_t j = 0; j < n_; ++j) {
    const float above = geo_[j].height - geo_[i].height;
    if (j != i && unlabelled(j) && geo_[j].horizontal && geo_[j].height < sensor_h_ && above > 0.0f &&
        above <= P.floor_patch_max_depth && geo_[i].area < P.floor_min_share * geo_[j].area)
      return true;
  }
  return false;
}

// 1., 2. floor and ceiling, each with its pieces
void
Rules::floorAndCeiling()
{
  int floor_idx = -1, ceiling_idx = -1;
  for (std::size_t i = 0; i < n_; ++i)
    if (unlabelled(i) && geo_[i].horizontal && geo_[i].area >= P.floor_min_area && geo_[i].height < sensor_h_ &&
        (floor_idx < 0 || geo_[i].height < geo_[floor_idx].height) && !(patches_ && belowTheFloor(i)))
      floor_idx = static_cast<int>(i);
  if (floor_idx >= 0)
    r_.floor_height = levelWithPieces(PlaneClass::floor, floor_idx, P.floor_min_area);
  for (std::size_t i = 0; i < n_; ++i)
    if (unlabelled(i) && geo_[i].horizontal && geo_[i].area >= P.ceiling_min_area && geo_[i].height > sensor_h_ &&
        (!r_.floor_height || geo_[i].height - *r_.floor_height >= P.min_room_height) &&
        (ceiling_idx < 0 || geo_[i].height > geo_[ceiling_idx].height))
      ceiling_idx = static_cast<int>(i);
  if (ceiling_idx >= 0)
    r_.ceiling_height = levelWithPieces(PlaneClass::ceiling, ceiling_idx, P.ceiling_min_area);
}

// 3. wall candidates
std::vector<bool>
Rules::wallCandidates() const
{
  const std::optional<float> floor_h = r_.floor_height, ceiling_h = r_.ceiling_height;
  std::vector<bool> candidate(n_, false);
  for (std::size_t i = 0; i < n_; ++i) {
    const Geometry& g = geo_[i];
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
  return candidate;
}

// 4. a candidate standing in front of a larger, taller parallel one is furniture
void
Rules::dropFurnitureInFront(std::vector<bool>& wall) const
{
  const std::vector<bool> candidate = wall;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!candidate[i])
      continue;
    for (std::size_t j = 0; j < n_; ++j) {
      if (j == i || !candidate[j] || geo_[j].area <= geo_[i].area)
        continue;
      const Relation r = relate(geo_[j], geo_[i]);
      if (r.angle_deg <= P.parallel_max_angle && r.offset > P.wall_coplanar_distance &&
          r.offset <= P.cupboard_max_wall_distance && r.gap <= P.wall_line_gap &&
          geo_[j].hi - geo_[i].hi >= P.cupboard_min_top_gap) {
        wall[i] = false;
        break;
      }
    }
  }
}

// 5. doors: door-sized planes by a wider wall that is not door-sized itself
void
Rules::doors(std::vector<bool>& wall)
{
  const std::optional<float> floor_h = r_.floor_height;
  std::vector<bool> door_shaped(n_, false);
  for (std::size_t i = 0; i < n_; ++i) {
    const Geometry& g = geo_[i];
    door_shaped[i] = unlabelled(i) && g.vertical && g.width() >= P.door_min_width && g.width() <= P.door_max_width &&
                     g.extent() >= P.door_min_height && g.extent() <= P.door_max_height &&
                     (!floor_h || g.lo - *floor_h <= P.door_floor_gap);
  }
  std::vector<int> door_host(n_, -1);
  for (std::size_t i = 0; i < n_; ++i) {
    if (!door_shaped[i])
      continue;
    float best = std::numeric_limits<float>::max();
    for (std::size_t j = 0; j < n_; ++j) {
      if (j == i || !wall[j] || door_shaped[j] || geo_[j].width() <= geo_[i].width())
        continue;
      const Relation r = relate(geo_[j], geo_[i]);
      if (r.angle_deg <= P.parallel_max_angle && r.offset >= -P.door_max_recess && r.offset <= P.door_max_protrusion &&
          r.gap <= P.wall_line_gap && std::abs(r.offset) < best) {
        best = std::abs(r.offset);
        door_host[i] = static_cast<int>(j);
      }
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (door_host[i] < 0)
      continue;
    const Geometry& g = geo_[i];
    const Relation r = relate(geo_[door_host[i]], g);
    set(i, PlaneClass::door,
        confidence({tiltMarginV(g), ramp(r.angle_deg, P.parallel_max_angle, 0.0f),
                    rangeMargin(g.width(), P.door_min_width, P.door_max_width),
                    rangeMargin(g.extent(), P.door_min_height, P.door_max_height)}),
        door_host[i]);
    wall[i] = false;
  }
}

// The remaining candidates are walls.
void
Rules::walls(const std::vector<bool>& wall)
{
  const std::optional<float> floor_h = r_.floor_height, ceiling_h = r_.ceiling_height;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!wall[i])
      continue;
    const Geometry& g = geo_[i];
    const float floor_m = floor_h ? ramp(g.lo - *floor_h, P.wall_floor_gap, 0.0f)
                                  : ramp(g.extent(), P.wall_min_height, 1.3f * P.wall_min_height);
    const float ceiling_m = ceiling_h ? ramp(*ceiling_h - g.hi, P.wall_ceiling_gap, 0.0f)
                                      : ramp(g.extent(), P.wall_min_height, 1.3f * P.wall_min_height);
    set(i, PlaneClass::wall,
        confidence({tiltMarginV(g), ramp(g.area, P.wall_min_area, 3.0f * P.wall_min_area), floor_m, ceiling_m}));
    walls_.push_back(i);
  }
}

/** The wall plane i relates to best by `accept` (smallest |offset|), -1 if none. */
template<typename Accept>
int
Rules::findWall(std::size_t i, Accept accept) const
{
  int host = -1;
  float best = std::numeric_limits<float>::max();
  for (std::size_t j : walls_) {
    const Relation r = relate(geo_[j], geo_[i]);
    if (j != i && r.gap <= P.wall_line_gap && accept(j, r) && std::abs(r.offset) < best) {
      best = std::abs(r.offset);
      host = static_cast<int>(j);
    }
  }
  return host;
}

// 6. windows: recessed behind a wall, not reaching the floor
void
Rules::windows()
{
  for (std::size_t i = 0; i < n_; ++i) {
    const Geometry& g = geo_[i];
    if (!unlabelled(i) || !g.vertical || g.width() < P.window_min_width || g.width() > P.window_max_width ||
        g.extent() < P.window_min_height || g.extent() > P.window_max_height)
      continue;
    const int host = findWall(i, [&](std::size_t j, const Relation& r) {
      const float bottom = r_.floor_height ? *r_.floor_height : geo_[j].lo;
      return r.angle_deg <= P.parallel_max_angle && r.offset <= -P.window_min_depth &&
             r.offset >= -P.window_max_depth && g.lo - bottom >= P.window_min_sill;
    });
    if (host >= 0) {
      const Relation r = relate(geo_[host], g);
      set(i, PlaneClass::window,
          confidence({tiltMarginV(g), ramp(r.angle_deg, P.parallel_max_angle, 0.0f),
                      rangeMargin(-r.offset, P.window_min_depth, P.window_max_depth)}),
          host);
    }
  }
}

// 7. wall pieces: coplanar with a wall, reaching its bottom or top, or above furniture height
void
Rules::wallPieces()
{
  for (std::size_t i = 0; i < n_; ++i) {
    const Geometry& g = geo_[i];
    if (!unlabelled(i) || !g.vertical || g.area < P.wall_piece_min_area)
      continue;
    const int host = findWall(i, [&](std::size_t j, const Relation& r) {
      const float bottom = r_.floor_height ? *r_.floor_height : geo_[j].lo;
      const float top = r_.ceiling_height ? *r_.ceiling_height : geo_[j].hi;
      return r.angle_deg <= P.parallel_max_angle && std::abs(r.offset) <= P.wall_coplanar_distance &&
             (g.lo - bottom <= P.wall_floor_gap || top - g.hi <= P.wall_ceiling_gap ||
              g.hi - bottom >= P.wall_partial_min_height);
    });
    if (host >= 0) {
      const Relation r = relate(geo_[host], g);
      set(i, PlaneClass::wall,
          confidence({tiltMarginV(g), ramp(std::abs(r.offset), P.wall_coplanar_distance, 0.0f)}, 0.75f), host);
    }
  }
}

// 8. cupboards: standing on the floor in front of a wall, not reaching the ceiling
void
Rules::cupboards()
{
  if (!r_.floor_height)
    return;
  const float floor_h = *r_.floor_height;
  for (std::size_t i = 0; i < n_; ++i) {
    const Geometry& g = geo_[i];
    if (!unlabelled(i) || !g.vertical || g.width() < P.cupboard_min_width || g.extent() < P.cupboard_min_height ||
        g.lo - floor_h > P.cupboard_floor_gap)
      continue;
    const int host = findWall(i, [&](std::size_t j, const Relation& r) {
      const float top = r_.ceiling_height ? *r_.ceiling_height : geo_[j].hi;
      return r.offset > 0.0f && r.offset <= P.cupboard_max_wall_distance && top - g.hi >= P.cupboard_min_top_gap;
    });
    if (host >= 0) {
      const float top = r_.ceiling_height ? *r_.ceiling_height : geo_[host].hi;
      set(i, PlaneClass::cupboard,
          confidence({tiltMarginV(g), ramp(g.lo - floor_h, P.cupboard_floor_gap, 0.0f),
                      ramp(top - g.hi, P.cupboard_min_top_gap, 2.0f * P.cupboard_min_top_gap)}),
          host);
    }
  }
}

// 8b. free-standing furniture faces: on the floor, taller than desks, well below the ceiling, not wider than a
//     cupboard (the sides of cupboards, cabinets across a corridor)
void
Rules::freeStandingFaces()
{
  if (!r_.floor_height)
    return;
  const float floor_h = *r_.floor_height;
  const std::optional<float> ceiling_h = r_.ceiling_height;
  for (std::size_t i = 0; i < n_; ++i) {
    const Geometry& g = geo_[i];
    if (!unlabelled(i) || !g.vertical || g.extent() < P.cupboard_free_min_height ||
        g.width() > P.cupboard_free_max_width || g.lo - floor_h > P.cupboard_floor_gap ||
        (ceiling_h && *ceiling_h - g.hi < P.cupboard_min_top_gap))
      continue;
    const int behind = findWall(i, [&](std::size_t, const Relation& r) {
      return r.angle_deg <= P.parallel_max_angle && r.offset < -P.wall_coplanar_distance;
    });
    if (behind >= 0)
      continue; // set into or behind a wall (a recess, an opening): not furniture
    set(i, PlaneClass::cupboard, confidence({tiltMarginV(g), ramp(g.lo - floor_h, P.cupboard_floor_gap, 0.0f)}, 0.75f));
  }
}

// 9. tables
void
Rules::tables()
{
  if (!r_.floor_height)
    return;
  for (std::size_t i = 0; i < n_; ++i) {
    const Geometry& g = geo_[i];
    const float above = g.height - *r_.floor_height;
    if (unlabelled(i) && g.horizontal && above >= P.table_min_height && above <= P.table_max_height &&
        g.area >= P.table_min_area && g.area <= P.table_max_area && g.side_min >= P.table_min_side &&
        g.side_max <= P.table_max_side)
      set(i, PlaneClass::table,
          confidence({tiltMarginH(g), rangeMargin(above, P.table_min_height, P.table_max_height),
                      rangeMargin(g.area, P.table_min_area, P.table_max_area)}));
  }
}

// 10. the rest
void
Rules::rest()
{
  for (std::size_t i = 0; i < n_; ++i)
    if (r_.label[i] == PlaneClass::unknown)
      set(i, PlaneClass::other, geo_[i].valid && !geo_[i].horizontal && !geo_[i].vertical ? 1.0f : 0.5f);
}

} // namespace

RuleResult
applyRules(const std::vector<Plane>& planes, const Eigen::Vector3f& up, const Eigen::Vector3f& sensor_origin,
           const PlaneClassifier::Params& params, bool patches_below_floor)
{
  return Rules(planes, up, sensor_origin, params, patches_below_floor).run();
}

} // namespace roomscan::classifier
