// SPDX-License-Identifier: BSD-3-Clause
// Cylinder stage 3: RANSAC hypotheses within one cluster, then least-squares refits on the inliers.
#include "cylinders/stages.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <random>

namespace roomscan::cylinders {

namespace {

constexpr float kDeg = static_cast<float>(M_PI / 180.0);
constexpr std::size_t kScoreSample = 1500; ///< most points a hypothesis is scored on
constexpr int kMinIterations = 30;         ///< fewest hypotheses even when the first looks good

/** The inlier test on a point's radial offset from the axis (3D, or 2D in the axis' cross-section, where the
  * radial direction lies): near the surface, on the side that faces the sensor, its normal along the radius.
  * \return the point's distance to the surface when it is an inlier, else -1 */
template<typename Vector>
float
inlierOffset(const Vector& radial, const Vector& to_viewpoint, bool facing, const Vector& n, float radius,
             const InlierTest& test)
{
  const float dist = radial.norm();
  const float offset = std::abs(dist - radius);
  if (!(offset <= test.distance) || dist < 1e-6f)
    return -1.0f;
  if (facing && radial.dot(to_viewpoint) < 0.0f)
    return -1.0f; // the far side of the cylinder, which the sensor cannot see
  return !n.allFinite() || std::abs(n.dot(radial)) >= test.min_cos * dist ? offset : -1.0f;
}

/** How well a hypothesis explains the scored points: its inliers, and the MSAC cost (Torr & Zisserman 2000: each
  * inlier its squared distance to the surface, every other point the inlier distance squared), which of two circles
  * holding as many points prefers the one they hug. */
struct Score
{
  std::size_t inliers = 0;
  double cost = INFINITY;

