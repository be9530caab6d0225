// SPDX-License-Identifier: BSD-3-Clause
// Detection of a depth camera's quantization: depth levels on a lattice of 1 / depth.
#include "depth_quantization.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace roomscan {
namespace grid_plane {

namespace {

constexpr int kFirstLook = 512;        ///< points of the first look
constexpr float kMaxDistinct = 0.75f;  ///< the first look goes on only when at most this share of them is distinct
constexpr int kSample = 20000;         ///< points whose depth levels are examined
constexpr int kMinLevels = 16;         ///< fewer distinct levels say nothing about their spacing
constexpr float kMinDepthRatio = 1.3f; ///< the levels must span this ratio of depths to show growth as depth^2
constexpr float kTolerance = 0.25f;    ///< a gap on the lattice is a whole number of steps within this share of one
constexpr int kMaxSteps = 4;           ///< gaps of more steps (depths nobody saw) are not judged
constexpr float kMinShare = 0.7f;      ///< the share of gaps on the lattice that makes it a quantization
constexpr float kMaxHalfRatio = 1.15f; ///< the steps of the near and the far half of the levels agree within this
constexpr float kMinStep = 2e-4f, kMaxStep = 2e-2f; ///< the steps of real depth cameras lie between [1/m]

/** The coordinate `axis` of about `count` points spread evenly over points. */
std::vector<float>
sampleAxis(const std::vector<Eigen::Vector3f>& points, int axis, std::size_t count)
{
  const std::size_t n = points.size(), m = std::min(n, count);
  std::vector<float> v(m);
  for (std::size_t k = 0; k < m; ++k)
    v[k] = points[k * n / m][axis];
  return v;
}

std::size_t
distinctSorted(std::vector<float>& v)
{
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v.size();
}

/** The median of [first, last) (of an even count the upper one), from a copy. */
float
median(std::vector<float>::const_iterator first, std::vector<float>::const_iterator last)
{
  std::vector<float> v(first, last);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

/** The lattice of the sorted distinct depths `levels`: its step is the median of the gaps in 1 / depth (the same in the near
  * and the far half), and its share the gaps that are 1 to kMaxSteps steps (within kTolerance of a step; a gap in depth error of e is one of
  * e / (z0 * z1) in 1 / depth, so the tolerance is relative to the level spacing at each depth). */
DepthQuantization
latticeOf(const std::vector<float>& levels, int axis)
{
  DepthQuantization q;
  if (levels.size() < static_cast<std::size_t>(kMinLevels) || levels.back() < kMinDepthRatio * levels.front())
    return q;
  std::vector<float> gaps(levels.size() - 1);
  for (std::size_t i = 0; i + 1 < levels.size(); ++i)
    gaps[i] = (levels[i + 1] - levels[i]) / (levels[i] * levels[i + 1]);
  // On a lattice of 1 / depth the step is the same near and far; levels equally spaced in depth have steps in
  // 1 / depth that shrink as 1 / depth^2, so the near half's median is (z_far / z_near)^2 times the far half's.
  const std::size_t half = gaps.size() / 2;
  const float step = median(gaps.begin(), gaps.end());
  const float near_step = median(gaps.begin(), gaps.begin() + half);
  const float far_step = median(gaps.begin() + half, gaps.end());
  if (!(step >= kMinStep && step <= kMaxStep) || !(near_step <= kMaxHalfRatio * far_step) ||
      !(far_step <= kMaxHalfRatio * near_step))
    return q;
  std::size_t on = 0;
  for (const float g : gaps) {
    const float m = std::round(g / step);
    on += m >= 1 && m <= kMaxSteps && std::abs(g - m * step) <= kTolerance * step ? 1 : 0;
  }
  q.share = static_cast<float>(on) / static_cast<float>(gaps.size());
  if (q.share >= kMinShare) {
    q.axis = axis;
    q.step = step;
  }
  return q;
}

} // namespace

DepthQuantization
detectDepthQuantization(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& viewpoint)
{
  DepthQuantization best;
  if (points.size() < static_cast<std::size_t>(kFirstLook))
    return best;
  for (int axis = 0; axis < 3; ++axis) {
    // Continuous coordinates (a laser scanner's, anything simulated) hardly ever repeat: they stop here.
    std::vector<float> first = sampleAxis(points, axis, kFirstLook);
    const std::size_t looked = first.size();
    if (static_cast<float>(distinctSorted(first)) > kMaxDistinct * static_cast<float>(looked))
      continue;
    std::vector<float> levels = sampleAxis(points, axis, kSample);
    for (float& z : levels)
      z = std::abs(z - viewpoint[axis]);
    distinctSorted(levels);
    levels.erase(levels.begin(), std::lower_bound(levels.begin(), levels.end(), 0.05f)); // (at the sensor: no depth)
    const DepthQuantization q = latticeOf(levels, axis);
    if (q.found() && q.share > best.share)
      best = q;
  }
  return best;
}

} // namespace grid_plane
} // namespace roomscan
