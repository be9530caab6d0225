// SPDX-License-Identifier: BSD-3-Clause
// PlaneClassifier::estimateUpFromRoom: up as the direction under which the planes read best as a room.
#include <roomscan/segmentation/plane_classifier.h>

#include "geometry.h"
#include "rules.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace roomscan {

namespace {

/** 1 inside [lo, hi], falling linearly to `floor_value` at `width` outside it. */
float
plausibility(float x, float lo, float hi, float width, float floor_value)
{
  const float outside = std::max({0.0f, lo - x, x - hi});
  return std::max(floor_value, 1.0f - (1.0f - floor_value) * outside / width);
}

/** How well the planes read as a room with one up direction. */
struct RoomReading
{
  float symmetric = 0.0f;  // area named floor, ceiling or wall: the same upside down [m^2]
  float asymmetric = 0.0f; // area named door, window, table or cupboard: these need the floor below [m^2]
  float plausible = 1.0f;  // of the sensor's height above the floor and of the room's height, in (0, 1]

  float prior = 1.0f;  // of the frame: up_frame_prior for a reading close to the cloud's +z, else 1
  bool near_z = false; // within up_frame_prior_angle of the cloud's +z

  float score() const { return (symmetric + asymmetric) * plausible * prior; }
};

/** The rules applied with up: the area of the planes they name a room primitive, and how plausible the sensor's
  * height above the floor and the room's height are (no floor in view: possible, but less likely than one).
  */
RoomReading
readRoom(const std::vector<Plane>& planes, const Eigen::Vector3f& up, const Eigen::Vector3f& sensor,
         const PlaneClassifier::Params& P)
{
  const classifier::RuleResult r = classifier::applyRules(planes, up, sensor, P, false);
  RoomReading reading;
  reading.plausible = P.up_no_floor_factor; // no floor in view: possible (a sensor mounted high), less likely
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const PlaneClass c = r.label[i];
    if (c == PlaneClass::floor || c == PlaneClass::ceiling || c == PlaneClass::wall)
      reading.symmetric += planes[i].area();
    else if (c != PlaneClass::other && c != PlaneClass::unknown)
      reading.asymmetric += planes[i].area();
  }
  if (r.floor_height)
    reading.plausible =
      plausibility(up.dot(sensor) - *r.floor_height, P.up_sensor_min_height, P.up_sensor_max_height, 1.0f, 0.25f);
  if (r.floor_height && r.ceiling_height)
    reading.plausible *=
      plausibility(*r.ceiling_height - *r.floor_height, P.min_room_height, P.up_room_max_height, 4.0f, 0.5f);
  return reading;
}

std::string
degrees(float cos_angle)
{
  char text[32];
  std::snprintf(text, sizeof text, "%.0f", std::acos(std::clamp(cos_angle, -1.0f, 1.0f)) * classifier::kRadToDeg);
  return text;
}

} // namespace

