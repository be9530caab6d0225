// SPDX-License-Identifier: BSD-3-Clause
// Registration of two sweeps on their planes: the plane-level API (parameters, result, registerPlanes).
#pragma once

#include <roomscan/plane.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace roomscan {

/** \brief Parameters of registerPlanes(). Defaults suit the tilting LMS200 in rooms at 1-3 cm range noise. */
struct PlaneRegistrationParams
{
  double angle_tolerance_deg = 3.0; ///< a source and a target plane agree under a motion within this angle [deg]
  double offset_tolerance = 0.06;   ///< ... and within this offset difference [m]
  /** \brief ... and when the convex hulls of their outlines (rectangles for planes without one) are at most this far
    * apart [m]: coplanar desks side by side are different planes. */
  double max_outline_gap = 0.2;
  int min_plane_points = 200;   ///< planes with fewer inliers take no part [points]
  double min_plane_area = 0.15; ///< planes smaller than this take no part [m^2]
  /** \brief A pair is a candidate when the larger area is at most this many times the smaller. */
  double max_area_ratio = 25.0;
  int hypothesis_planes = 10; ///< rotations are generated from pairs among this many largest planes of each sweep
  int max_hypotheses = 24;    ///< distinct rotations kept for the translation search
  /** \brief Two pairs generate a rotation when their normals are this far from parallel; fewer directions than that
    * apart count as one when counting a sweep's directions [deg]. */
  double min_pair_angle_deg = 25.0;
  double min_explained = 0.7; ///< the best hypothesis must explain this share of each sweep's plane area, in (0, 1]
  /** \brief ... with a guess: the search stays near it, so a chance match of another place is far less likely, and a
    * robot that drove a metre sees new walls (PCL's NDT-tutorial pair explains 62 %). In (0, 1]. */
  double min_explained_with_guess = 0.6;
  int min_matched = 3; ///< ... and match at least this many planes (without a guess)
  /** \brief With a guess, this many matched planes suffice when they are not all parallel: the guess fills the
    * directions they leave open, and the result names them (a sweep that sees two walls and no floor). */
  int min_matched_with_guess = 2;
  /** \brief Gauss-Newton iterations of the point-to-plane refinement; 0 keeps the closed form on (n, d) alone. */
  int refine_iterations = 10;
  double translation_information_min = 1e5; ///< translation directions with less information are unconstrained [1/m^2]
  double rotation_information_min = 1e5;    ///< rotation axes with less information are unconstrained [1/rad^2]
  double window_rotation_deg = 10.0;        ///< with a guess: search rotations within this of it [deg]
  /** \brief Without a guess: rotations that tilt the source's up more than this away from the target's up are not
    * searched [deg]. A robot's sensor stays upright from stop to stop, and a room whose floor and ceiling are about
    * equally far from the sensor explains as much area upside down as the right way up. 180 searches them all. */
  double max_tilt_deg = 30.0;
  Eigen::Vector3d up =
    Eigen::Vector3d::UnitZ();      ///< both sensors' up in their own frames (unit length), see max_tilt_deg
  double window_translation = 0.3; ///< with a guess: search translations within this of it [m]
  /** \brief ... and within this of it along up (the target frame's `up`) [m]; infinite = no limit of its own. A
    * robot on a floor keeps its height, and a desk or a stage matched to the floor moves a pose straight up. */
  double window_height = std::numeric_limits<double>::infinity();
  double unconstrained_sigma = 1.0; ///< covariance given to an unconstrained direction (its sigma) [m] or [rad]
  /** \brief A hypothesis at least this far from the pose [m], or turned by rival_rotation_deg, is another place (a
    * rival, see PlaneRegistrationResult::rival_score), not the same fit less well aligned, > 0 ... */
  double rival_translation = 0.5;
  double rival_rotation_deg = 10.0; ///< ... [deg], in (0, 180]
  /** \brief The tilt variance of every plane normal, sigma^2 / (points * spread) for independent point noise, times
    * this (>= 1) wherever the refinement weighs a normal: against the other normal and as the lever of an offset.
    * Plane errors are not independent per point (range noise along the rays, points at the borders); on the
    * known-answer sweeps the normals' errors are about twice the independent-noise sigma. The pose covariance comes
    * from the weights so inflated. */
  double covariance_inflation = 4.0;

