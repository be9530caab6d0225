// SPDX-License-Identifier: BSD-3-Clause
// Cylinder stage 1 on an organized sweep: a normal per point from the PCA of its image neighbours.
#include "cylinders/stages.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace roomscan::cylinders {

namespace {

constexpr int kHalfSamples = 4; ///< samples on each side of a point, per image axis: at most 9 x 9 neighbours
constexpr int kMaxReach = 64;   ///< farthest image neighbour taken [pixels]: bounds a row that rays crowd into
constexpr int kStepSearch = 3;  ///< how far to look for a searched neighbour that gives the angular step [pixels]

/** The searched points by pixel: NaN where there is none. */
struct Image
{
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> value;

  const Eigen::Vector3f* at(int row, int col) const
  {
    return row < 0 || row >= height || col < 0 || col >= width ? nullptr : &value[row * width + col];
  }
};

/** The angle between the rays (from viewpoint) of neighbouring pixels along one image axis at pixel (row, col),
  * whose point's unit ray is `ray`, from the nearest searched neighbour within kStepSearch on either side; 0 when
  * there is none. */
float
angularStep(const Image& image, const Eigen::Vector3f& ray, const Eigen::Vector3f& viewpoint, int row, int col,
            int drow, int dcol)
{
  for (int k = 1; k <= kStepSearch; ++k)
    for (const int side : {1, -1}) {
      const Eigen::Vector3f* q = image.at(row + side * k * drow, col + side * k * dcol);
      if (q && q->allFinite())
        return ((*q - viewpoint).normalized() - ray).norm() / static_cast<float>(k);
    }
  return 0.0f;
}

/** How far to reach along one image axis and by which stride, so that the window covers radius at range. */
void
reachAndStride(float radius, float range, float step, int& reach, int& stride)
{
  reach = step > 0.0f ? std::clamp(static_cast<int>(std::ceil(radius / (range * step))), 1, kMaxReach) : 1;
  stride = std::max(1, (reach + kHalfSamples - 1) / kHalfSamples);
}

/** The normal at p (pixel row, col) from the sampled image neighbours within radius of it; NaN when fewer than 5. */
Eigen::Vector3f
normalAt(const Image& image, const Eigen::Vector3f& p, int row, int col, float radius, int reach_r, int stride_r,
         int reach_c, int stride_c)
{
  const float r2 = radius * radius;
  // The window's samples inside the image: offsets that are multiples of the stride, as far as reach.
  const int r_lo = -std::min(reach_r, row) / stride_r * stride_r;
  const int r_hi = std::min(reach_r, image.height - 1 - row);
  const int c_lo = -std::min(reach_c, col) / stride_c * stride_c;
  const int c_hi = std::min(reach_c, image.width - 1 - col);
  // Moments about p itself: the offsets are centimetres, so float keeps the covariance's digits.
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  Eigen::Matrix3f outer = Eigen::Matrix3f::Zero();
  int count = 0;
  for (int dr = r_lo; dr <= r_hi; dr += stride_r) {
    const Eigen::Vector3f* line = image.value.data() + static_cast<std::ptrdiff_t>(row + dr) * image.width + col;
    for (int dc = c_lo; dc <= c_hi; dc += stride_c) {
      const Eigen::Vector3f d = line[dc] - p;
      if (!(d.squaredNorm() <= r2)) // (NaN, no point there, fails too)
        continue;
      sum += d;
      outer += d * d.transpose();
      ++count;
    }
  }
  if (count < 5)
    return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const Eigen::Vector3d mean = sum.cast<double>() / count;
  return smallestEigenvector(outer.cast<double>() / count - mean * mean.transpose());
}

} // namespace

// Inverse iteration with the adjugate: Eigen's solver (the cubic's roots by trigonometry) cost as much as gathering
// the neighbours. It remains for a neighbourhood along a line, where two eigenvalues vanish and the adjugate with
// them.
Eigen::Vector3f
smallestEigenvector(const Eigen::Matrix3d& cov)
{
  const double a = cov(0, 0), b = cov(0, 1), c = cov(0, 2), d = cov(1, 1), e = cov(1, 2), f = cov(2, 2);
  Eigen::Matrix3d adj;
  adj << d * f - e * e, c * e - b * f, b * e - c * d, //
    c * e - b * f, a * f - c * c, b * c - a * e,      //
    b * e - c * d, b * c - a * e, a * d - b * b;
  Eigen::Index largest = 0;
  const double top = adj.diagonal().maxCoeff(&largest);
  const double scale = cov.trace();
  if (!(top > 1e-12 * scale * scale)) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    return eig.eigenvectors().col(0).cast<float>().normalized();
  }
  // Each product shrinks the error by the ratio of the two smallest eigenvalues: a planar patch's is far below 1.
  Eigen::Vector3d v = adj.col(largest).normalized();
  for (int k = 0; k < 12; ++k) {
    const Eigen::Vector3d next = (adj * v).normalized();
    const bool settled = (next - v).squaredNorm() < 1e-12;
    v = next;
    if (settled)
      break;
  }
  return v.cast<float>();
}

std::vector<Eigen::Vector3f>
estimateImageNormals(const std::vector<Eigen::Vector3f>& points, const ImageLayout& layout,
                     const std::vector<std::vector<int>>& clusters, const Eigen::Vector3f& viewpoint, float radius)
{
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> normals(points.size(), nan);
  Image image;
  image.width = layout.width;
  image.height = layout.height;
  image.value.assign(static_cast<std::size_t>(layout.width) * layout.height, nan);
  for (std::size_t i = 0; i < points.size(); ++i)
    image.value[layout.pixel[i]] = points[i];
  for (const auto& cluster : clusters)
    for (const int i : cluster) {
      const int row = layout.pixel[i] / layout.width, col = layout.pixel[i] % layout.width;
      const float range = (points[i] - viewpoint).norm();
      if (!(range > 0.0f))
        continue;
      const Eigen::Vector3f ray = (points[i] - viewpoint) / range; // (as normalized() divides)
      // A point with no searched neighbour along one axis takes the other axis' step (a laser's steps are alike).
      float row_step = angularStep(image, ray, viewpoint, row, col, 1, 0);
      float col_step = angularStep(image, ray, viewpoint, row, col, 0, 1);
      row_step = row_step > 0.0f ? row_step : col_step;
      col_step = col_step > 0.0f ? col_step : row_step;
      int reach_r = 1, stride_r = 1, reach_c = 1, stride_c = 1;
      reachAndStride(radius, range, row_step, reach_r, stride_r);
      reachAndStride(radius, range, col_step, reach_c, stride_c);
      normals[i] = normalAt(image, points[i], row, col, radius, reach_r, stride_r, reach_c, stride_c);
    }
  return normals;
}

} // namespace roomscan::cylinders
