// SPDX-License-Identifier: BSD-3-Clause
// CylinderSegmentation: bins, pillars and pipes among the points the planes leave, as a PCL segmentation class.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/cylinder_core.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/pcl_base.h>

#include <memory>
#include <vector>

namespace roomscan {

/** \brief Finds cylinders of radius CylinderParams::min_radius to max_radius (5 cm to 1 m by default) in a cloud,
  * among the points no plane explains (setPlanes()) of setIndices(): the next primitive after planes that the seed
  * paper names (Wettach & Berns: "dustbins would be better represented by a cylinder").
  *
  * The method (detectCylinders()): normals from each point's neighbourhood (its image window when the cloud is
  * organized), clusters of touching points, per
  * cluster RANSAC (with up known, vertical axes first from three points on a circle; then free axes from two
  * oriented points), a least-squares refit, and a verification that rejects planes, edges and corners: the
  * inliers must cover an arc of at least min_arc_deg without gaps, fit a circle clearly better than one or two
  * lines, and have normals that turn with the arc. Works on organized or unorganized clouds with NaN points.
  *
  * Threading: segment() runs on the calling thread plus CylinderParams::threads OpenMP workers over clusters; each
  * cluster draws from its own seeded stream, so the result is the same for every thread count. One object must not
  * be used from two threads at once.
  *
  * \code
  * roomscan::CylinderSegmentation<pcl::PointXYZ> cyl;
  * cyl.setInputCloud(cloud);
  * cyl.setPlanes(planes); // from GridPlaneSegmentation::extract
  * std::vector<roomscan::Cylinder> cylinders;
  * cyl.segment(cylinders);
  * \endcode
  */
template<typename PointT>
class CylinderSegmentation : public pcl::PCLBase<PointT>
{
public:
  using Ptr = std::shared_ptr<CylinderSegmentation<PointT>>;
  using ConstPtr = std::shared_ptr<const CylinderSegmentation<PointT>>;
  using Params = CylinderParams;

  CylinderSegmentation() = default;

  /** \brief Sets all parameters. \throws std::invalid_argument (Params::validate) */
  void setParams(const Params& params)
  {
    params.validate();
    params_ = params;
  }
  const Params& getParams() const { return params_; }

  /** \brief The planes of the same cloud: their inliers are not searched, except those of planes narrower than
    * CylinderParams::facet_max_width (the plane extractor cuts a pillar into narrow facets). An empty list searches
    * every point. */
  void setPlanes(const std::vector<Plane>& planes);

  /** \brief The cylinders among the points of setIndices() that no plane explains, largest first; inliers index
    * the input cloud. Empty when nothing is found (PCL_WARN says why when the input is empty). */
  void segment(std::vector<Cylinder>& cylinders);

  /** \brief PCL's form, as SACMODEL_CYLINDER writes it: (point on axis x, y, z, axis direction x, y, z, radius)
    * and one inlier list per cylinder. */
  void segment(std::vector<pcl::ModelCoefficients>& coefficients, std::vector<pcl::PointIndices>& inliers);

protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::initCompute;
  using pcl::PCLBase<PointT>::deinitCompute;

private:
  Params params_;
  /// Per plane: its width (sqrt(12 x the minor in-plane eigenvalue), that of a uniform strip) [m] and inliers.
  std::vector<std::pair<float, pcl::Indices>> planes_;
};

} // namespace roomscan

#ifdef PCL_NO_PRECOMPILE
#include <roomscan/segmentation/impl/cylinder_segmentation.hpp>
#endif
