// SPDX-License-Identifier: BSD-3-Clause
// Where the rays of an organized scan left, read from its rows (for files whose VIEWPOINT is not the sensor).
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <optional>

namespace roomscan {

/** \brief The axis a 2D scanner was tilted or turned about, found from an organized cloud's rows. */
struct ScanAxis
{
  Eigen::Vector3f point = Eigen::Vector3f::Zero();      ///< point of the axis closest to the query origin [m]
  Eigen::Vector3f direction = Eigen::Vector3f::UnitY(); ///< unit direction of the axis
  float row_rms = 0.0f;                                 ///< median rms distance of a row's points from its plane [m]
  float axis_rms = 0.0f;                                ///< rms distance of the axis from the row planes [m]
  float turn = 0.0f;    ///< rms sine of the row planes' turn about their mean plane: up to about 0.45 for a scanner
                        ///< nodding within +-45 deg, about 0.7 for one turned through a half or full turn
  std::size_t rows = 0; ///< rows that took part
};

/** \brief Whether the rows nodded about the axis (turn below 0.5) rather than turned around it. */
inline bool
isNodding(const ScanAxis& axis)
{
  return axis.turn < 0.5f;
}

/** \brief The axis for PlaneClassifier::setTiltAxis(): its direction when the rows nodded about it, else zero (no
  * axis known).
  */
inline Eigen::Vector3f
tiltAxisOf(const std::optional<ScanAxis>& axis)
{
  return axis && isNodding(*axis) ? axis->direction : Eigen::Vector3f::Zero();
}

/** \brief Finds the line every row plane of an organized scan contains.
  *
  * A row of a tilting (or turning) 2D laser scanner is one profile: its rays leave one mirror centre within one
  * plane, and the profiles of a sweep are that plane turned about the tilt axis. So the planes fitted to the rows
  * all contain the axis, and the sensor sits on it. A depth camera's rows pass the same test with the horizontal
  * line through its optical centre. Some datasets store such scans with `VIEWPOINT 0 0 0` at another point than
  * the sensor (DLUT's scans lie in a robot frame 0.6-0.8 m below the scanner); whatever orients normals towards
  * the sensor or reasons about what it sees needs the real position.
  *
  * \param[in] cloud an organized cloud; NaN points are skipped
  * \param[in] origin the stored viewpoint: `point` is the axis point closest to it, since the row planes leave the
  *            position along the axis open (findBeamCentre() fixes it from the beam angles when it can)
  * \return the axis, or nothing when the cloud is not organized, fewer than 10 rows have 50 finite points, a row
  *         is not planar (rms above 1 cm), the row planes turn by less than 3 deg in all, or they share no line
  *         (rms above 1 cm)
  */
std::optional<ScanAxis> findScanAxis(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                     const Eigen::Vector3f& origin = Eigen::Vector3f::Zero());

/** \brief The point of a scan's axis from which the beams of every row leave at even angle steps, as a laser
  * scanner's do (searched within 20 m of `axis.point`; to 0.1 deg rms). Takes about 0.1 s on a 100k-point sweep.
  * \return nothing when no point is (a camera's pixels are even in tangent, not in angle)
  */
std::optional<Eigen::Vector3f> findBeamCentre(const pcl::PointCloud<pcl::PointXYZ>& cloud, const ScanAxis& axis);

} // namespace roomscan
