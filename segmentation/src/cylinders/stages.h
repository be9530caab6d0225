// SPDX-License-Identifier: BSD-3-Clause
// The stages of cylinder detection (private to the segmentation module), one file each.
#pragma once

#include "voxel_grid.h"

#include <roomscan/segmentation/cylinder_core.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace roomscan::cylinders {

/** \brief Unit normal of every point of the clusters from the PCA of its neighbours (of all points) within radius
  * (at most 8 from each of the 27 voxels around it); NaN when fewer than 5, and for the points of no cluster. */
std::vector<Eigen::Vector3f> estimateNormals(const std::vector<Eigen::Vector3f>& points,
                                             const std::vector<std::vector<int>>& clusters, float radius);

/** \brief The normals of estimateNormals from the image neighbours of each point of the clusters: those within
  * radius among samples of a window (about 9 x 9, strided) that spans radius at the point's range, the pixels'
  * angular steps taken from the rays to viewpoint of the nearest searched neighbours. */
std::vector<Eigen::Vector3f> estimateImageNormals(const std::vector<Eigen::Vector3f>& points, const ImageLayout& layout,
                                                  const std::vector<std::vector<int>>& clusters,
                                                  const Eigen::Vector3f& viewpoint, float radius);

/** \brief Unit eigenvector of the smallest eigenvalue of a covariance (a surface normal), by inverse iteration
  * with its adjugate (at most 12 products, until it moves less than 1e-6 rad). */
Eigen::Vector3f smallestEigenvector(const Eigen::Matrix3d& cov);

/** \brief A cylinder model: a point on the axis, the unit axis and the radius. */
struct CylinderModel
{
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();
  float radius = 0.0f; ///< [m]
};

/** \brief A model and the points of the searched set it explains. */
struct CylinderFit
{
  bool found = false;
  CylinderModel model;
  std::vector<int> inliers; ///< indices into the points
  float rms = 0.0f;         ///< radial rms of the inliers [m]
};

/** \brief What makes a point an inlier of a model. */
struct InlierTest
{
  float distance;            ///< largest |distance to the axis - radius| [m]
  float min_cos;             ///< cos of the largest angle between normal and radial direction
  Eigen::Vector3f viewpoint; ///< the surface must face it; NaN = unknown
};

/** \brief Whether p (normal n, NaN when unknown) is an inlier of model under test. */
bool isInlier(const CylinderModel& model, const Eigen::Vector3f& p, const Eigen::Vector3f& n, const InlierTest& test);

/** \brief RANSAC over the points `candidates`, then three rounds of refitting on the inliers, each keeping the
  * largest piece of them connected in `grid` (the clusters' voxels).
  * \param[in] fixed_axis unit axis every hypothesis takes (three points on a circle), or zero: a free axis from two
  * oriented points (refitted from the inliers' normals) \param[in] seed of this search's random stream */
CylinderFit fitCylinder(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                        const std::vector<int>& candidates, const VoxelGrid& grid, const Eigen::Vector3f& fixed_axis,
                        const CylinderParams& params, const Eigen::Vector3f& viewpoint, std::uint64_t seed);

/** \brief Least-squares circle through 2D points (algebraic start, then Gauss-Newton on the geometric distance).
  * \return the rms of the geometric distance, or a negative value when the points fix no circle */
double fitCircle(const std::vector<Eigen::Vector2d>& q, Eigen::Vector2d& centre, double& radius);

/** \brief The evidence that a fit is a cylinder, not a plane, an edge or a corner. */
struct Verification
{
  bool accepted = false;
  float arc_deg = 0.0f;             ///< arc the inliers cover around the axis [deg]
  float fill = 0.0f;                ///< share of the arc's 12 bins holding an inlier
  float line_rms = 0.0f;            ///< rms of the best fit by one or two lines of the inliers' cross-section [m]
  float normal_turn = 0.0f;         ///< slope of the normals' angle around the axis against the points' (1 = round)
  const char* reason = "";          ///< why it was rejected
  bool no_cylinder_surface = false; ///< rejected as a surface that is surely no cylinder: its points are none
};

/** \brief Checks a fit against min_points, the radius range, max_axis_tilt_deg (up known), min_arc_deg,
  * min_arc_fill, max_line_rms_ratio (or min_roundness) and min_normal_turn (the inliers' normals, NaN when unknown,
  * must turn with the arc), that the inliers' height does not drift along the arc (a sloping strip is no cylinder
  * about that axis), and
  * that at most max_inside_ratio points per inlier of `searched` (the points the fit was taken from)
  * lie inside its surface: the sensor cannot see through a solid, but it sees into foliage. */
Verification verifyCylinder(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                            const std::vector<int>& searched, const CylinderFit& fit, const CylinderParams& params);

/** \brief Two unit vectors completing axis to a right-handed orthonormal basis. */
void orthonormalBasis(const Eigen::Vector3f& axis, Eigen::Vector3f& e1, Eigen::Vector3f& e2);

} // namespace roomscan::cylinders
