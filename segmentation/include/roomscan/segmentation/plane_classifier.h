// SPDX-License-Identifier: BSD-3-Clause
// PlaneClassifier: labels extracted planes as room primitives (floor, ceiling, wall, door, ...).
#pragma once

#include <roomscan/plane.h>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace roomscan {

/** \brief Labels planes as floor, ceiling, wall, door, table, cupboard, window or other by geometric rules.
  *
  * Heights are measured along the up direction: h(x) = <up, x>. The height range of a plane is that of
  * its in-plane rectangle's corners (of its 3D box's corners when the rectangle is empty); the width of
  * a vertical plane is the extent of those corners along its horizontal in-plane axis up x normal.
  * "In front of" a wall means on the side its normal points to (normals face the sensor), "behind" the
  * other side; "within the wall line" means the plane's horizontal interval along the wall overlaps the
  * wall's, or misses it by at most Params::wall_line_gap.
  *
  * The rules, applied in this order (a plane gets the first class whose rule it meets):
  * 1. floor: the lowest horizontal plane of at least floor_min_area below the sensor that is no patch below the
  *    floor (less than floor_min_share of a horizontal plane at most floor_patch_max_depth above it); every other
  *    horizontal plane within floor_height_tolerance of its height is floor too (the floor seen in pieces).
  * 2. ceiling: the highest horizontal plane of at least ceiling_min_area above the sensor, if it is at
  *    least min_room_height above the floor (when there is one); its pieces likewise.
  * 3. wall candidates: vertical planes of at least wall_min_area and wall_min_width that reach from
  *    within wall_floor_gap of the floor to within wall_ceiling_gap of the ceiling. When the floor or the
  *    ceiling is not in view, the missing end is replaced by a height extent of at least wall_min_height
  *    (with neither in view the extent alone decides).
  * 4. cupboard-like candidates are no walls: a candidate parallel to a larger candidate, standing in front
  *    of it by more than wall_coplanar_distance and at most cupboard_max_wall_distance, within its line,
  *    and whose top is at least cupboard_min_top_gap lower.
  * 5. door: a vertical plane (candidate or not) of door size (door_min/max_width, door_min/max_height),
  *    whose bottom is within door_floor_gap of the floor (when in view), parallel to a wall candidate
  *    that is wider than itself and not door-sized, at most door_max_recess behind and
  *    door_max_protrusion in front of it, and within its line (so a door set into the wall, a recessed
  *    door leaf, and a door standing coplanar between two wall segments all qualify). The remaining
  *    candidates are walls (a door-sized candidate without such a wall stays a wall).
  * 6. window: a vertical plane parallel to a wall, window_min_depth to window_max_depth behind it, within
  *    its line, of window size, with its bottom at least window_min_sill above the floor (above the
  *    wall's bottom when no floor is in view).
  * 7. wall pieces: vertical planes of at least wall_piece_min_area coplanar with a wall (parallel, within
  *    wall_coplanar_distance), within its line, reaching within wall_floor_gap of the floor or within
  *    wall_ceiling_gap of the ceiling (of the wall's bottom or top when those are not in view).
  * 8. cupboard: a vertical plane of at least cupboard_min_width and cupboard_min_height, bottom within
  *    cupboard_floor_gap of the floor, top at least cupboard_min_top_gap below the ceiling (below the top
  *    of the wall it stands in front of when no ceiling is in view), its centroid in front of a wall by at
  *    most cupboard_max_wall_distance and within its line. Needs a floor in view.
  * 9. table: a horizontal plane table_min_height to table_max_height above the floor, of
  *    table_min_area to table_max_area, both rectangle sides at least table_min_side and at most
  *    table_max_side. Needs a floor in view.
  * 10. other: everything else (tilted planes, planes with non-finite geometry, ...).
  *
  * Horizontal: the normal within horizontal_max_tilt of up. Vertical: the normal within
  * vertical_max_tilt of the horizontal plane. Parallel: normals within parallel_max_angle (sign ignored).
  *
  * Confidence (Plane::label_confidence) is a heuristic in [0.5, 1]: 0.5 + 0.5 times the mean of the
  * rule's margins, each margin ramping from 0 at its threshold to 1 well inside it (e.g. tilt 0, area
  * three times the minimum, gap 0). Floor and ceiling pieces and wall pieces are capped at 0.75; other is
  * 1 for planes neither horizontal nor vertical, 0.5 otherwise.
  *
  * Up: +z by default; setUp() overrides it; setEstimateUp(true) estimates it from the dominant mutually
  * orthogonal planes (estimateUp()) and falls back to the set up when the planes show no such structure.
  */
