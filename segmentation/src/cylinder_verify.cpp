// SPDX-License-Identifier: BSD-3-Clause
// Cylinder stage 4: reject fits that are planes, edges or corners seen as a piece of a circle.
#include "cylinders/stages.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>

namespace roomscan::cylinders {

namespace {

constexpr int kArcBins = 12;

/** Sum of squared distances of 2D points [first, last) to their total-least-squares line. */
double
lineSquares(const std::vector<Eigen::Vector2d>& q, std::size_t first, std::size_t last)
{
  if (last - first < 2)
    return 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t k = first; k < last; ++k)
    mean += q[k];
  mean /= static_cast<double>(last - first);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (std::size_t k = first; k < last; ++k)
    cov += (q[k] - mean) * (q[k] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov, Eigen::EigenvaluesOnly);
  return std::max(0.0, eig.eigenvalues()[0]);
}

/** The rms of the best fit of the cross-section (sorted by angle) by one line or two lines split at a decile:
  * what a plane or a corner would leave. */
double
bestLineRms(const std::vector<Eigen::Vector2d>& sorted)
{
  const std::size_t n = sorted.size();
  double best = lineSquares(sorted, 0, n);
  for (int decile = 1; decile < 10; ++decile) {
    const std::size_t split = n * decile / 10;
    best = std::min(best, lineSquares(sorted, 0, split) + lineSquares(sorted, split, n));
  }
  return std::sqrt(best / static_cast<double>(n));
}

} // namespace

Verification
verifyCylinder(const std::vector<Eigen::Vector3f>& points, const CylinderFit& fit, const CylinderParams& params)
{
  Verification v;
  if (!fit.found || static_cast<int>(fit.inliers.size()) < params.min_points) {
    v.reason = "too few inliers";
    return v;
  }
  if (fit.model.radius < params.min_radius || fit.model.radius > params.max_radius) {
    v.reason = "radius out of range";
    return v;
  }
  // Cross-section in the axis' basis, about the axis, sorted by angle.
  Eigen::Vector3f e1, e2;
  orthonormalBasis(fit.model.axis, e1, e2);
  const Eigen::Vector2d centre(fit.model.point.dot(e1), fit.model.point.dot(e2));
  std::vector<std::pair<double, Eigen::Vector2d>> polar;
  polar.reserve(fit.inliers.size());
  for (const int i : fit.inliers) {
    const Eigen::Vector2d q(points[i].dot(e1), points[i].dot(e2));
    polar.emplace_back(std::atan2(q.y() - centre.y(), q.x() - centre.x()), q);
  }
  std::sort(polar.begin(), polar.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // The arc is the circle minus its largest gap between angularly adjacent inliers.
  std::size_t gap_end = 0;
  double gap = 2.0 * M_PI - (polar.back().first - polar.front().first);
  for (std::size_t k = 1; k < polar.size(); ++k)
    if (polar[k].first - polar[k - 1].first > gap) {
      gap = polar[k].first - polar[k - 1].first;
      gap_end = k;
    }
  const double arc = 2.0 * M_PI - gap;
  v.arc_deg = static_cast<float>(arc * 180.0 / M_PI);
  const double start = polar[gap_end].first;
  std::array<bool, kArcBins> occupied{};
  std::vector<Eigen::Vector2d> sorted;
  sorted.reserve(polar.size());
  for (std::size_t k = 0; k < polar.size(); ++k) {
    const auto& [angle, q] = polar[(gap_end + k) % polar.size()];
    const double along = std::fmod(angle - start + 4.0 * M_PI, 2.0 * M_PI);
    occupied[std::min(kArcBins - 1, static_cast<int>(along / std::max(arc, 1e-9) * kArcBins))] = true;
    sorted.push_back(q);
  }
  v.fill = static_cast<float>(std::count(occupied.begin(), occupied.end(), true)) / kArcBins;
  v.line_rms = static_cast<float>(bestLineRms(sorted));
  if (v.arc_deg < params.min_arc_deg)
    v.reason = "arc too short";
  else if (v.fill < params.min_arc_fill)
    v.reason = "gaps in the arc";
  else if (!(fit.rms < params.max_line_rms_ratio * v.line_rms))
    v.reason = "two lines fit as well";
  else
    v.accepted = true;
  return v;
}

} // namespace roomscan::cylinders