  void add(float offset, float distance)
  {
    inliers += offset >= 0.0f ? 1 : 0;
    cost += offset >= 0.0f ? double(offset) * offset : double(distance) * distance;
  }
};

/** inlierOffset of point p (normal n) about model, in 3D. */
float
offsetFrom(const CylinderModel& model, const Eigen::Vector3f& p, const Eigen::Vector3f& n, const InlierTest& test)
{
  const Eigen::Vector3f v = p - model.point;
  return inlierOffset<Eigen::Vector3f>(v - v.dot(model.axis) * model.axis, test.viewpoint - p,
                                       test.viewpoint.allFinite(), n, model.radius, test);
}

/** Circle through three 2D points, false when they are (nearly) collinear. */
bool
circleThrough(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c, Eigen::Vector2f& centre,
              float& radius)
{
  const Eigen::Vector2f ab = b - a, ac = c - a;
  const float det = 2.0f * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(det) < 1e-6f)
    return false;
  const float ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Eigen::Vector2f offset((ac.y() * ab2 - ab.y() * ac2) / det, (ab.x() * ac2 - ac.x() * ab2) / det);
  centre = a + offset;
  radius = offset.norm();
  return true;
}

/** A hypothesis for an axis along fixed_axis: the circle through three random candidates' cross-sections. Only
  * when the three are inliers of it (normals along the radius, facing the sensor) is it scored: a random circle
  * through clutter or a plane's remnant rarely is, and the test costs three points instead of the sample's. */
bool
hypothesisOnAxis(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                 const std::vector<int>& candidates, const Eigen::Vector3f& axis, const InlierTest& test,
                 std::mt19937_64& rng, CylinderModel& model)
{
  const std::size_t n = candidates.size();
  const int i = candidates[rng() % n], j = candidates[rng() % n], k = candidates[rng() % n];
  if (i == j || j == k || i == k)
    return false;
  Eigen::Vector3f e1, e2;
  orthonormalBasis(axis, e1, e2);
  const auto flat = [&](int m) { return Eigen::Vector2f(points[m].dot(e1), points[m].dot(e2)); };
  Eigen::Vector2f c;
  float r = 0.0f;
  if (!circleThrough(flat(i), flat(j), flat(k), c, r))
    return false;
  model.axis = axis;
  model.point = e1 * c.x() + e2 * c.y();
  model.radius = r;
  return isInlier(model, points[i], normals[i], test) && isInlier(model, points[j], normals[j], test) &&
         isInlier(model, points[k], normals[k], test);
}

/** A hypothesis for a free axis from two oriented points: the axis is across both normals, the centre where the
  * normals' lines meet in the cross-section. */
bool
hypothesisFree(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
               const std::vector<int>& candidates, float tolerance, std::mt19937_64& rng, CylinderModel& model)
{
  const std::size_t n = candidates.size();
  const int i = candidates[rng() % n], j = candidates[rng() % n];
  if (i == j || !normals[i].allFinite() || !normals[j].allFinite())
    return false;
  const Eigen::Vector3f cross = normals[i].cross(normals[j]);
  if (cross.norm() < 0.2f) // normals within ~12 deg of each other fix no axis
    return false;
  const Eigen::Vector3f axis = cross.normalized();
  Eigen::Vector3f e1, e2;
  orthonormalBasis(axis, e1, e2);
  const Eigen::Vector2f p1(points[i].dot(e1), points[i].dot(e2)), p2(points[j].dot(e1), points[j].dot(e2));
  const Eigen::Vector2f n1(normals[i].dot(e1), normals[i].dot(e2)), n2(normals[j].dot(e1), normals[j].dot(e2));
  // p1 + t n1 = p2 + s n2
  Eigen::Matrix2f A;
  A << n1, -n2;
  if (std::abs(A.determinant()) < 1e-4f)
    return false;
  const Eigen::Vector2f ts = A.inverse() * (p2 - p1);
  const Eigen::Vector2f c = p1 + ts[0] * n1;
  const float r1 = (p1 - c).norm(), r2 = (p2 - c).norm();
  if (std::abs(r1 - r2) > tolerance)
    return false;
  model.axis = axis;
  model.point = e1 * c.x() + e2 * c.y();
  model.radius = 0.5f * (r1 + r2);
  return true;
}

Score
scoreFree(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
          const std::vector<int>& sample, const CylinderModel& model, const InlierTest& test)
{
  Score score{0, 0.0};
  for (const int i : sample)
    score.add(offsetFrom(model, points[i], normals[i], test), test.distance);
  return score;
}

/** The scored points seen along a fixed axis: their cross-sections, normals and the viewpoint's, in the basis
  * e1, e2 of the axis, made once per fit so that each hypothesis costs a 2D test per point. */
struct CrossSections
{
  Eigen::Vector3f e1, e2;
  std::vector<Eigen::Vector2f> points;
  std::vector<Eigen::Vector2f> normals; ///< NaN when the point has none
  Eigen::Vector2f viewpoint;            ///< NaN when unknown
};

CrossSections
crossSections(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
              const std::vector<int>& sample, const Eigen::Vector3f& axis, const Eigen::Vector3f& viewpoint)
{
  CrossSections flat;
  orthonormalBasis(axis, flat.e1, flat.e2);
  const auto project = [&](const Eigen::Vector3f& v) { return Eigen::Vector2f(v.dot(flat.e1), v.dot(flat.e2)); };
  flat.points.reserve(sample.size());
  flat.normals.reserve(sample.size());
  for (const int i : sample) {
    flat.points.push_back(project(points[i]));
    flat.normals.push_back(normals[i].allFinite() ? project(normals[i])
                                                  : Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN()));
  }
  flat.viewpoint =
    viewpoint.allFinite() ? project(viewpoint) : Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN());
  return flat;
}

/** scoreFree in the cross-section, for every point of it. */
Score
scoreOnAxis(const CrossSections& flat, const CylinderModel& model, const InlierTest& test)
{
  const Eigen::Vector2f centre(model.point.dot(flat.e1), model.point.dot(flat.e2));
  const bool facing = flat.viewpoint.allFinite();
  Score score{0, 0.0};
  for (std::size_t k = 0; k < flat.points.size(); ++k)
    score.add(inlierOffset<Eigen::Vector2f>(flat.points[k] - centre, flat.viewpoint - flat.points[k], facing,
                                            flat.normals[k], model.radius, test),
              test.distance);
  return score;
}

/** The least-squares model of the inliers: a circle in the cross-section of the axis (for a free axis, first the
  * axis across the inliers' normals). False when the inliers fix no model. */