class PlaneClassifier
{
public:
  /** \brief Every threshold of the rules. Angles in degrees, lengths in metres, areas in square metres. */
  struct Params
  {
    // orientation
    float horizontal_max_tilt = 15.0f; ///< max angle between a horizontal plane's normal and up, (0, 45) [deg]
    float vertical_max_tilt = 15.0f;  ///< max angle between a vertical plane's normal and the horizontal, (0, 45) [deg]
    float parallel_max_angle = 10.0f; ///< max angle between the normals of "parallel" planes, (0, 45) [deg]

    // floor and ceiling
    float floor_min_area = 1.0f;          ///< min area of the plane that defines the floor [m^2]
    float floor_min_share = 0.2f;         ///< a horizontal plane smaller than this share of one at most ...
    float floor_patch_max_depth = 0.5f;   ///< ... this far above it is a patch below the floor, [0, 1] / [m]
    float ceiling_min_area = 1.0f;        ///< min area of the plane that defines the ceiling [m^2]
    float floor_height_tolerance = 0.08f; ///< planes this close to floor (ceiling) height are floor (ceiling) [m]
    float min_room_height = 1.8f;         ///< min height of the ceiling above the floor [m]

    // walls
    float wall_min_area = 1.0f;           ///< min area of a wall [m^2]
    float wall_min_width = 0.3f;          ///< min horizontal extent of a wall [m]
    float wall_floor_gap = 0.3f;          ///< max height of a wall's bottom above the floor [m]
    float wall_ceiling_gap = 0.3f;        ///< max depth of a wall's top below the ceiling [m]
    float wall_min_height = 1.8f;         ///< min height extent of a wall when floor or ceiling is not in view [m]
    float wall_partial_min_height = 2.1f; ///< a vertical plane this tall is a wall even when it does not reach
                                          ///< the floor or the ceiling in view (taller than furniture) [m]
    float wall_large_area = 4.0f;         ///< a vertical plane this large ... [m^2]
    float wall_large_width = 1.5f;        ///< ... this wide ... [m]
    float wall_large_min_height = 1.0f;   ///< ... and this tall is a wall even when seen only in part [m]
    float wall_coplanar_distance = 0.1f;  ///< max distance of a wall piece's centroid from its wall's plane [m]
    float wall_piece_min_area = 0.2f;     ///< min area of a wall piece [m^2]
    float wall_line_gap = 0.5f;           ///< max horizontal gap between a plane and the wall it belongs to [m]

    // doors
    float door_min_width = 0.7f;       ///< [m]
    float door_max_width = 1.2f;       ///< [m]
    float door_min_height = 1.8f;      ///< height extent [m]
    float door_max_height = 2.3f;      ///< height extent [m]
    float door_floor_gap = 0.15f;      ///< max height of a door's bottom above the floor [m]
    float door_max_recess = 0.3f;      ///< max distance of a door behind its wall's plane [m]
    float door_max_protrusion = 0.05f; ///< max distance of a door in front of its wall's plane [m]

