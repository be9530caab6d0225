// SPDX-License-Identifier: BSD-3-Clause
// PlaneRegistration<PointT>: registerPlanes() as a pcl::Registration, used the way pcl::IterativeClosestPoint is.
#pragma once

#include <roomscan/registration/plane_registration.h>
#include <roomscan/segmentation/grid_plane_core.h>

#include <pcl/registration/registration.h>

#include <memory>
#include <vector>

namespace roomscan {

/** \brief Time per stage of the last align() [ms]. */
struct PlaneRegistrationTiming
{
  double extract_source = 0.0;  ///< plane extraction of the source (0 when planes were given or cached)
  double extract_target = 0.0;  ///< plane extraction of the target (0 when planes were given or cached)
  double register_planes = 0.0; ///< registerPlanes(): matching and refinement
};

/** \brief Registers two sweeps on their planes (see registerPlanes()) behind pcl::Registration's interface:
  * setInputSource(), setInputTarget(), align(output, guess), getFinalTransformation(), hasConverged().
  *
  * The planes are extracted with GridPlaneSegmentation (setExtractionParams(); by default with hull outlines, which
  * keep coplanar furniture apart), oriented towards each cloud's sensor_origin_, or given with setSourcePlanes() /
  * setTargetPlanes() after the cloud they belong to. Extracted planes are kept from one align() to the next until
  * their cloud or the extraction parameters change (a robot registering sweep k+1 against sweep k extracts each
  * sweep once if it keeps one object per sweep, or passes the planes of the last source as the next target).
  *
  * The guess: align(output) passes the identity, which this class reads as "no guess" (search every hypothesis);
  * any other matrix is a guess (search within PlaneRegistrationParams' window around it). setIdentityIsGuess(true)
  * makes the identity a guess too. When registration fails, getFinalTransformation() is the guess (identity without
  * one), hasConverged() is false and getResult().reason says why.
  *
  * The target's kd-tree that pcl::Registration keeps is not built by align() (planes need none); getFitnessScore()
  * builds it when called.
  *
  * \code
  * roomscan::PlaneRegistration<pcl::PointXYZ> reg;
  * reg.setInputSource(sweep1);
  * reg.setInputTarget(sweep0);
  * pcl::PointCloud<pcl::PointXYZ> aligned;
  * reg.align(aligned, odometry.matrix());
  * if (reg.hasConverged())
  *   pose = reg.getFinalTransformation();
  * \endcode
  *
  * Threading: extraction uses GridPlaneParams::threads workers; the result does not depend on their number. One
  * object must not be used from two threads at once.
  */
template<typename PointT>
class PlaneRegistration : public pcl::Registration<PointT, PointT, float>
{
public:
  using Base = pcl::Registration<PointT, PointT, float>;
  using Ptr = std::shared_ptr<PlaneRegistration<PointT>>;
  using ConstPtr = std::shared_ptr<const PlaneRegistration<PointT>>;
  using typename Base::Matrix4;
  using typename Base::PointCloudSource;
  using typename Base::PointCloudSourceConstPtr;
  using typename Base::PointCloudTargetConstPtr;

  PlaneRegistration();

  /** \brief Sets the source cloud and forgets the source planes given or extracted before. */
  void setInputSource(const PointCloudSourceConstPtr& cloud) override;
  /** \brief Sets the target cloud and forgets the target planes given or extracted before. */
  void setInputTarget(const PointCloudTargetConstPtr& cloud) override;

  /** \brief Registration parameters. \throws std::invalid_argument (PlaneRegistrationParams::validate) */
  void setRegistrationParams(const PlaneRegistrationParams& params);
  const PlaneRegistrationParams& getRegistrationParams() const { return params_; }
  /** \brief Plane extraction parameters; forgets extracted (not given) planes. \throws std::invalid_argument */
  void setExtractionParams(const GridPlaneParams& params);
  const GridPlaneParams& getExtractionParams() const { return extraction_params_; }

  /** \brief Planes of the source cloud, already extracted (in its frame); used instead of extracting. */
  void setSourcePlanes(const std::vector<Plane>& planes);
  /** \brief Planes of the target cloud, already extracted (in its frame); used instead of extracting. */
  void setTargetPlanes(const std::vector<Plane>& planes);
  /** \brief The source planes of the last align() (given or extracted). */
  const std::vector<Plane>& getSourcePlanes() const { return source_planes_; }
  /** \brief The target planes of the last align() (given or extracted). */
  const std::vector<Plane>& getTargetPlanes() const { return target_planes_; }

  /** \brief When true, an identity guess is a guess, not "no guess" (default false). */
  void setIdentityIsGuess(bool v) { identity_is_guess_ = v; }
  bool getIdentityIsGuess() const { return identity_is_guess_; }

  /** \brief The rich result of the last align(): covariance, matched planes, unconstrained directions, reason. */
  const PlaneRegistrationResult& getResult() const { return result_; }
  /** \brief Time per stage of the last align(). */
  const PlaneRegistrationTiming& getTiming() const { return timing_; }

  /** \brief pcl::Registration::getFitnessScore, building the target's kd-tree first (align() does not). */
  double getFitnessScore(double max_range = std::numeric_limits<double>::max());

protected:
  using Base::converged_;
  using Base::final_transformation_;
  using Base::indices_;
  using Base::input_;
  using Base::reg_name_;
  using Base::target_;
  using Base::transformation_;

  void computeTransformation(PointCloudSource& output, const Matrix4& guess) override;

private:
  /** \brief The planes of cloud (all its points, or indices when given), normals towards its sensor_origin_. */
  std::vector<Plane> extract(const typename PointCloudSource::ConstPtr& cloud, const pcl::IndicesConstPtr& indices,
                             double& ms) const;

  PlaneRegistrationParams params_;
  GridPlaneParams extraction_params_;
  std::vector<Plane> source_planes_, target_planes_;
  bool have_source_planes_ = false, have_target_planes_ = false;   ///< planes ready for align()
  bool source_planes_given_ = false, target_planes_given_ = false; ///< ... by the user, not extracted
  bool identity_is_guess_ = false;
  bool tree_built_ = false;
  PlaneRegistrationResult result_;
  PlaneRegistrationTiming timing_;
};

} // namespace roomscan

#ifdef PCL_NO_PRECOMPILE
#include <roomscan/registration/impl/plane_registration_pcl.hpp>
#endif
