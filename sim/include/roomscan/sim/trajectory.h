// SPDX-License-Identifier: BSD-3-Clause
// Trajectories of the simulated scanner: TUM text files, poses relative to the first, odometry with drift.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace roomscan {

/** \brief One pose of a trajectory. */
struct StampedPose
{
  double stamp = 0.0;                                     ///< first TUM column: a sweep index or a time [s]
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); ///< sensor frame to the trajectory's frame [m]
  int line = 0;                                           ///< line of the file it was read from (0: not read)
};

/** \brief A sequence of poses, e.g. one per sweep. */
using Trajectory = std::vector<StampedPose>;

/** \brief Parses TUM text: one pose a line, `stamp tx ty tz qx qy qz qw` (whitespace separated; the stamp is a
  * sweep index or the usual TUM timestamp, a number either way); `#` starts a comment; blank lines are skipped.
  * The quaternion must have norm 1 within 1e-3 and is normalised.
  * \param[in] source name used in error messages (the file path).
  * \throws DataError "'source' line N: ..." naming the line and what is wrong, or when there is no pose at all.
  */
Trajectory parseTum(const std::string& text, const std::string& source);

/** \brief Reads a TUM file (see parseTum()). \throws IOError (unreadable), DataError (bad line) */
Trajectory readTum(const std::string& path);

/** \brief TUM text of t: stamps in their shortest exact form, translations and quaternions with 9 decimals,
  * quaternions with qw >= 0.
  */
std::string formatTum(const Trajectory& t);

/** \brief Writes formatTum(t) through writeOutput() (no partial file on failure). \throws IOError */
void writeTum(const std::string& path, const Trajectory& t);

/** \brief Every pose in the frame of the first one: pose_k' = pose_0^-1 pose_k (so pose_0' is the identity);
  * stamps and lines are kept. Empty in, empty out.
  */
Trajectory relativeToFirst(const Trajectory& t);

/** \brief Whether the pose's z axis is the frame's z axis within tolerance [rad] (a scanner standing upright,
  * turned about z only).
  */
bool isUpright(const Eigen::Isometry3d& pose, double tolerance_rad);

/** \brief Heading of a pose: the angle of its x axis in the frame's x-y plane [rad], in (-pi, pi]. */
double headingOf(const Eigen::Isometry3d& pose);

/** \brief Drift of simulated odometry, per step between two consecutive poses. */
struct OdometryNoise
{
  double translation_fraction = 0.03; ///< sigma of the x and y error of a step, per metre of the step [m/m]
  double yaw_sigma_deg = 1.0;         ///< sigma of the heading error of a step [deg]

  /** \throws std::invalid_argument naming roomscan::OdometryNoise::<field> */
  void validate() const;
};

/** \brief Odometry of a ground robot that moved along truth: the relative motion of every step
  * (truth_{k-1}^-1 truth_k) gets Gaussian noise, x and y of its translation (in the frame of pose k-1) with sigma
  * translation_fraction * step length, its heading (a rotation about z applied before the step's own rotation)
  * with sigma yaw_sigma_deg; z and tilt stay exact. The noisy steps are composed from the identity, so pose 0 is the
  * identity, as in relativeToFirst(truth); with zero noise the result equals relativeToFirst(truth) up to the
  * rounding of the composition. Stamps and lines are kept.
  * Deterministic: the same seed gives the same drift on any platform (own generator, no std:: distributions).
  * \throws std::invalid_argument for bad noise
  */
Trajectory simulateOdometry(const Trajectory& truth, const OdometryNoise& noise, std::uint64_t seed);

/** \brief Noise seed of sweep k of a run seeded with seed (a hash of both): sweeps differ, runs repeat. */
std::uint64_t sweepSeed(std::uint64_t seed, std::uint64_t k);

} // namespace roomscan