  /** \throws std::invalid_argument naming the field, its value and what would be valid */
  void validate() const;
};

/** \brief What registerPlanes() found. */
struct PlaneRegistrationResult
{
  /** \brief The source sensor's pose in the target frame: maps source points into the target frame. When not
    * converged: the guess, or the identity without one. */
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /** \brief Covariance of the pose, order rotation x, y, z [rad] then translation x, y, z [m]; the rotation is a
    * perturbation on the left (pose = exp(w) * pose, about the target frame's axes) and the translation that of
    * pose.translation(), both in the target frame. Unconstrained directions get unconstrained_sigma^2. */
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  std::vector<std::pair<int, int>> matched;               ///< (source plane id, target plane id), in source order
  std::vector<Eigen::Vector3d> unconstrained_translation; ///< unit directions in the target frame
  std::vector<Eigen::Vector3d> unconstrained_rotation;    ///< unit axes in the target frame
  bool converged = false; ///< true when the pose is supported (by the planes, unconstrained parts by the guess)
  std::string reason;     ///< why it failed ("" when converged)
  int hypotheses = 0;     ///< translation hypotheses scored
  int rotations = 0;      ///< distinct rotation hypotheses
  int inlier_pairs = 0;   ///< matched pairs of the final pose (= matched.size())
  double score = 0.0;     ///< area of the matched planes of both sweeps, each plane once [m^2]
  double explained = 0.0; ///< the smaller of the two sweeps' shares of plane area explained, in [0, 1]
  double rms = 0.0;       ///< rms point-to-plane residual of the matched planes' inliers after refinement [m]
  /** \brief The best score of a hypothesis that is anotherPlace() (before refinement; 0: none) and its pose: a score
    * near `score` says the planes fit two places about equally (a corridor whose doors repeat along it), which only
    * a guess can tell apart. */
  double rival_score = 0.0;
  Eigen::Isometry3d rival_pose = Eigen::Isometry3d::Identity();
};

/** \brief Whether two poses are different places under params' rival_translation and rival_rotation_deg. */
bool anotherPlace(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const PlaneRegistrationParams& params);

/** \brief Registers two sweeps given as planes (Pathak et al., "Fast registration based on noisy planes with unknown
  * correspondences", IEEE T-RO 2010, with a point-to-plane refinement on the planes' moments).
  *
  * Correspondences are unknown: rotations come from two non-parallel pairs of the largest planes, translations from
  * a third (or from the guess along the directions no plane constrains), and the hypothesis explaining the largest
  * plane area (normal, offset and outline agreeing) wins. The pose is then refined by aligning every
  * matched source plane's inliers with its target plane and back (computed exactly from each plane's centroid,
  * eigenvalues and axes, so no points are needed), each plane weighted by its inlier count over its rms^2.
  *
  * Deterministic: exhaustive enumeration in a fixed order, ties broken by plane ids. Outlines: planes extracted with
  * OutlineType::hull keep coplanar neighbours (desks side by side) apart; with bounding rectangles (the extractor's
  * default) a partly seen desk's rectangle may reach onto its neighbour, which then matches too (same plane, so the
  * pose hardly suffers).
  *
  * \param[in] source planes of the sweep to place (its sensor frame), as GridPlaneSegmentation::extract gives them
  * \param[in] target planes of the reference sweep (its sensor frame)
  * \param[in] params see PlaneRegistrationParams (validated)
  * \param[in] guess source pose in the target frame (odometry), or none: then every hypothesis is searched
  * \return converged = false with a reason for empty or degenerate input, two different places, or a translation
  *         direction no plane constrains when there is no guess. \throws std::invalid_argument for bad params.
  */
PlaneRegistrationResult registerPlanes(const std::vector<Plane>& source, const std::vector<Plane>& target,
                                       const PlaneRegistrationParams& params,
                                       const std::optional<Eigen::Isometry3d>& guess = {});

} // namespace roomscan
