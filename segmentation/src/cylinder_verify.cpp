// SPDX-License-Identifier: BSD-3-Clause
// Cylinder stage 4: reject fits that are planes, edges or corners seen as a piece of a circle, sloping strips,
// tilted axes, and foliage (a surface the sensor sees through).
#include "cylinders/stages.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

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

/** Whether the best two lines leave a deviation from the cross-section that the circle (its rms) does not, of at
  * least min_roundness [m]: at high noise the rms ratio of a round arc nears 1, while the deviation its lines leave
  * stays. The lines fit a plane or a corner about as well as a circle does, and leave next to none there. */
bool
roundAllTheSame(double rms, double line_rms, double min_roundness)
{
  return min_roundness > 0.0 && line_rms * line_rms - rms * rms >= min_roundness * min_roundness;
}

/** Points of `searched` inside the fit's surface (nearer the axis than radius - 2 inlier distances), between its
  * lowest and highest inlier [lo, hi] (along the axis from its point) less a margin (a lid or a floor inside an open
  * bin lies at the ends), per inlier. */
double
insideRatio(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& searched, const CylinderFit& fit,
            float lo, float hi, float inlier_distance)
{
  const CylinderModel& m = fit.model;
  const float margin = 2.0f * inlier_distance;
  const float inner = m.radius - margin;
  if (inner <= 0.0f || hi - lo <= 2.0f * margin)
    return 0.0;
  std::size_t inside = 0;
  for (const int i : searched) {
    const Eigen::Vector3f v = points[i] - m.point;
    const float t = v.dot(m.axis);
    if (t > lo + margin && t < hi - margin && (v - t * m.axis).squaredNorm() < inner * inner)
      ++inside;
  }
  return static_cast<double>(inside) / static_cast<double>(fit.inliers.size());
}

/** The least-squares slope of y against x over weighted samples. */
struct SlopeFit
{
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;

  void add(double x, double y, double w = 1.0)
  {
    n += w;
    sx += w * x;
    sy += w * y;
    sxx += w * x * x;
    sxy += w * x * y;
  }
  /** NaN when the x do not spread. */
  double slope() const
  {
    const double spread = n * sxx - sx * sx;
    return spread > 0.0 ? (n * sxy - sx * sy) / spread : std::numeric_limits<double>::quiet_NaN();
  }
};

/** Whether the inliers' height drifts along the arc by more than the height they cover: the mid-height of each of
  * the arc's bins (those holding at least 3 inliers) against the bin, a least-squares line weighted by the count,
  * its rise over the arc against the mean height of the bins. An upright surface keeps its height all around even
  * where something hides part of it; a strip sloping across the axis does not. */
bool
slopesAcrossTheArc(const std::array<double, kArcBins>& bottom, const std::array<double, kArcBins>& top,
                   const std::array<int, kArcBins>& count)
{
  SlopeFit fit;
  double band = 0;
  int first = kArcBins, last = -1;
  for (int b = 0; b < kArcBins; ++b)
    if (count[b] >= 3) {
      fit.add(b, 0.5 * (bottom[b] + top[b]), count[b]);
      band += count[b] * (top[b] - bottom[b]);
      first = std::min(first, b);
      last = std::max(last, b);
    }
  const double slope = fit.slope(); // [m per bin]
  if (last <= first || std::isnan(slope))
    return false;
  return std::abs(slope) * (last - first + 1) > band / fit.n;
}

/** How the inliers' normals turn with their angle around the axis: the least-squares slope of the normal's angle
  * (in the cross-section, turned outwards) against the point's, both about the arc's middle. A cylinder's normals
  * turn with the arc (1); a plane's stay fixed (0), so a flat strip whose ends bend away, which a circle fits better
  * than two lines, is told apart. NaN when fewer than 10 inliers have a normal. */
double
normalTurn(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
           const CylinderFit& fit, const Eigen::Vector3f& e1, const Eigen::Vector3f& e2, double middle)
{
  const Eigen::Vector2d centre(fit.model.point.dot(e1), fit.model.point.dot(e2));
  const auto about = [middle](double angle) { return std::remainder(angle - middle, 2.0 * M_PI); };
  SlopeFit turn;
  for (const int i : fit.inliers) {
    if (!normals[i].allFinite())
      continue;
    const Eigen::Vector2d radial = Eigen::Vector2d(points[i].dot(e1), points[i].dot(e2)) - centre;
    Eigen::Vector2d normal(normals[i].dot(e1), normals[i].dot(e2));
    if (normal.dot(radial) < 0.0)
      normal = -normal;
    turn.add(about(std::atan2(radial.y(), radial.x())), about(std::atan2(normal.y(), normal.x())));
  }
  return turn.n < 10 ? std::numeric_limits<double>::quiet_NaN() : turn.slope();
}

} // namespace

