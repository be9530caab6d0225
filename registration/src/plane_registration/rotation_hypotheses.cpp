// SPDX-License-Identifier: BSD-3-Clause
#include "rotation_hypotheses.h"

#include "closed_form.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace roomscan {
namespace plane_registration {

namespace {

constexpr double kDeg = M_PI / 180.0;

/** Indices of the `count` largest planes (ties: lower index), as a membership mask. */
std::vector<char>
largest(const std::vector<PlaneObservation>& planes, int count)
{
  std::vector<int> order(planes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return planes[a].area > planes[b].area; });
  std::vector<char> mask(planes.size(), 0);
  for (int k = 0; k < std::min<int>(count, static_cast<int>(order.size())); ++k)
    mask[order[k]] = 1;
  return mask;
}

/** The rotation mapping source normals a, b onto target normals a, b: the frames of their bisector, their difference
  * and the cross product (symmetric in a and b, exact when the two angles agree; no SVD, which matters at thousands
  * of hypotheses). */
Eigen::Matrix3d
rotationOfTwoPairs(const Eigen::Vector3d& sa, const Eigen::Vector3d& sb, const Eigen::Vector3d& ta,
                   const Eigen::Vector3d& tb)
{
  auto frame = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Eigen::Matrix3d f;
    f.col(0) = (a + b).normalized();
    f.col(1) = (a - b).normalized();
    f.col(2) = f.col(0).cross(f.col(1));
    return f;
  };
  return frame(ta, tb) * frame(sa, sb).transpose();
}

double
scoreRotation(const std::vector<CandidatePair>& agreeing)
{
  double score = 0.0;
  for (std::size_t k = 0; k < agreeing.size();) {
    double best = 0.0;
    const int s = agreeing[k].s;
    for (; k < agreeing.size() && agreeing[k].s == s; ++k)
      best = std::max(best, agreeing[k].weight);
    score += best;
  }
  return score;
}

} // namespace

std::vector<CandidatePair>
agreeingPairs(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
              const std::vector<CandidatePair>& candidates, const Eigen::Matrix3d& rotation, double angle_tolerance)
{
  const double cos_tol = std::cos(angle_tolerance);
  std::vector<CandidatePair> out;
  for (const auto& c : candidates)
    if ((rotation * source[c.s].normal).dot(target[c.t].normal) >= cos_tol)
      out.push_back(c);
  return out;
}

std::vector<RotationHypothesis>
rotationHypotheses(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
                   const std::vector<CandidatePair>& candidates, const PlaneRegistrationParams& params,
                   const std::optional<Eigen::Isometry3d>& guess)
{
  const std::vector<char> big_s = largest(source, params.hypothesis_planes);
  const std::vector<char> big_t = largest(target, params.hypothesis_planes);
  std::vector<CandidatePair> generators;
  for (const auto& c : candidates)
    if (big_s[c.s] && big_t[c.t])
      generators.push_back(c);
  const double tol = params.angle_tolerance_deg * kDeg;
  const double max_parallel_cos = std::cos(params.min_pair_angle_deg * kDeg);
  const double min_up_cos = std::cos(params.max_tilt_deg * kDeg);
  std::vector<Eigen::Matrix3d> rotations;
  for (std::size_t i = 0; i < generators.size(); ++i) {
    const CandidatePair& a = generators[i];
    for (std::size_t j = i + 1; j < generators.size(); ++j) {
      const CandidatePair& b = generators[j];
      if (a.s == b.s || a.t == b.t)
        continue;
      const double cs = source[a.s].normal.dot(source[b.s].normal);
      const double ct = target[a.t].normal.dot(target[b.t].normal);
      if (std::abs(cs) > max_parallel_cos || std::abs(std::acos(cs) - std::acos(ct)) > 2.0 * tol)
        continue;
      const Eigen::Matrix3d r =
        rotationOfTwoPairs(source[a.s].normal, source[b.s].normal, target[a.t].normal, target[b.t].normal);
      if (guess && rotationAngle(r, guess->linear()) > params.window_rotation_deg * kDeg)
        continue;
      if (!guess && (r * params.up).dot(params.up) < min_up_cos)
        continue;
      const bool known = std::any_of(rotations.begin(), rotations.end(),
                                     [&](const Eigen::Matrix3d& q) { return rotationAngle(q, r) < 0.5 * tol; });
      if (!known)
        rotations.push_back(r);
    }
  }
  std::vector<RotationHypothesis> out;
  out.reserve(rotations.size());
  for (const auto& r : rotations) {
    RotationHypothesis h;
    h.rotation = r;
    h.agreeing = agreeingPairs(source, target, candidates, r, tol);
    h.score = scoreRotation(h.agreeing);
    out.push_back(std::move(h));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const RotationHypothesis& a, const RotationHypothesis& b) { return a.score > b.score; });
  if (static_cast<int>(out.size()) > params.max_hypotheses)
    out.resize(params.max_hypotheses);
  return out;
}

} // namespace plane_registration
} // namespace roomscan
