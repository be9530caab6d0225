// SPDX-License-Identifier: BSD-3-Clause
// The robust centre of a cloud and the reach of the grid's keys around it (step 1's frame).
#include "grid_keys.h"

#include <roomscan/segmentation/grid_plane_core.h>

#include <algorithm>

namespace roomscan {

float
gridReach(float cell_size)
{
  // The core's origin is the mean of the points kept, which lies within the reach of the centre too: a kept point
  // is then at most twice the reach from it, inside the key range by a margin for the rounding of the centring.
  constexpr float kMarginCells = 64.0f;
  return (0.5f * (grid_plane::kKeyLimit + 1.0f) - kMarginCells) * cell_size;
}

namespace detail {

Eigen::Vector3f
medianPoint(std::vector<Eigen::Vector3f>& points)
{
  Eigen::Vector3f median = Eigen::Vector3f::Zero();
  if (points.empty())
    return median;
  const auto middle = points.begin() + static_cast<std::ptrdiff_t>(points.size() / 2);
  for (int a = 0; a < 3; ++a) {
    std::nth_element(points.begin(), middle, points.end(),
                     [a](const Eigen::Vector3f& p, const Eigen::Vector3f& q) { return p[a] < q[a]; });
    median[a] = (*middle)[a];
  }
  return median;
}

CentreReach
centreReach(std::vector<std::vector<Eigen::Vector3f>>& samples, const std::vector<Eigen::Vector3f>& lows,
            const std::vector<Eigen::Vector3f>& highs, float cell_size)
{
  std::vector<Eigen::Vector3f> all;
  for (const auto& s : samples)
    all.insert(all.end(), s.begin(), s.end());
  const Eigen::Vector3f centre = medianPoint(all);
  const Eigen::Vector3f reach = Eigen::Vector3f::Constant(gridReach(cell_size));
  CentreReach r;
  r.lo = centre - reach;
  r.hi = centre + reach;
  for (std::size_t j = 0; j < lows.size(); ++j) {
    // (A stream without finite points has the empty bounds +inf .. -inf, inside any box.)
    const bool inside = (lows[j].array() >= r.lo.array()).all() && (highs[j].array() <= r.hi.array()).all();
    if (!inside)
      r.streams_beyond.push_back(static_cast<int>(j));
  }
  return r;
}

} // namespace detail
} // namespace roomscan