bool
refit(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
      const std::vector<int>& inliers, bool free_axis, CylinderModel& model, float& rms)
{
  Eigen::Vector3f axis = model.axis;
  if (free_axis) {
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const int i : inliers)
      if (normals[i].allFinite())
        scatter += normals[i].cast<double>() * normals[i].cast<double>().transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(scatter);
    axis = eig.eigenvectors().col(0).cast<float>().normalized();
    if (axis.dot(model.axis) < 0.0f)
      axis = -axis;
  }
  Eigen::Vector3f e1, e2;
  orthonormalBasis(axis, e1, e2);
  std::vector<Eigen::Vector2d> q;
  q.reserve(inliers.size());
  for (const int i : inliers)
    q.emplace_back(points[i].dot(e1), points[i].dot(e2));
  Eigen::Vector2d c;
  double r = 0.0;
  const double fit_rms = fitCircle(q, c, r);
  if (fit_rms < 0.0)
    return false;
  model.axis = axis;
  model.point = e1 * static_cast<float>(c.x()) + e2 * static_cast<float>(c.y());
  model.radius = static_cast<float>(r);
  rms = static_cast<float>(fit_rms);
  return true;
}

} // namespace

bool
isInlier(const CylinderModel& model, const Eigen::Vector3f& p, const Eigen::Vector3f& n, const InlierTest& test)
{
  return offsetFrom(model, p, n, test) >= 0.0f;
}

CylinderFit
fitCylinder(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
            const std::vector<int>& candidates, const VoxelGrid& grid, const Eigen::Vector3f& fixed_axis,
            const CylinderParams& params, const Eigen::Vector3f& viewpoint, std::uint64_t seed)
{
  CylinderFit fit;
  if (static_cast<int>(candidates.size()) < params.min_points)
    return fit;
  const bool free_axis = fixed_axis.isZero();
  const InlierTest test{params.inlier_distance, std::cos(params.normal_max_angle_deg * kDeg), viewpoint};
  std::mt19937_64 rng(seed);
  // Hypotheses are scored on an even subsample of a large cluster; the final inliers come from all its points.
  std::vector<int> sample;
  const std::size_t stride = (candidates.size() + kScoreSample - 1) / kScoreSample;
  for (std::size_t k = 0; k < candidates.size(); k += stride)
    sample.push_back(candidates[k]);
  const CrossSections flat =
    free_axis ? CrossSections{} : crossSections(points, normals, sample, fixed_axis, viewpoint);
  Score best;
  int needed = params.iterations;
  const int sample_size = free_axis ? 2 : 3;
  for (int it = 0; it < std::min(needed, params.iterations); ++it) {
    CylinderModel h;
    const bool made = free_axis ? hypothesisFree(points, normals, candidates, params.inlier_distance, rng, h)
                                : hypothesisOnAxis(points, normals, candidates, fixed_axis, test, rng, h);
    if (!made || h.radius < params.min_radius || h.radius > params.max_radius)
      continue;
    const Score score = free_axis ? scoreFree(points, normals, sample, h, test) : scoreOnAxis(flat, h, test);
    if (score.inliers > 0 && score.cost < best.cost) {
      best = score;
      fit.model = h;
      fit.found = true;
      // Stop once another sample this good would have been drawn with 99.9 % probability (the usual RANSAC
      // bound, with the share of inliers seen so far).
      const double share = static_cast<double>(best.inliers) / static_cast<double>(sample.size());
      const double miss = 1.0 - std::pow(share, sample_size);
      if (miss <= 0.0)
        needed = it + 1;
      else if (miss < 1.0)
        needed = std::max(kMinIterations, static_cast<int>(std::ceil(std::log(1e-3) / std::log(miss))));
    }
  }
  if (!fit.found)
    return fit;
  for (int round = 0; round < 3; ++round) {
    fit.inliers.clear();
    for (const int i : candidates)
      if (isInlier(fit.model, points[i], normals[i], test))
        fit.inliers.push_back(i);
    fit.inliers = largestConnectedPiece(grid, fit.inliers); // one surface: two walls can both touch one circle
    if (round == 2 || !refit(points, normals, fit.inliers, free_axis, fit.model, fit.rms))
      break;
  }
  // The rms of the final inliers about the final model.
  double sq = 0.0;
  for (const int i : fit.inliers) {
    const Eigen::Vector3f v = points[i] - fit.model.point;
    sq += std::pow((v - v.dot(fit.model.axis) * fit.model.axis).norm() - fit.model.radius, 2);
  }
  fit.rms = fit.inliers.empty() ? 0.0f : static_cast<float>(std::sqrt(sq / fit.inliers.size()));
  fit.found = !fit.inliers.empty();
  return fit;
}

} // namespace roomscan::cylinders