PlaneClassifier::UpEstimate
PlaneClassifier::estimateUpFromRoom(const std::vector<Plane>& planes) const
{
  constexpr std::size_t kMaxFamilies = 4; // a room has three axes; a fourth family covers one tilted face
  constexpr float kMinSignArea = 0.5f;    // furniture area that counts as no evidence either way [m^2]
  constexpr float kSignRatio = 2.0f;      // one sign must read twice as well as the other
  UpEstimate est;
  const std::vector<classifier::Family> families =
    classifier::normalFamilies(planes, params_.up_min_area, params_.parallel_max_angle);
  if (families.empty()) {
    est.reason = "no plane of at least " + std::to_string(params_.up_min_area) + " m^2 to tell up from";
    return est;
  }
  struct Reading
  {
    Eigen::Vector3f up;
    std::size_t family;
    RoomReading room;
  };
  std::vector<Reading> readings;
  for (std::size_t f = 0; f < std::min(kMaxFamilies, families.size()); ++f)
    for (float sign : {1.0f, -1.0f}) {
      const Eigen::Vector3f up = sign * families[f].sum.normalized();
      readings.push_back({up, f, readRoom(planes, up, sensor_origin_, params_)});
      if (tilt_axis_.norm() > 0.0f &&
          std::abs(up.dot(tilt_axis_.normalized())) > std::sin(params_.up_tilt_axis_angle * classifier::kDegToRad))
        readings.back().room.plausible *= params_.up_tilt_axis_factor;
      // Most clouds are stored z up (ROS REP 103, PCL, laser scanners): a reading close to +z starts ahead.
      readings.back().room.near_z = up.z() >= std::cos(params_.up_frame_prior_angle * classifier::kDegToRad);
      if (readings.back().room.near_z)
        readings.back().room.prior = params_.up_frame_prior;
    }
  std::stable_sort(readings.begin(), readings.end(),
                   [](const Reading& a, const Reading& b) { return a.room.score() > b.room.score(); });
  const Reading& best = readings[0];
  const Reading& flipped =
    *std::find_if(readings.begin() + 1, readings.end(), [&](const Reading& r) { return r.family == best.family; });
  float other_axis = 0.0f, frame_axis = 0.0f; // best readings of another axis, and of one close to the frame's +z
  for (const Reading& r : readings)
    if (r.family != best.family)
      other_axis = std::max(other_axis, r.room.score());
  for (const Reading& r : readings)
    if (r.family != best.family && r.room.near_z)
      frame_axis = std::max(frame_axis, r.room.score());
  // The axis by the whole reading; the sign by what reads differently upside down: the furniture, doors and
  // windows, and how plausible the sensor's height is.
  // A cloud stored with +z near up is far more often right side up than upside down: turning it over takes
  // the veto's times the evidence, as turning it onto another axis does. A tilt axis is evidence of the mounting
  // besides the planes; without one the stored frame counts for more.
  const float veto = tilt_axis_.norm() > 0.0f ? params_.up_frame_veto : params_.up_frame_veto_no_axis;
  const float needed = 1.0f + params_.up_min_margin;
  const float sign_best =
    (best.room.asymmetric + kMinSignArea) * best.room.plausible * (best.room.near_z ? veto : 1.0f);
  const float sign_flipped =
    (flipped.room.asymmetric + kMinSignArea) * flipped.room.plausible * (flipped.room.near_z ? veto : 1.0f);
  est.up = sign_best >= sign_flipped ? best.up : flipped.up;
  est.score = best.room.score();
  // Turning a cloud away from the +z it is stored in takes stronger evidence: walls on both sides of a corridor read
  // as floor and ceiling about as well as the real ones, above all when the floor is out of view.
  est.axis_known = est.score > 0.0f && est.score >= needed * other_axis && est.score >= veto * frame_axis;
  est.sign_known =
    est.axis_known && std::max(sign_best, sign_flipped) >= kSignRatio * std::min(sign_best, sign_flipped);
  est.confidence = est.score > 0.0f
                     ? std::min(1.0f - other_axis / est.score,
                                1.0f - std::min(sign_best, sign_flipped) / std::max(sign_best, sign_flipped))
                     : 0.0f;
  if (est.score <= 0.0f)
    est.reason = "no reading of the planes as a room explains any plane";
  else if (!est.axis_known) {
    const Reading& rival =
      *std::find_if(readings.begin() + 1, readings.end(), [&](const Reading& r) { return r.family != best.family; });
    est.reason = "two axes " + degrees(std::abs(best.up.dot(rival.up))) + " deg apart read as a room about as well (" +
                 std::to_string(est.score) + " vs " + std::to_string(rival.room.score()) + " m^2)";
  } else if (!est.sign_known)
    est.reason = "the room reads about as well upside down: no furniture, door or window tells the floor from the "
                 "ceiling (" +
                 std::to_string(best.room.asymmetric) + " vs " + std::to_string(flipped.room.asymmetric) + " m^2)";
  return est;
}

} // namespace roomscan
