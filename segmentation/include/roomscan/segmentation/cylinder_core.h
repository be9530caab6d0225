// SPDX-License-Identifier: BSD-3-Clause
// The PCL-free core of cylinder detection: parameters, the result, and the pipeline over plain points.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace roomscan {

/** \brief Parameters of CylinderSegmentation (the single source of its defaults). */
struct CylinderParams
{
  float min_radius = 0.05f;           ///< smallest radius reported [m]
  float max_radius = 1.0f;            ///< largest radius reported [m]
  float inlier_distance = 0.03f;      ///< largest |distance to the axis - radius| of an inlier [m]
  float normal_max_angle_deg = 35.0f; ///< largest angle between a point's normal and the radial direction [deg]
  float normal_radius = 0.06f;        ///< neighbourhood radius of the normal estimate [m]
  float cluster_distance = 0.08f;     ///< points closer than about this belong to one cluster [m]
  float facet_max_width = 0.5f;       ///< planes narrower than this may be facets of a cylinder: searched too [m]
  int min_points = 150;               ///< fewest inliers of a cylinder
  int iterations = 300;               ///< RANSAC hypotheses per cluster and axis mode
  float min_arc_deg = 60.0f;          ///< least arc around the axis the inliers must cover [deg]
  float min_arc_fill = 0.75f;         ///< least share of the 12 bins of that arc holding an inlier, (0, 1]
  float max_line_rms_ratio = 0.9f;    ///< circle rms must be below this times the rms of the best two lines ...
  /** \brief ... unless the two lines leave a deviation the circle does not, sqrt(line_rms^2 - rms^2), of at least this
    * [m]: at 3 cm of noise a 0.19 m pillar's ratio is 0.88-0.93, its deviation 9.5-10 mm; a corner's is none. 0 = the
    * ratio alone. */
  float min_roundness = 0.008f;
  float min_normal_turn = 0.6f;    ///< least slope of the normals' angle around the axis against the points'
  float max_inside_ratio = 0.2f;   ///< most points inside the surface (between it and the axis) per inlier
  float max_axis_tilt_deg = 15.0f; ///< with up known: largest angle of an axis from up [deg]; 90 = any axis
  Eigen::Vector3f up = Eigen::Vector3f::Zero(); ///< up (any length); zero = unknown: only free axes are tried
  bool one_viewpoint = true; ///< the cloud is one sweep seen from its sensor_origin_ (see detectCylinders)
  bool free_axes = true;     ///< also try axes of any direction (after vertical ones when up is known)
  bool image_normals = true; ///< an organized sweep's normals from its image neighbours (see ImageLayout)
  int max_per_cluster = 8;   ///< most cylinders taken from one cluster
  std::uint64_t seed = 1;    ///< seed of the RANSAC streams (one per cluster)
  int threads = 1;           ///< OpenMP threads over clusters, 0 = all cores; output is the same

  /** \throws std::invalid_argument naming the field, its value and the valid range */
  void validate() const;
};

/** \brief One cylinder found in a cloud. */
struct Cylinder
{
  int id = -1;                                          ///< index in the result (largest first)
  Eigen::Vector3f axis_point = Eigen::Vector3f::Zero(); ///< the axis point level with the lowest inlier [m]
  Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();      ///< unit axis (towards up when it is known)
  float radius = 0.0f;                                  ///< [m]
  Eigen::Vector2f extent = Eigen::Vector2f::Zero();     ///< min and max of the inliers along axis from axis_point [m]
  std::vector<int> inliers;                             ///< indices of the inliers in the input cloud
  float rms = 0.0f;                                     ///< rms of |distance to the axis - radius| of the inliers [m]
  float arc_deg = 0.0f;                                 ///< arc around the axis the inliers cover [deg]
};

/** \brief Where the points lie in the image of an organized cloud (rows of `width` pixels), so that a point's
  * neighbours are found in its image window instead of a voxel search. */
struct ImageLayout
{
  int width = 0, height = 0;
  std::vector<int> pixel; ///< per point: row * width + column, each pixel at most once
};

/** \brief Finds cylinders among points (NaN points are skipped): normals from each point's neighbours within
  * normal_radius, clusters of points joined within cluster_distance, then per cluster RANSAC (three points on a
  * circle for axes along up, two oriented points for free axes), a least-squares refit on the inliers, and a
  * verification that rejects planes, edges and corners (too short an arc, gaps in it, or two lines fitting as well).
  * \param[in] points the candidate points [m]
  * \param[in] params validated here
  * \param[in] viewpoint where the sensor saw all points from [m]: an inlier's surface must face it (one viewpoint
  * sees at most half a cylinder, so points behind the axis belong to something else); NaN = unknown (a merged cloud)
  * \param[in] image where the points lie in an organized sweep, or null. With it, a finite viewpoint and
  * CylinderParams::image_normals, each normal comes from image neighbours sampled over a window that spans
  * normal_radius at the point's range (at most 9 x 9): the same neighbourhood as the voxel search, for a few dozen
  * lookups instead of up to 216 distance tests
  * \return the cylinders, inliers as indices into points, largest first
  * \throws std::invalid_argument for invalid params or an image that does not fit the points
  */
std::vector<Cylinder> detectCylinders(const std::vector<Eigen::Vector3f>& points, const CylinderParams& params,
                                      const Eigen::Vector3f& viewpoint, const ImageLayout* image = nullptr);

} // namespace roomscan
