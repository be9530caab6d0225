// SPDX-License-Identifier: BSD-3-Clause
// CuboidComposer: desks, cupboards and boxes composed of the rectangular planes that share their edges.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/cylinder_core.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <vector>

namespace roomscan {

/** \brief Parameters of CuboidComposer (the single source of its defaults). */
struct CuboidParams
{
  float perpendicular_tolerance_deg = 8.0f; ///< normals this close to 90 deg apart are perpendicular [deg]
  float edge_distance = 0.08f;              ///< the line two planes meet in must run within this of an edge of both [m]
  float min_edge_overlap = 0.5f;            ///< share of the shorter of the two edges the other must overlap, (0, 1]
  float max_face_area = 8.0f;               ///< planes larger than this are structure, never a face [m^2]
  float support_gap = 0.3f;                 ///< a hidden face within this of the floor or a wall reaches it [m]
  float lone_front_max_depth = 1.0f; ///< a lone cupboard front reaches a parallel wall at most this far behind [m]
  float table_min_height = 0.4f;     ///< a horizontal top this high above the floor makes a table... [m]
  float table_max_height = 1.1f;     ///< ...up to this height [m]
  float cupboard_min_height = 1.2f;  ///< a box at least this tall is a cupboard [m]
  /** With setInputCloud(): a face's points at one end of an in-plane axis that lie on another plane across it
    * (within this of it) beyond a gap wider than this (and than three times every other gap, and than themselves),
    * holding under detached_share of them, are that plane's, not the face's [m] ... */
  float detached_gap = 0.05f;
  float detached_share = 0.1f; ///< ... (the wall's points at a desk's height that its top took in), (0, 0.5)
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ(); ///< up (any length, not zero)

  /** \throws std::invalid_argument naming the field, its value and the valid range */
  void validate() const;
};

/** \brief A cuboid made of planes. */
struct Cuboid
{
  int id = -1;                                        ///< index in the result
  Eigen::Vector3f center = Eigen::Vector3f::Zero();   ///< [m]
  Eigen::Vector3f size = Eigen::Vector3f::Zero();     ///< edge lengths along the rows of axes [m]
  Eigen::Matrix3f axes = Eigen::Matrix3f::Identity(); ///< rows: the unit axes (right-handed); the last is up's
  std::vector<int> planes;                            ///< ids of the planes it is made of
  PlaneClass label = PlaneClass::other;               ///< table, cupboard or other
};

/** \brief Composes cuboids from planes (the seed paper's "cuboids (composition of rectangular planes)"): two or
  * three planes whose normals are mutually perpendicular and whose rectangles share edges; or a lone horizontal
  * plane the PlaneClassifier calls a table (a table as a cuboid with a horizontal top, down to the floor); or a lone
  * plane it calls a cupboard, back to the wall behind it (within lone_front_max_depth).
  *
  * A cuboid's axes come from its planes' normals; its extent along each axis from the corners of their rectangles.
  * Hidden faces are bounded by what the sensor saw: a box whose bottom ends within support_gap of the floor (a
  * table always) reaches the floor, and one whose back ends within support_gap of a parallel wall reaches the wall.
  * Floor and walls are the planes so labelled (PlaneClassifier); planes labelled floor, ceiling, wall, door or
  * window never become faces. Class: cupboard when a face is labelled cupboard or the box is at least
  * cupboard_min_height tall; table when its top is labelled table or lies table_min_height to table_max_height
  * above the floor; other else.
  */
class CuboidComposer
{
public:
  /** \brief Sets all parameters. \throws std::invalid_argument (CuboidParams::validate) */
  void setParams(const CuboidParams& params)
  {
    params.validate();
    params_ = params;
  }
  const CuboidParams& getParams() const { return params_; }

  /** \brief The cloud the planes' inliers index (optional): with it a face's extent is that of its points along the
    * box's axes, without another plane's points a gap sets apart at one end (CuboidParams::detached_gap). */
  void setInputCloud(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud) { cloud_ = cloud; }

  /** \brief Cylinders of the same scene (optional): a plane on one's side (a facet the plane extractor cut a pillar
    * into: upright to its axis, its centroid within radius + edge_distance of the axis and along its extent) is no
    * face. */
  void setCylinders(const std::vector<Cylinder>& cylinders) { cylinders_ = cylinders; }

  /** \brief The cuboids of planes (each plane in at most one), ordered by their first plane's id. */
  void compose(const std::vector<Plane>& planes, std::vector<Cuboid>& cuboids) const;

private:
  CuboidParams params_;
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud_;
  std::vector<Cylinder> cylinders_;
};

} // namespace roomscan
