// SPDX-License-Identifier: BSD-3-Clause
// The plane model every roomscan stage produces or consumes.
#pragma once

#include <pcl/ModelCoefficients.h>
#include <pcl/types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace roomscan {

/** \brief Semantic class of a plane (a room primitive). */
enum class PlaneClass
{
  unknown, ///< not classified (yet)
  floor,
  ceiling,
  wall,
  door,
  table,    ///< horizontal furniture top
  cupboard, ///< vertical furniture face
  window,   ///< recessed vertical frame in a wall
  other
};

/** \brief Lower-case name of a class ("" for unknown). */
std::string toString(PlaneClass c);

/** \brief Class of a name as written by toString(); "" and "unknown" give unknown.
  * \throws std::invalid_argument for any other name.
  */
PlaneClass planeClassFromString(const std::string& name);

/** \brief A plane extracted from a cloud: the infinite plane <normal, x> = d plus its support.
  *
  * The in-plane frame is (centroid; u, v): u is the direction of largest spread of the inliers,
  * v = normal x u. Rectangles and outlines are given in this frame and in 3D.
  */
struct Plane
{
  int id = -1;                                           ///< index in the extraction result
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();     ///< unit normal, oriented towards the sensor
  float d = 0.0f;                                        ///< offset [m]: points x on the plane have <normal, x> = d
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();    ///< mean of the inliers [m]
  Eigen::Vector3f eigenvalues = Eigen::Vector3f::Zero(); ///< of the inliers' covariance, ascending [m^2]
  Eigen::Vector3f u = Eigen::Vector3f::UnitX();          ///< in-plane major axis (unit)
  Eigen::Vector3f v = Eigen::Vector3f::UnitY();          ///< in-plane minor axis (unit), normal x u
  pcl::Indices inliers;                                  ///< indices of the supporting points in the input cloud
  std::vector<Eigen::Vector3i> support_cells;            ///< grid keys of the supporting cells
  float rms = 0.0f;                                      ///< rms point-to-plane residual of the inliers [m]
  Eigen::Vector2f rect_min = Eigen::Vector2f::Zero();    ///< in-plane bounding rectangle, (u, v) from centroid [m]
  Eigen::Vector2f rect_max = Eigen::Vector2f::Zero();    ///< in-plane bounding rectangle, (u, v) from centroid [m]
  Eigen::Vector3f box_min = Eigen::Vector3f::Zero();     ///< axis-aligned 3D bounding box of the inliers [m]
  Eigen::Vector3f box_max = Eigen::Vector3f::Zero();     ///< axis-aligned 3D bounding box of the inliers [m]
  std::vector<Eigen::Vector3f> outline;                  ///< closed outline polygon on the plane (3D, no repeat)
  PlaneClass label = PlaneClass::unknown;                ///< semantic class
  float label_confidence = 0.0f;                         ///< in [0, 1]

  /** \brief Signed distance of p [m], positive on the side the normal points to. */
  float signedDistance(const Eigen::Vector3f& p) const { return normal.dot(p) - d; }

  /** \brief Unsigned distance of p to the infinite plane [m]. */
  float distance(const Eigen::Vector3f& p) const;

  /** \brief Orthogonal projection of p onto the plane. */
  Eigen::Vector3f project(const Eigen::Vector3f& p) const;

  /** \brief In-plane coordinates (along u, v, from the centroid) of p's projection. */
  Eigen::Vector2f toPlane(const Eigen::Vector3f& p) const;

  /** \brief 3D point of in-plane coordinates (a, b). */
  Eigen::Vector3f fromPlane(const Eigen::Vector2f& ab) const;

  /** \brief Corners of the in-plane bounding rectangle, counter-clockwise seen from the normal side. */
  std::array<Eigen::Vector3f, 4> rectangleCorners() const;

  /** \brief Area of the in-plane bounding rectangle [m^2]. */
  float rectangleArea() const;

  /** \brief Area of the outline polygon if it has at least 3 vertices, else of the rectangle [m^2]. */
  float area() const;

  /** \brief Sets u, v from an in-plane direction (projected onto the plane and normalised). */
  void setInPlaneAxes(const Eigen::Vector3f& major);

  /** \brief Flips the plane (normal, d, v) so that the normal points towards viewpoint. */
  void orientTowards(const Eigen::Vector3f& viewpoint);

  /** \brief PCL's form a x + b y + c z + d' = 0, i.e. (n, -d). */
  pcl::ModelCoefficients toCoefficients() const;
};

/** \brief Angle between the planes' normals, ignoring orientation, in [0, pi/2] [rad]. */
float angleBetween(const Plane& a, const Plane& b);

/** \brief A line point + t direction. */
struct Line3
{
  Eigen::Vector3f point;     ///< point of the line closest to the origin
  Eigen::Vector3f direction; ///< unit direction
};

/** \brief Intersection line of two planes (a wall corner), none when they are parallel within
  * min_angle [rad].
  */
std::optional<Line3> intersect(const Plane& a, const Plane& b, float min_angle = 1e-3f);

/** \brief Area of a planar polygon given in 3D (vertices in order, not repeated) [m^2]. */
float polygonArea(const std::vector<Eigen::Vector3f>& polygon);

} // namespace roomscan
