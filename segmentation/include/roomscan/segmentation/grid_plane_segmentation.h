// SPDX-License-Identifier: BSD-3-Clause
// GridPlaneSegmentation: the seed paper's grid-based plane extraction as a PCL segmentation class.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/grid_plane_core.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/pcl_base.h>

#include <memory>
#include <vector>

namespace roomscan {

/** \brief Extracts the planes of a point cloud by grid-based segmentation (Wettach & Berns, after
  * Weingarten et al., ICAR 2003): cubic cells, a RANSAC plane per cell refitted by PCA, region growing across
  * the 26-neighbourhood, removal of small regions, refinement of the border points, merging of coplanar
  * regions whose gap the sensor could not see, and planes clipped by their points' bounding rectangle.
  *
  * Works on organized or unorganized clouds with NaN points; honours setIndices(). Coordinates are centred
  * on the cloud's mean before accumulating (moments in double), so clouds far from the origin work.
  * Normals point towards the cloud's sensor_origin_.
  *
  * Threading: segment() and extract() run on the calling thread plus setNumberOfThreads() OpenMP workers;
  * the result is identical for every thread count. One object must not be used from two threads at once.
  *
  * \code
  * roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg;
  * seg.setInputCloud(cloud);
  * std::vector<pcl::ModelCoefficients> coefficients;
  * std::vector<pcl::PointIndices> inliers;
  * seg.segment(coefficients, inliers);
  * \endcode
  */
template<typename PointT>
class GridPlaneSegmentation : public pcl::PCLBase<PointT>
{
public:
  using Ptr = std::shared_ptr<GridPlaneSegmentation<PointT>>;
  using ConstPtr = std::shared_ptr<const GridPlaneSegmentation<PointT>>;
  using Params = GridPlaneParams;

  GridPlaneSegmentation() = default;

  /** \brief Sets all parameters. \throws std::invalid_argument (Params::validate) */
  void setParams(const Params& params)
  {
    params.validate();
    params_ = params;
  }
  const Params& getParams() const { return params_; }

  void setCellSize(float v) { set(&Params::cell_size, v); } ///< [m]
  float getCellSize() const { return params_.cell_size; }   ///< [m]
  void setMinPointsPerCell(int v) { set(&Params::min_points_per_cell, v); }
  int getMinPointsPerCell() const { return params_.min_points_per_cell; }
  void setRansacIterations(int v) { set(&Params::ransac_iterations, v); }
  int getRansacIterations() const { return params_.ransac_iterations; }
  void setInlierDistance(float v) { set(&Params::inlier_distance, v); } ///< [m]
  float getInlierDistance() const { return params_.inlier_distance; }   ///< [m]
  void setMergeAngle(float deg) { set(&Params::merge_angle_deg, deg); } ///< [deg]
  float getMergeAngle() const { return params_.merge_angle_deg; }       ///< [deg]
  void setMergeDistance(float v) { set(&Params::merge_distance, v); }   ///< [m]
  float getMergeDistance() const { return params_.merge_distance; }     ///< [m]
  void setMinCells(int v) { set(&Params::min_cells, v); }
  int getMinCells() const { return params_.min_cells; }
  void setRefine(bool v) { set(&Params::refine, v); }
  bool getRefine() const { return params_.refine; }
  void setVisibilityMerge(bool v) { set(&Params::visibility_merge, v); }
  bool getVisibilityMerge() const { return params_.visibility_merge; }
  void setOutline(OutlineType v) { set(&Params::outline, v); }
  OutlineType getOutline() const { return params_.outline; }
  void setScore(RansacScore v) { set(&Params::score, v); }
  RansacScore getScore() const { return params_.score; }
  /** \brief Widen the distance thresholds to this many times the measured noise sigma (0 = off). */
  void setAdaptiveNoiseFactor(float v) { set(&Params::adaptive_noise_factor, v); }
  float getAdaptiveNoiseFactor() const { return params_.adaptive_noise_factor; }
  /** \brief Refit cell planes from the points within this many measured noise sigmas of them (0 = off). */
  void setFitNoiseFactor(float v) { set(&Params::fit_noise_factor, v); }
  float getFitNoiseFactor() const { return params_.fit_noise_factor; }
  /** \brief Regions whose plane brings its points less than this many noise variances closer each than their
    * next planes are removed between refinement passes (0 = off). */
  void setMinPlaneGain(float v) { set(&Params::min_plane_gain, v); }
  float getMinPlaneGain() const { return params_.min_plane_gain; }
  /** \brief Refinement passes; region planes are refitted from their unambiguous points between two. */
  void setRefinePasses(int v) { set(&Params::refine_passes, v); }
  int getRefinePasses() const { return params_.refine_passes; }
  /** \brief Seed of the per-cell random streams: same seed, same planes. */
  void setSeed(std::uint64_t v) { set(&Params::seed, v); }
  std::uint64_t getSeed() const { return params_.seed; }
  /** \brief Worker threads, 0 = all cores. */
  void setNumberOfThreads(int v) { set(&Params::threads, v); }
  int getNumberOfThreads() const { return params_.threads; }
  /** \brief Stop a cell's RANSAC early once a better plane is this unlikely, in [0, 1) (0 = run all iterations). */
  void setRansacConfidence(double v) { set(&Params::ransac_confidence, v); }
  double getRansacConfidence() const { return params_.ransac_confidence; }
  /** \brief Coplanar regions farther apart than this are never merged [m]. */
  void setMaxMergeGap(float v) { set(&Params::max_merge_gap, v); }
  float getMaxMergeGap() const { return params_.max_merge_gap; } ///< [m]
  /** \brief Keep coplanar regions apart when at least this share of the rays crossing their gap ended behind
    * the plane, in (0, 1]. */
  void setSeeThroughRatio(float v) { set(&Params::see_through_ratio, v); }
  float getSeeThroughRatio() const { return params_.see_through_ratio; }
  /** \brief Rays ending less than this behind the plane saw a recess of the same surface, not a gap [m]. */
  void setRecessDepth(float v) { set(&Params::recess_depth, v); }
  float getRecessDepth() const { return params_.recess_depth; } ///< [m]
  /** \brief Large regions whose planes are less than this apart and meet within the merge distance are coplanar
    * too (a surface the scanner's calibration bent) [deg], in [0, 15]; 0 = off. */
  void setBentMergeAngle(float v) { set(&Params::bent_merge_angle_deg, v); }
  float getBentMergeAngle() const { return params_.bent_merge_angle_deg; } ///< [deg]
  /** \brief Fit too narrow cells with the plane of their 26 neighbours' points. */
  void setFitNarrowCells(bool v) { set(&Params::fit_narrow_cells, v); }
  bool getFitNarrowCells() const { return params_.fit_narrow_cells; }
  /** \brief Detect a depth camera's quantization and join the slabs it cuts an oblique surface into. */
  void setDepthQuantization(bool v) { set(&Params::depth_quantization, v); }
  bool getDepthQuantization() const { return params_.depth_quantization; }
  /** \brief A plane keeps only points within this many noise sigmas along the ray, projected on its normal, plus
    * the ray noise floor (0 = off). */
  void setRayNoiseFactor(float v) { set(&Params::ray_noise_factor, v); }
  float getRayNoiseFactor() const { return params_.ray_noise_factor; }
  /** \brief The part of the ray-noise bound that does not shrink with the incidence [m]. */
  void setRayNoiseFloor(float v) { set(&Params::ray_noise_floor, v); }
  float getRayNoiseFloor() const { return params_.ray_noise_floor; } ///< [m]