    // windows
    float window_min_depth = 0.05f; ///< min distance of a window behind its wall's plane [m]
    float window_max_depth = 0.5f;  ///< max distance of a window behind its wall's plane [m]
    float window_min_width = 0.3f;  ///< [m]
    float window_max_width = 3.0f;  ///< [m]
    float window_min_height = 0.3f; ///< height extent [m]
    float window_max_height = 2.5f; ///< height extent [m]
    float window_min_sill = 0.3f;   ///< min height of a window's bottom above the floor [m]

    // cupboards (vertical furniture faces)
    float cupboard_min_width = 0.3f;         ///< [m]
    float cupboard_min_height = 0.3f;        ///< height extent [m]
    float cupboard_floor_gap = 0.3f;         ///< max height of a cupboard's bottom above the floor (the foot of a
                                             ///< cupboard is often hidden behind a desk or chair) [m]
    float cupboard_min_top_gap = 0.3f;       ///< min depth of a cupboard's top below the ceiling (or wall top) [m]
    float cupboard_max_wall_distance = 1.0f; ///< max distance of a cupboard's centroid in front of a wall [m]
    float cupboard_free_min_height = 1.2f;   ///< a face on the floor this tall (and not a wall) is a cupboard
                                             ///< even with no wall behind it (sides, free-standing) [m]
    float cupboard_free_max_width = 2.5f;    ///< ... when it is at most this wide [m]

    // tables (horizontal furniture tops)
    float table_min_height = 0.4f; ///< min height above the floor [m]
    float table_max_height = 1.1f; ///< max height above the floor [m]
    float table_min_area = 0.15f;  ///< [m^2]
    float table_max_area = 6.0f;   ///< [m^2]
    float table_min_side = 0.3f;   ///< min side of the in-plane rectangle [m]
    float table_max_side = 3.5f;   ///< max side of the in-plane rectangle [m]

    // up estimation
    float up_min_area = 0.5f;              ///< planes smaller than this are ignored by estimateUp() [m^2]
    float up_orthogonal_tolerance = 10.0f; ///< max deviation from 90 deg of "orthogonal" normals, (0, 45) [deg]
    float up_sensor_min_height = 0.2f;     ///< estimateUpFromRoom(): plausible sensor heights above the floor ... [m]
    float up_sensor_max_height = 2.5f;     ///< ... (robots, tripods, people carry sensors at 0.3-2 m) [m]
    float up_room_max_height = 8.0f;       ///< a ceiling higher above the floor is implausible (halls excepted) [m]
    float up_min_margin = 0.1f;            ///< the best reading must beat the others by this fraction, (0, 1)
    float up_no_floor_factor = 0.5f;       ///< weight of a reading that finds no floor below the sensor, (0, 1]
    float up_frame_prior = 1.0f;           ///< weight of a reading within up_frame_prior_angle of the cloud's +z
                                           ///< (the usual convention of stored clouds), >= 1 (1: none)
    float up_frame_prior_angle = 20.0f;    ///< [deg], (0, 90)
    float up_frame_veto = 2.0f;            ///< a reading of another axis must beat the one close to +z this much
                                           ///< to be taken, >= 1
    float up_frame_veto_no_axis = 4.0f;    ///< ... when no tilt axis is set (an unorganized cloud: nothing but the
                                           ///< planes speaks against the stored frame), >= 1
    float up_tilt_axis_angle = 30.0f;      ///< with setTiltAxis(): an up further than this from perpendicular to
                                           ///< the tilt axis is implausible, (0, 90) [deg]
    float up_tilt_axis_factor = 0.25f;     ///< ... and its reading weighs this much, (0, 1]

    /** \brief \throws std::invalid_argument naming the field, its value and the valid range. */
    void validate() const;
  };

  /** \brief Where the up direction of a classify() call came from. */
  enum class UpSource
  {
    given,      ///< setUp() (or the default +z)
    orthogonal, ///< estimateUp(): the dominant orthogonal planes (setEstimateUp(true))
    planes,     ///< estimateUpFromRoom(): the room read best with it (setAutoUp(true))
    none        ///< setAutoUp(true) and the planes do not tell up: every plane is unknown
  };

