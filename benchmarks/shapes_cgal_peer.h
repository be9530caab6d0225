// SPDX-License-Identifier: BSD-3-Clause
// roomscan_bench --shapes: CGAL's Efficient RANSAC (Schnabel, Wahl and Klein, Computer Graphics Forum 2007) with
// cylinders, the second peer of roomscan's CylinderSegmentation. Built only when CMake finds CGAL
// (ROOMSCAN_HAVE_CGAL); this header names no CGAL type, so the bench compiles without it.
#pragma once

#include <roomscan/segmentation/cylinder_core.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <vector>

namespace roomscan::bench {

/** \brief The settings of CGAL's Efficient RANSAC that CylinderParams has no field for. */
struct CgalPeerParams
{
  float cluster_epsilon = 0.08f; ///< largest gap between neighbouring points of one shape [m] (the bitmap cell of
                                 ///< CGAL's connected-component step; roomscan clusters at the same distance)
  float probability = 0.05f;     ///< accepted chance of missing the largest remaining shape, (0, 1] (CGAL's default)
  bool with_planes = false; ///< also detect planes, which then compete for flat points (only cylinders are returned)
  std::uint32_t seed = 1;   ///< seed of CGAL's default random generator (thread-local) for this call
};

/** \brief Finds cylinders with CGAL's Efficient RANSAC (CGAL 5.5, Shape_detection::Efficient_RANSAC).
  * epsilon is params.inlier_distance [m], normal_threshold cos(params.normal_max_angle_deg), min_points
  * params.min_points; a candidate whose radius lies outside [params.min_radius, params.max_radius] is rejected when it
  * is drawn (as PCL's setRadiusLimits does), so it neither wins nor consumes points. CGAL's generator is seeded
  * with cgal.seed and restored afterwards: same input, same output.
  * \param[in] points the candidate points [m]
  * \param[in] normals one per point (unit); their sign does not matter (CGAL's cylinder compares |cos|); a point
  * with a non-finite normal or position is skipped
  * \param[in] cloud_index per point, the index reported in Cylinder::inliers (for example its index in the sweep)
  * \param[in] params the limits shared with the other methods (validated here)
  * \param[in] cgal CGAL's own settings
  * \return the cylinders, largest first: axis (towards params.up when that is non-zero), radius, inliers, axis_point
  * level with the lowest inlier, extent and rms; arc_deg is left 0
  * \throws std::invalid_argument when the three inputs differ in size or a parameter is out of range
  */
std::vector<Cylinder> cgalCylinders(const pcl::PointCloud<pcl::PointXYZ>& points,
                                    const pcl::PointCloud<pcl::Normal>& normals, const std::vector<int>& cloud_index,
                                    const CylinderParams& params, const CgalPeerParams& cgal);

} // namespace roomscan::bench