  /** \brief PCL's form: one (a, b, c, d) with a x + b y + c z + d = 0 and one inlier list per plane,
    * largest plane first. Empty when nothing is found (PCL_WARN says why).
    */
  void segment(std::vector<pcl::ModelCoefficients>& coefficients, std::vector<pcl::PointIndices>& inliers);

  /** \brief The rich form: roomscan::Plane with centroid, eigenvalues, support cells, rectangle, outline. */
  void extract(std::vector<Plane>& planes);

  /** \brief Time per stage of the last run [ms]. */
  const GridPlaneTiming& getTiming() const { return timing_; }
  /** \brief Statistics of the last run. */
  const GridPlaneStats& getStats() const { return stats_; }

protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::initCompute;
  using pcl::PCLBase<PointT>::deinitCompute;
  using pcl::PCLBase<PointT>::fake_indices_;

private:
  template<typename T>
  void set(T Params::*field, T value)
  {
    Params p = params_;
    p.*field = value;
    setParams(p);
  }

  // The stages of extract(), in its order (impl/grid_plane_segmentation.hpp).
  class PointStreams; ///< the finite points of indices_, in streams of a fixed length
  struct StreamSums;  ///< per stream: the points' count, sum, bounds and a sample

  /** \brief Count, sum, bounds and sample of every stream's finite points. */
  StreamSums sumStreams(const PointStreams& streams, int threads) const;
  /** \brief Drops the points out of reach of the robust centre from streams, and recounts the streams that had any. */
  void clipToRobustCentre(PointStreams& streams, StreamSums& per_stream, int threads) const;
  /** \brief Sizes and maps workspace_.cell_of, points_ and source_ for point_count kept points. */
  void reserveBuffers(std::size_t point_count);
  /** \brief The grid cell, then the position in cell order, of every kept point into workspace_.cell_of.
    * \param[in] first the position of each stream's first point, the point count at the end
    * \param[in] origin the core's frame in the cloud's [m] */
  void keyByCell(const PointStreams& streams, const std::vector<int>& first, const Eigen::Vector3f& origin,
                 GridCells& grid, int threads);
  /** \brief The kept points centred on origin into points_, in cell order, and their cloud indices into source_. */
  void writeInCellOrder(const PointStreams& streams, const std::vector<int>& first, const Eigen::Vector3f& origin,
                        int threads);
  /** \brief The planes from the core's frame back to the cloud's. */
  void toCloudFrame(std::vector<Plane>& planes, const Eigen::Vector3f& origin) const;
  /** \brief The planes' inliers from positions in cell order to ascending cloud indices. */
  void toCloudIndices(std::vector<Plane>& planes, int threads);

  Params params_;
  GridPlaneTiming timing_;
  GridPlaneStats stats_;
  // Buffers kept from one call to the next (a robot segments sweep after sweep): no fresh memory per sweep.
  GridPlaneWorkspace workspace_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<pcl::index_t> source_;
};

} // namespace roomscan

#ifdef PCL_NO_PRECOMPILE
#include <roomscan/segmentation/impl/grid_plane_segmentation.hpp>
#endif
