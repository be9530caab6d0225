// SPDX-License-Identifier: BSD-3-Clause
// What PlaneClassifier's rules need of a plane in the frame of one up direction, and the margins they score with.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <Eigen/Core>

#include <initializer_list>
#include <vector>

namespace roomscan::classifier {

constexpr float kDegToRad = 0.017453292519943295f;
constexpr float kRadToDeg = 57.29577951308232f;

/** \brief Linear 0 at `zero`, 1 at `one`, clamped (either direction). */
float ramp(float x, float zero, float one);

/** \brief How far inside [lo, hi] x is: 0 at a bound, 1 a quarter of the range inside. */
float rangeMargin(float x, float lo, float hi);

/** \brief 0.5 + 0.5 * the mean margin, at most cap. */
float confidence(std::initializer_list<float> margins, float cap = 1.0f);

/** \brief Corners of p's in-plane rectangle (of its 3D box when the rectangle is empty; its centroid when both are). */
std::vector<Eigen::Vector3f> planeCorners(const Plane& p);

/** \brief Unit horizontal direction in a plane of normal n: up x n (fallback made horizontal when n is along up). */
Eigen::Vector3f horizontalAxis(const Eigen::Vector3f& up, const Eigen::Vector3f& n, const Eigen::Vector3f& fallback);

/** \brief One plane as the rules see it, for one up direction. */
struct Geometry
{
  bool valid = false;
  bool horizontal = false;
  bool vertical = false;
  float tilt_deg = 90.0f; ///< angle between normal and up
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  float height = 0.0f; ///< <up, centroid>
  float lo = 0.0f;     ///< height range of the corners
  float hi = 0.0f;
  Eigen::Vector3f along = Eigen::Vector3f::UnitX(); ///< horizontal in-plane axis
  float a0 = 0.0f;                                  ///< extent along `along`
  float a1 = 0.0f;
  float area = 0.0f;
  float side_min = 0.0f; ///< in-plane extents along u and v
  float side_max = 0.0f;
  std::vector<Eigen::Vector3f> corners;

  float width() const { return a1 - a0; }
  float extent() const { return hi - lo; }
};

/** \brief The geometry of p for up (invalid when p has non-finite geometry). */
Geometry measure(const Plane& p, const Eigen::Vector3f& up, const PlaneClassifier::Params& params);

/** \brief Planes of similar normal direction (sign ignored). */
struct Family
{
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();    ///< area-weighted normals, signs aligned with first
  Eigen::Vector3f first = Eigen::Vector3f::UnitZ(); ///< normal of its largest plane
  float area = 0.0f;                                ///< total [m^2]
  float largest = 0.0f;                             ///< area of its largest plane [m^2]
};

/** \brief The planes of at least min_area with a finite normal grouped by direction: a plane joins the first family
  * whose mean direction is within max_angle_deg of its normal (largest planes first); largest family first.
  */
std::vector<Family> normalFamilies(const std::vector<Plane>& planes, float min_area, float max_angle_deg);

/** \brief How a plane lies relative to a (wall) plane. */
struct Relation
{
  float angle_deg = 90.0f; ///< between the normals, sign ignored
  float offset = 0.0f;     ///< signed distance of the plane's centroid from the wall plane (+ = in front)
  float gap = 0.0f;        ///< horizontal gap between the two along the wall (0 when they overlap)
};

Relation relate(const Geometry& wall, const Geometry& g);

} // namespace roomscan::classifier