Verification
verifyCylinder(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
               const std::vector<int>& searched, const CylinderFit& fit, const CylinderParams& params)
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
  if (!params.up.isZero() && std::abs(fit.model.axis.dot(params.up.normalized())) <
                               std::cos(params.max_axis_tilt_deg * static_cast<float>(M_PI) / 180.0f) - 1e-6f) {
    v.reason = "axis tilted from up";
    v.no_cylinder_surface = true;
    return v;
  }
  // Cross-section in the axis' basis, about the axis, sorted by angle.
  Eigen::Vector3f e1, e2;
  orthonormalBasis(fit.model.axis, e1, e2);
  const Eigen::Vector2d centre(fit.model.point.dot(e1), fit.model.point.dot(e2));
  struct Polar
  {
    double angle;
    Eigen::Vector2d q;
    double height; ///< along the axis from its point [m]
  };
  std::vector<Polar> polar;
  polar.reserve(fit.inliers.size());
  for (const int i : fit.inliers) {
    const Eigen::Vector2d q(points[i].dot(e1), points[i].dot(e2));
    polar.push_back({std::atan2(q.y() - centre.y(), q.x() - centre.x()), q,
                     static_cast<double>((points[i] - fit.model.point).dot(fit.model.axis))});
  }
  std::sort(polar.begin(), polar.end(), [](const Polar& a, const Polar& b) { return a.angle < b.angle; });
  // The arc is the circle minus its largest gap between angularly adjacent inliers.
  std::size_t gap_end = 0;
  double gap = 2.0 * M_PI - (polar.back().angle - polar.front().angle);
  for (std::size_t k = 1; k < polar.size(); ++k)
    if (polar[k].angle - polar[k - 1].angle > gap) {
      gap = polar[k].angle - polar[k - 1].angle;
      gap_end = k;
    }
  const double arc = 2.0 * M_PI - gap;
  v.arc_deg = static_cast<float>(arc * 180.0 / M_PI);
  const double start = polar[gap_end].angle;
  std::array<int, kArcBins> count{};
  std::array<double, kArcBins> bottom, top;
  bottom.fill(INFINITY);
  top.fill(-INFINITY);
  std::vector<Eigen::Vector2d> sorted;
  sorted.reserve(polar.size());
  for (std::size_t k = 0; k < polar.size(); ++k) {
    const Polar& p = polar[(gap_end + k) % polar.size()];
    const double along = std::fmod(p.angle - start + 4.0 * M_PI, 2.0 * M_PI);
    const int bin = std::min(kArcBins - 1, static_cast<int>(along / std::max(arc, 1e-9) * kArcBins));
    ++count[bin];
    bottom[bin] = std::min(bottom[bin], p.height);
    top[bin] = std::max(top[bin], p.height);
    sorted.push_back(p.q);
  }
  v.fill = static_cast<float>(std::count_if(count.begin(), count.end(), [](int c) { return c > 0; })) / kArcBins;
  v.line_rms = static_cast<float>(bestLineRms(sorted));
  v.normal_turn = static_cast<float>(normalTurn(points, normals, fit, e1, e2, start + 0.5 * arc));
  // The inliers' height range: every inlier is in a bin (the heights are floats widened, so this is exact).
  const float lo = static_cast<float>(*std::min_element(bottom.begin(), bottom.end()));
  const float hi = static_cast<float>(*std::max_element(top.begin(), top.end()));
  // A short or broken arc, or one that lines fit, may be part of a cylinder that another fit finds whole; a surface
  // whose height drifts or that the sensor sees into is surely none (no_cylinder_surface).
  if (v.arc_deg < params.min_arc_deg)
    v.reason = "arc too short";
  else if (v.fill < params.min_arc_fill)
    v.reason = "gaps in the arc";
  else if (!(fit.rms < params.max_line_rms_ratio * v.line_rms) &&
           !roundAllTheSame(fit.rms, v.line_rms, params.min_roundness))
    v.reason = "two lines fit as well";
  else if (params.min_normal_turn > 0.0f && v.normal_turn < params.min_normal_turn) // (NaN: too few to tell)
    v.reason = "normals do not turn with the arc";
  else if (slopesAcrossTheArc(bottom, top, count)) {
    v.reason = "height drifts along the arc";
    v.no_cylinder_surface = true;
  } else if (insideRatio(points, searched, fit, lo, hi, params.inlier_distance) > params.max_inside_ratio) {
    v.reason = "points inside the surface";
    v.no_cylinder_surface = true;
  } else
    v.accepted = true;
  return v;
}

} // namespace roomscan::cylinders