  /** \brief The result of estimateUpFromRoom(). */
  struct UpEstimate
  {
    Eigen::Vector3f up = Eigen::Vector3f::UnitZ(); ///< unit; meaningful when axis_known
    bool axis_known = false; ///< the vertical axis is clear (walls can be told from floor and ceiling)
    bool sign_known = false; ///< which way along it is up is clear too (floor from ceiling)
    float confidence = 0.0f; ///< 1 - (score of the best other reading) / (score of the best), in [0, 1]
    float score = 0.0f;      ///< the best reading's score (area of planes it explains, weighted) [m^2]
    std::string reason;      ///< when not both known: why (for the warning and the JSON)
  };

  /** \brief What the classifier found besides the labels, for the last classify() call. */
  struct Info
  {
    Eigen::Vector3f up = Eigen::Vector3f::UnitZ(); ///< up direction used (unit)
    bool up_estimated = false;                     ///< up came from estimateUp() or estimateUpFromRoom()
    UpSource up_source = UpSource::given;
    UpEstimate up_estimate;              ///< with setAutoUp(true): the estimate
    std::optional<float> floor_height;   ///< <up, x> of the floor [m]
    std::optional<float> ceiling_height; ///< <up, x> of the ceiling [m]
    std::vector<int> host;               ///< per plane: index (in the classified vector) of the wall a door, window,
                                         ///< cupboard or wall piece belongs to, -1 otherwise
  };

  PlaneClassifier() = default;
  explicit PlaneClassifier(const Params& params) { setParams(params); }

  /** \brief \throws std::invalid_argument when params are invalid. */
  void setParams(const Params& params);
  const Params& getParams() const { return params_; }

  /** \brief Up direction (any length > 0; normalised). \throws std::invalid_argument for a zero or
    * non-finite vector.
    */
  void setUp(const Eigen::Vector3f& up);
  const Eigen::Vector3f& getUp() const { return up_; }

  /** \brief When true, classify() estimates up from the planes (estimateUp()), with getUp() as fallback
    * and to choose the sign.
    */
  void setEstimateUp(bool estimate) { estimate_up_ = estimate; }
  bool getEstimateUp() const { return estimate_up_; }

  /** \brief When true, classify() takes up from estimateUpFromRoom() (and overrides setEstimateUp()). When the
    * vertical axis is unclear every plane is unknown; when only its sign is, walls are labelled and every other
    * class is unknown (which side is the floor decides them).
    */
  void setAutoUp(bool automatic) { auto_up_ = automatic; }
  bool getAutoUp() const { return auto_up_; }

  /** \brief Sensor position in the planes' frame [m] (default origin): the floor lies below it, the
    * ceiling above it.
    */
  void setSensorOrigin(const Eigen::Vector3f& origin) { sensor_origin_ = origin; }
  const Eigen::Vector3f& getSensorOrigin() const { return sensor_origin_; }

  /** \brief The axis a nodding scanner tilted about (findScanAxis(); zero: not known, the default). A scanner
    * nods about a horizontal axis, so estimateUpFromRoom() weighs a reading of up that is not about perpendicular
    * to it by up_tilt_axis_factor: a pair of walls can no longer pass for floor and ceiling when the axis points
    * at them.
    */
  void setTiltAxis(const Eigen::Vector3f& axis) { tilt_axis_ = axis; }
  const Eigen::Vector3f& getTiltAxis() const { return tilt_axis_; }

  /** \brief Sets label and label_confidence of every plane. Empty input: nothing to do. */
  void classify(std::vector<Plane>& planes);

  /** \brief Details of the last classify() call. */
  const Info& getInfo() const { return info_; }

