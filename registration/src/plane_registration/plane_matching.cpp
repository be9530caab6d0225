// SPDX-License-Identifier: BSD-3-Clause
#include "plane_matching.h"

#include "closed_form.h"

#include <roomscan/polygon2d.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace roomscan {
namespace plane_registration {

namespace {

constexpr double kDeg = M_PI / 180.0;

} // namespace

std::vector<CandidatePair>
candidatePairs(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
               const PlaneRegistrationParams& params, const std::optional<Eigen::Isometry3d>& guess)
{
  const double min_cos = std::cos(std::min(M_PI, (params.angle_tolerance_deg + params.window_rotation_deg) * kDeg));
  const double max_offset = params.offset_tolerance + params.window_translation;
  std::vector<CandidatePair> out;
  for (int s = 0; s < static_cast<int>(source.size()); ++s) {
    for (int t = 0; t < static_cast<int>(target.size()); ++t) {
      const double small = std::min(source[s].area, target[t].area);
      const double large = std::max(source[s].area, target[t].area);
      if (large > params.max_area_ratio * small)
        continue;
      if (guess) {
        const Eigen::Vector3d n = guess->linear() * source[s].normal;
        const double d = source[s].d + n.dot(guess->translation());
        if (n.dot(target[t].normal) < min_cos || std::abs(d - target[t].d) > max_offset)
          continue;
      }
      out.push_back({s, t, small});
    }
  }
  return out;
}

namespace {

/** True when an edge normal of the convex polygon q (nq vertices) separates it from r (the separating axis theorem,
  * one side). */
bool
separates(const Eigen::Vector2d* q, std::size_t nq, const Eigen::Vector2d* r, std::size_t nr)
{
  for (std::size_t k = 0; k < nq; ++k) {
    const Eigen::Vector2d e = q[(k + 1) % nq] - q[k];
    const Eigen::Vector2d axis(-e.y(), e.x());
    double q_lo = 1e300, q_hi = -1e300, r_lo = 1e300, r_hi = -1e300;
    for (std::size_t j = 0; j < nq; ++j) {
      q_lo = std::min(q_lo, axis.dot(q[j]));
      q_hi = std::max(q_hi, axis.dot(q[j]));
    }
    for (std::size_t j = 0; j < nr; ++j) {
      r_lo = std::min(r_lo, axis.dot(r[j]));
      r_hi = std::max(r_hi, axis.dot(r[j]));
    }
    if (q_hi < r_lo || r_hi < q_lo)
      return true;
  }
  return false;
}

/** True when p lies inside the convex counter-clockwise polygon q (or on its border). */
bool
inside(const Eigen::Vector2d* q, std::size_t n, const Eigen::Vector2d& p)
{
  if (n < 3)
    return false;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d e = q[(k + 1) % n] - q[k];
    const Eigen::Vector2d r = p - q[k];
    if (e.x() * r.y() - e.y() * r.x() < 0.0)
      return false;
  }
  return true;
}

/** Distance between two convex polygons (vertices in order), 0 when they overlap. */
double
convexDistance(const Eigen::Vector2d* a, std::size_t na, const Eigen::Vector2d* b, std::size_t nb)
{
  if (na == 0 || nb == 0)
    return 0.0;
  if (!separates(a, na, b, nb) && !separates(b, nb, a, na))
    return 0.0;
  double d = 1e300;
  for (std::size_t i = 0; i < na; ++i)
    for (std::size_t k = 0; k < nb; ++k)
      d = std::min(d, segmentDistance(a[i], b[k], b[(k + 1) % nb]));
  for (std::size_t i = 0; i < nb; ++i)
    for (std::size_t k = 0; k < na; ++k)
      d = std::min(d, segmentDistance(b[i], a[k], a[(k + 1) % na]));
  return d;
}

} // namespace

double
outlineGap(const PlaneObservation& source, const PlaneObservation& target, const Eigen::Isometry3d& pose,
           double stop_beyond)
{
  // Quick answers first: bounding circles apart, or the source centroid (inside its hull) inside the target's hull.
  const Eigen::Vector3d c = pose * source.centroid - target.centroid;
  const Eigen::Vector2d centre(c.dot(target.u), c.dot(target.v));
  const double apart = centre.norm() - source.radius - target.radius;
  if (apart > stop_beyond)
    return apart; // the gap is at least this
  if (inside(target.hull.data(), target.hull.size(), centre))
    return 0.0;
  // A reflection cannot occur (both frames are right-handed and the normals agree), so the order stays convex.
  std::array<Eigen::Vector2d, kMaxHullVertices> moved;
  const std::size_t n = std::min(source.hull.size(), kMaxHullVertices);
  const Eigen::Matrix3d r = pose.linear();
  const Eigen::Vector3d ru = r * source.u, rv = r * source.v;
  const Eigen::Vector2d u2(ru.dot(target.u), ru.dot(target.v)), v2(rv.dot(target.u), rv.dot(target.v));
  for (std::size_t k = 0; k < n; ++k)
    moved[k] = centre + source.hull[k].x() * u2 + source.hull[k].y() * v2;
  if (inside(moved.data(), n, Eigen::Vector2d::Zero()))
    return 0.0;
  return convexDistance(moved.data(), n, target.hull.data(), target.hull.size());
}

Matching
matchPlanes(const std::vector<PlaneObservation>& source, const std::vector<PlaneObservation>& target,
            const std::vector<CandidatePair>& candidates, const Eigen::Isometry3d& pose,
            const PlaneRegistrationParams& params, double source_area, double target_area, bool check_outlines)
{
  const double cos_tol = std::cos(params.angle_tolerance_deg * kDeg);
  Matching m;
  std::vector<char> source_used(source.size(), 0), target_used(target.size(), 0);
  double source_matched = 0.0, target_matched = 0.0;
  for (const CandidatePair& c : candidates) {
    const PlaneObservation& s = source[c.s];
    const PlaneObservation& t = target[c.t];
    const Eigen::Vector3d n = pose.linear() * s.normal;
    if (n.dot(t.normal) < cos_tol || std::abs(s.d + n.dot(pose.translation()) - t.d) > params.offset_tolerance ||
        (check_outlines && outlineGap(s, t, pose, params.max_outline_gap) > params.max_outline_gap))
      continue;
    m.pairs.emplace_back(c.s, c.t);
    if (!source_used[c.s]) {
      source_used[c.s] = 1;
      source_matched += s.area;
    }
    if (!target_used[c.t]) {
      target_used[c.t] = 1;
      target_matched += t.area;
    }
  }
  m.score = source_matched + target_matched;
  m.explained = std::min(source_matched / std::max(source_area, 1e-12), target_matched / std::max(target_area, 1e-12));
  return m;
}

} // namespace plane_registration
} // namespace roomscan
