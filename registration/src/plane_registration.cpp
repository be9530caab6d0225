// SPDX-License-Identifier: BSD-3-Clause
// registerPlanes: the orchestrator of the stages in plane_registration/, and PlaneRegistrationParams::validate.
#include <roomscan/registration/plane_registration.h>

#include "plane_registration/closed_form.h"
#include "plane_registration/constraints.h"
#include "plane_registration/plane_matching.h"
#include "plane_registration/plane_observation.h"
#include "plane_registration/pose_search.h"
#include "plane_registration/refinement.h"
#include "plane_registration/rotation_hypotheses.h"

#include <roomscan/exceptions.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace roomscan {

namespace {

using namespace plane_registration;

/** validate()'s check of one field (requireValid with this struct's name). */
void
require(bool ok, const char* field, double value, const char* valid)
{
  requireValid(ok, "roomscan::PlaneRegistrationParams::validate", field, value, valid);
}

double
totalArea(const std::vector<PlaneObservation>& planes)
{
  return std::accumulate(planes.begin(), planes.end(), 0.0,
                         [](double sum, const PlaneObservation& p) { return sum + p.area; });
}

std::string
vectorText(const Eigen::Vector3d& v)
{
  std::ostringstream s;
  s.precision(3);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

/** A failed result: the reason, and the guess (identity without one) as the pose, never a pose the planes do not
  * support; the counters and matches stay for diagnosis. */
PlaneRegistrationResult
failure(PlaneRegistrationResult r, const std::string& reason, const std::optional<Eigen::Isometry3d>& guess)
{
  r.converged = false;
  r.pose = guess ? *guess : Eigen::Isometry3d::Identity();
  r.reason = reason;
  return r;
}

/** Empty or degenerate input: the reason, or "" when the planes can be registered. */
std::string
inputProblem(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
             const PlaneRegistrationParams& params, bool has_guess)
{
  const char* names[2] = {"source", "target"};
  const std::vector<PlaneObservation>* sides[2] = {&source, &target};
  for (int k = 0; k < 2; ++k) {
    if (sides[k]->empty()) {
      std::ostringstream s;
      s << "no planes in the " << names[k] << " sweep (empty, all NaN, or every plane below " << params.min_plane_points
        << " points / " << params.min_plane_area << " m^2)";
      return s.str();
    }
    const int directions = countDirections(*sides[k], params.min_pair_angle_deg * M_PI / 180.0);
    const int needed = has_guess ? 2 : 3;
    if (directions < needed)
      return std::string("too few non-parallel planes in the ") + names[k] + " sweep: its planes span " +
             std::to_string(directions) + " direction(s), " + std::to_string(needed) + " are needed" +
             (has_guess ? "" : " without a guess");
  }
  return "";
}

/** Refines, finds the directions the planes leave open, and when there are any refines again with them pinned to
  * the prior: the planes' scant information there (normals tilted by noise) would otherwise move the pose at will. */
Refinement
refineWithinConstraints(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
                        const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& start,
                        const Eigen::Isometry3d& prior, const PlaneRegistrationParams& params, Constraints& constraints)
{
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  const double weak = 1.0 / (params.unconstrained_sigma * params.unconstrained_sigma);
  Refinement r = refinePose(source, target, pairs, start, prior, weak * Matrix6d::Identity(), params.refine_iterations,
                            params.covariance_inflation);
  constraints = analyseConstraints(r.information, params);
  if (constraints.free_rotation.empty() && constraints.free_translation.empty())
    return r;
  // Strong enough to dominate what the data say along a free direction (below the threshold), weak enough to keep
  // the normal equations well conditioned.
  Matrix6d pin = weak * Matrix6d::Identity();
  const double strong = 1e3 * std::max(params.translation_information_min, params.rotation_information_min);
  auto add = [&](const Eigen::Vector3d& dir, int first) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e.segment<3>(first) = dir;
    pin += strong * e * e.transpose();
  };
  for (const auto& d : constraints.free_rotation)
    add(d, 0);
  for (const auto& d : constraints.free_translation)
    add(d, 3);
  return refinePose(source, target, pairs, start, prior, pin, params.refine_iterations, params.covariance_inflation);
}

} // namespace

