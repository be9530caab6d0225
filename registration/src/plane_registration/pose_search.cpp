// SPDX-License-Identifier: BSD-3-Clause
#include "pose_search.h"

#include "closed_form.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace roomscan {
namespace plane_registration {

namespace {

constexpr double kDeg = M_PI / 180.0;
// The prior only fills directions the generating pairs leave open.
constexpr double kPriorWeight = 1e-6;
// Translations closer than this are one hypothesis [m]: far below the offset tolerance.
constexpr double kSameTranslation = 0.005;
// Hypotheses whose score is checked with the outlines too.
constexpr int kFinalists = 8;

/** The agreeing pairs that generate translations: the `count` largest (ties: candidate order), and when their normals
  * span only two directions (floor and walls of a corridor), also the `count` largest across them: small transverse
  * faces (jambs, cabinet ends) are what fixes the third direction. */
std::vector<CandidatePair>
generators(const std::vector<PlaneObservation>& target, std::vector<CandidatePair> agreeing, int count,
           double min_angle)
{
  std::stable_sort(agreeing.begin(), agreeing.end(),
                   [](const CandidatePair& a, const CandidatePair& b) { return a.weight > b.weight; });
  if (static_cast<int>(agreeing.size()) <= count)
    return agreeing;
  std::vector<CandidatePair> out(agreeing.begin(), agreeing.begin() + count);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& c : out)
    scatter += target[c.t].normal * target[c.t].normal.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  if (eig.eigenvalues()[0] > std::pow(std::sin(min_angle), 2) || eig.eigenvalues()[1] < 1e-6)
    return out; // three directions already, or one only (then nothing helps)
  const Eigen::Vector3d across = eig.eigenvectors().col(0);
  int added = 0;
  for (std::size_t k = count; k < agreeing.size() && added < count; ++k)
    if (std::abs(target[agreeing[k].t].normal.dot(across)) >= std::sin(min_angle)) {
      out.push_back(agreeing[k]);
      ++added;
    }
  return out;
}

bool
distinct(const CandidatePair& a, const CandidatePair& b)
{
  return a.s != b.s && a.t != b.t;
}

/** Calls f(set) for every generating set of pairs: triples with independent normals, or, when there is none,
  * non-parallel pairs (the prior fixes the third direction). */
template<typename F>
void
forEachGeneratingSet(const std::vector<PlaneObservation>& target, const std::vector<CandidatePair>& g, double min_angle,
                     F&& f)
{
  const double min_det = std::pow(std::sin(min_angle), 2);
  bool any_triple = false;
  const std::size_t n = g.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!distinct(g[i], g[j]))
        continue;
      const Eigen::Vector3d c = target[g[i].t].normal.cross(target[g[j].t].normal);
      for (std::size_t k = j + 1; k < n; ++k) {
        if (!distinct(g[i], g[k]) || !distinct(g[j], g[k]) || std::abs(c.dot(target[g[k].t].normal)) < min_det)
          continue;
        any_triple = true;
        f(std::vector<CandidatePair>{g[i], g[j], g[k]});
      }
    }
  if (any_triple)
    return;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (distinct(g[i], g[j]) && target[g[i].t].normal.cross(target[g[j].t].normal).norm() >= std::sin(min_angle))
        f(std::vector<CandidatePair>{g[i], g[j]});
}

/** The translation of a generating set: n_t . t = d_t - d_s for its pairs, the prior along a direction two pairs
  * leave open. */
Eigen::Vector3d
translationOfSet(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
                 const std::vector<CandidatePair>& set, const Eigen::Vector3d& prior)
{
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> deltas, weights;
  for (const auto& c : set) {
    normals.push_back(target[c.t].normal);
    deltas.push_back(target[c.t].d - source[c.s].d);
    weights.push_back(1.0);
  }
  if (set.size() == 2) { // the direction two normals leave open comes from the prior alone
    normals.push_back(normals[0].cross(normals[1]).normalized());
    deltas.push_back(normals.back().dot(prior));
    weights.push_back(1.0);
  }
  return offsetTranslation(normals, deltas, weights, prior, kPriorWeight);
}

} // namespace

PoseSearch
searchPoses(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
            const std::vector<RotationHypothesis>& rotations, const PlaneRegistrationParams& params,
            const std::optional<Eigen::Isometry3d>& guess, double source_area, double target_area)
{
  // Pass 1 scores every hypothesis on normals and offsets alone (an upper bound of the full score); pass 2 adds the
  // outline test for the best few. The outlines cost most and rarely reorder more than the top hypotheses.
  struct Scored
  {
    double bound;
    int order;
    Eigen::Isometry3d pose;
    const RotationHypothesis* rotation;
  };
  std::vector<Scored> finalists; // the kFinalists highest bounds, by bound then order
  PoseSearch out;
  const Eigen::Vector3d prior = guess ? Eigen::Vector3d(guess->translation()) : Eigen::Vector3d::Zero();
  for (const RotationHypothesis& h : rotations) {
    ++out.rotations;
    std::vector<Eigen::Vector3d> scored;
    const auto g = generators(target, h.agreeing, params.hypothesis_planes + 2, params.min_pair_angle_deg * kDeg);
    forEachGeneratingSet(target, g, params.min_pair_angle_deg * kDeg, [&](const std::vector<CandidatePair>& set) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = h.rotation;
      pose.translation() = translationOfSet(source, target, set, prior);
      if (guess && ((pose.translation() - guess->translation()).norm() > params.window_translation ||
                    std::abs((pose.translation() - guess->translation()).dot(params.up)) > params.window_height))
        return;
      // Many sets give the same translation (the right one most often): score each translation once.
      for (const auto& t : scored)
        if ((t - pose.translation()).squaredNorm() < kSameTranslation * kSameTranslation)
          return;
      scored.push_back(pose.translation());
      const double bound = matchPlanes(source, target, h.agreeing, pose, params, source_area, target_area, false).score;
      const auto at =
        std::find_if(finalists.begin(), finalists.end(), [&](const Scored& e) { return bound > e.bound; });
      if (at - finalists.begin() < kFinalists) {
        finalists.insert(at, Scored{bound, out.hypotheses, pose, &h});
        if (static_cast<int>(finalists.size()) > kFinalists)
          finalists.pop_back();
      }
      ++out.hypotheses;
    });
  }
  // Pass 2 in enumeration order, so that ties go to the earlier hypothesis.
  std::sort(finalists.begin(), finalists.end(), [](const Scored& a, const Scored& b) { return a.order < b.order; });
  std::vector<double> scores;
  for (const Scored& e : finalists) {
    Matching m = matchPlanes(source, target, e.rotation->agreeing, e.pose, params, source_area, target_area);
    scores.push_back(m.score);
    if (!out.found || m.score > out.matching.score) {
      out.found = true;
      out.pose = e.pose;
      out.matching = std::move(m);
    }
  }
  for (std::size_t k = 0; k < finalists.size(); ++k) {
    const Eigen::Isometry3d& pose = finalists[k].pose;
    const bool distinct = anotherPlace(pose, out.pose, params);
    if (distinct && scores[k] > out.rival_score) {
      out.rival_score = scores[k];
      out.rival_pose = pose;
    }
  }
  return out;
}

} // namespace plane_registration
} // namespace roomscan