  /** \brief Up from the dominant mutually orthogonal planes: the planes of at least up_min_area are
    * grouped by normal direction (parallel_max_angle); the group of largest total area that has an
    * orthogonal partner group, its largest orthogonal partner and a third group orthogonal to both form
    * the room's axes; up is the axis of the group holding the single largest plane (the floor or ceiling
    * in a room), refined as the area-weighted mean normal of that group, signed to make an acute angle
    * with prior.
    * \return nothing when no two large planes are orthogonal.
    */
  std::optional<Eigen::Vector3f> estimateUp(const std::vector<Plane>& planes,
                                            const Eigen::Vector3f& prior = Eigen::Vector3f::UnitZ()) const;

  /** \brief Up as the direction under which the planes read best as a room. The candidates are both signs of
    * the normal directions of the largest plane families (planes of at least up_min_area grouped within
    * parallel_max_angle). Each candidate is scored by applying the rules with it: the area of the planes
    * labelled as a room primitive (floor, ceiling, wall, door, window, table, cupboard), times a plausibility
    * factor for the sensor's height above the floor (up_sensor_min/max_height) and the room's height
    * (min_room_height .. up_room_max_height). The furniture and door rules are what tell the sign: desks stand at
    * 0.4-1.1 m above the floor, cupboards and doors stand on it; turned upside down they explain nothing.
    * axis_known / sign_known: the best reading beats every reading of another axis (of the other sign) by the
    * factor 1 + up_min_margin.
    */
  UpEstimate estimateUpFromRoom(const std::vector<Plane>& planes) const;

private:
  Params params_;
  Eigen::Vector3f up_ = Eigen::Vector3f::UnitZ();
  bool auto_up_ = false;
  Eigen::Vector3f sensor_origin_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f tilt_axis_ = Eigen::Vector3f::Zero();
  bool estimate_up_ = false;
  Info info_;
};

/** \brief A 2D frame on the plane orthogonal to up (the floor plan): x axis = the first of the frame's
  * x, y axes projected onto that plane (y when x is within 30 deg of up), y axis = up x x axis. Floor
  * coordinates of a point p are (<p, x_axis>, <p, y_axis>).
  */
struct FloorPlanFrame
{
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f x_axis = Eigen::Vector3f::UnitX();
  Eigen::Vector3f y_axis = Eigen::Vector3f::UnitY();

  /** \brief The frame for an up direction (normalised). */
  static FloorPlanFrame fromUp(const Eigen::Vector3f& up);

  /** \brief Floor coordinates of p [m]. */
  Eigen::Vector2f toFloor(const Eigen::Vector3f& p) const { return {p.dot(x_axis), p.dot(y_axis)}; }
};

/** \brief A wall as a 2D line segment of the floor plan. */
struct FloorPlanLine
{
  Eigen::Vector2f start = Eigen::Vector2f::Zero();   ///< endpoint [m], floor coordinates
  Eigen::Vector2f end = Eigen::Vector2f::Zero();     ///< endpoint [m], floor coordinates
  Eigen::Vector2f normal = Eigen::Vector2f::UnitX(); ///< unit, the wall's normal projected (faces the sensor)
  float offset = 0.0f;                               ///< <normal, q> = offset for points q of the line [m]
};

/** \brief The floor-plan line of a (vertical) plane: its rectangle's extreme corners along its horizontal
  * axis, projected onto the floor plan; the normal is the plane's normal projected and normalised.
  */
FloorPlanLine floorPlanLine(const Plane& plane, const FloorPlanFrame& frame);

/** \brief Landmarks for a localization map: one entry per plane labelled as a room primitive (every
  * class but unknown and other, unless include_other), with id, class, confidence, the plane
  * (normal, d), its in-plane rectangle (rect_min, rect_max, 3D corners), area, height along up (horizontal
  * classes) and, for walls, "floor_line" (start, end, normal, offset in floor coordinates). The result is
  * an object: {"up", "floor_frame": {x_axis, y_axis}, "landmarks": [...]}.
  */
nlohmann::json landmarksToJson(const std::vector<Plane>& planes, const Eigen::Vector3f& up, bool include_other = false);

} // namespace roomscan