void
PlaneRegistrationParams::validate() const
{
  require(angle_tolerance_deg > 0 && angle_tolerance_deg < 45, "angle_tolerance_deg", angle_tolerance_deg,
          "in (0, 45) deg");
  require(offset_tolerance > 0, "offset_tolerance", offset_tolerance, "> 0 m");
  require(max_outline_gap >= 0, "max_outline_gap", max_outline_gap, ">= 0 m");
  require(min_plane_points >= 3, "min_plane_points", min_plane_points, ">= 3");
  require(min_plane_area >= 0, "min_plane_area", min_plane_area, ">= 0 m^2");
  require(max_area_ratio >= 1, "max_area_ratio", max_area_ratio, ">= 1");
  require(hypothesis_planes >= 2, "hypothesis_planes", hypothesis_planes, ">= 2");
  require(max_hypotheses >= 1, "max_hypotheses", max_hypotheses, ">= 1");
  require(min_pair_angle_deg > 0 && min_pair_angle_deg < 90, "min_pair_angle_deg", min_pair_angle_deg,
          "in (0, 90) deg");
  require(min_explained > 0 && min_explained <= 1, "min_explained", min_explained, "in (0, 1]");
  require(min_explained_with_guess > 0 && min_explained_with_guess <= 1, "min_explained_with_guess",
          min_explained_with_guess, "in (0, 1]");
  require(min_matched >= 2, "min_matched", min_matched, ">= 2");
  require(min_matched_with_guess >= 2, "min_matched_with_guess", min_matched_with_guess, ">= 2");
  require(refine_iterations >= 0, "refine_iterations", refine_iterations, ">= 0");
  require(translation_information_min > 0, "translation_information_min", translation_information_min, "> 0 1/m^2");
  require(rotation_information_min > 0, "rotation_information_min", rotation_information_min, "> 0 1/rad^2");
  require(window_rotation_deg > 0 && window_rotation_deg <= 180, "window_rotation_deg", window_rotation_deg,
          "in (0, 180] deg");
  require(max_tilt_deg > 0 && max_tilt_deg <= 180, "max_tilt_deg", max_tilt_deg, "in (0, 180] deg");
  require(up.allFinite() && std::abs(up.norm() - 1.0) < 1e-6, "|up|", up.norm(), "1 (a finite unit vector)");
  require(window_translation > 0, "window_translation", window_translation, "> 0 m");
  require(window_height > 0, "window_height", window_height, "> 0 m (infinite: no limit)");
  require(unconstrained_sigma > 0, "unconstrained_sigma", unconstrained_sigma, "> 0");
  require(rival_translation > 0, "rival_translation", rival_translation, "> 0 m");
  require(rival_rotation_deg > 0 && rival_rotation_deg <= 180, "rival_rotation_deg", rival_rotation_deg,
          "in (0, 180] deg");
  require(covariance_inflation >= 1, "covariance_inflation", covariance_inflation, ">= 1");
}

bool
anotherPlace(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const PlaneRegistrationParams& params)
{
  return (a.translation() - b.translation()).norm() > params.rival_translation ||
         Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() > params.rival_rotation_deg * M_PI / 180.0;
}

PlaneRegistrationResult
registerPlanes(const std::vector<Plane>& source_planes, const std::vector<Plane>& target_planes,
               const PlaneRegistrationParams& params, const std::optional<Eigen::Isometry3d>& guess)
{
  params.validate();
  PlaneRegistrationResult result;
  if (guess)
    result.pose = *guess;
  const auto source = observePlanes(source_planes, params);
  const auto target = observePlanes(target_planes, params);
  if (const std::string problem = inputProblem(source, target, params, guess.has_value()); !problem.empty())
    return failure(result, problem, guess);

  // Hypotheses: rotations from two pairs, translations from a third, the pose explaining most area wins.
  const double source_area = totalArea(source), target_area = totalArea(target);
  const auto candidates = candidatePairs(source, target, params, guess);
  const auto rotations = rotationHypotheses(source, target, candidates, params, guess);
  const PoseSearch search = searchPoses(source, target, rotations, params, guess, source_area, target_area);
  result.hypotheses = search.hypotheses;
  result.rotations = search.rotations;
  result.rival_score = search.rival_score;
  result.rival_pose = search.rival_pose;
  if (!search.found)
    return failure(result,
                   "no motion maps two non-parallel pairs of planes onto each other" +
                     std::string(guess ? " within the search window of the guess" : ""),
                   guess);

  // Refinement on the matches, then once more on the matches of the refined pose.
  const Eigen::Isometry3d prior = guess ? *guess : search.pose;
  Matching matching = search.matching;
  Refinement refined;
  refined.pose = search.pose;
  Constraints constraints;
  for (int round = 0; round < 2; ++round) {
    if (static_cast<int>(matching.pairs.size()) < 2)
      break;
    // refine_iterations = 0 keeps the closed form on (n, d) alone (what the refinement is measured against).
    const Eigen::Isometry3d start =
      params.refine_iterations > 0 ? refined.pose : closedFormPose(source, target, matching.pairs, prior.translation());
    refined = refineWithinConstraints(source, target, matching.pairs, start, prior, params, constraints);
    matching = matchPlanes(source, target, candidates, refined.pose, params, source_area, target_area);
  }
  result.pose = refined.pose;
  result.score = matching.score;
  result.explained = matching.explained;
  result.rms = refined.rms;
  for (const auto& [s, t] : matching.pairs)
    result.matched.emplace_back(source[s].id, target[t].id);
  result.inlier_pairs = static_cast<int>(result.matched.size());
  const int min_matched = guess ? params.min_matched_with_guess : params.min_matched;
  const double min_explained = guess ? params.min_explained_with_guess : params.min_explained;
  if (result.inlier_pairs < min_matched || matching.explained < min_explained) {
    std::ostringstream s;
    s.precision(2);
    s << "no hypothesis explains enough planes (best: " << result.inlier_pairs << " pairs, " << 100 * matching.explained
      << " % of the plane area; needed " << min_matched << " and " << 100 * min_explained
      << " %): the sweeps may show different places";
    return failure(result, s.str(), guess);
  }

  // Degeneracy: report what the planes leave open; without a guess nothing can fill it.
  result.covariance = constraints.covariance;
  result.unconstrained_rotation = constraints.free_rotation;
  result.unconstrained_translation = constraints.free_translation;
  if (!guess && !(constraints.free_rotation.empty() && constraints.free_translation.empty())) {
    std::string what;
    for (const auto& d : constraints.free_translation)
      what += " translation along " + vectorText(d);
    for (const auto& d : constraints.free_rotation)
      what += " rotation about " + vectorText(d);
    return failure(result, "the planes do not constrain the" + what + " and there is no guess to take it from", guess);
  }
  result.converged = true;
  return result;
}

} // namespace roomscan
