// SPDX-License-Identifier: BSD-3-Clause
// DirectionBins: the cells by the direction of their ray from the sensor, for the visibility merge.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace roomscan {
namespace grid_plane {

/** Cells binned by the direction of their ray (viewpoint to cell centroid) in 1-degree steps of azimuth and
  * elevation, so that the visibility test of a gap visits only the cells whose rays can cross it. */
class DirectionBins
{
public:
  static constexpr int kAz = 360, kEl = 180;
  static constexpr float kBin = static_cast<float>(M_PI) / kEl; // 1 deg
  static constexpr int kPad = 1;                                // bins added on every side of an interval

  DirectionBins(const std::vector<Eigen::Vector3f>& ends, const Eigen::Vector3f& viewpoint)
  {
    std::vector<int> bin(ends.size());
    start_.assign(kAz * kEl + 1, 0);
    for (std::size_t c = 0; c < ends.size(); ++c) {
      const Eigen::Vector3f d = ends[c] - viewpoint;
      bin[c] = azBin(std::atan2(d.y(), d.x())) * kEl + elBin(std::atan2(d.z(), std::hypot(d.x(), d.y())));
      ++start_[bin[c] + 1];
    }
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    cells_.resize(ends.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t c = 0; c < ends.size(); ++c)
      cells_[fill[bin[c]]++] = static_cast<int>(c);
  }

  /** The cells whose ray direction lies in the azimuth interval [az0, az1] (az1 - az0 < pi; any multiple of
    * 2 pi) and the elevation interval [el0, el1], padded by kPad bins, in bin order. */
  void collect(float az0, float az1, float el0, float el1, std::vector<int>& out) const
  {
    out.clear();
    const int a0 = static_cast<int>(std::floor(az0 / kBin)) - kPad,
              a1 = static_cast<int>(std::floor(az1 / kBin)) + kPad;
    const int e0 = std::max(0, elBin(el0) - kPad), e1 = std::min(kEl - 1, elBin(el1) + kPad);
    for (int a = a0; a <= a1; ++a) {
      const int az = ((a % kAz) + kAz) % kAz;
      out.insert(out.end(), cells_.begin() + start_[az * kEl + e0], cells_.begin() + start_[az * kEl + e1 + 1]);
    }
  }

  /** The cells whose ray direction has any azimuth and an elevation in [el0, el1], padded by kPad bins. */
  void collectElevations(float el0, float el1, std::vector<int>& out) const
  {
    out.clear();
    const int e0 = std::max(0, elBin(el0) - kPad), e1 = std::min(kEl - 1, elBin(el1) + kPad);
    for (int az = 0; az < kAz; ++az)
      out.insert(out.end(), cells_.begin() + start_[az * kEl + e0], cells_.begin() + start_[az * kEl + e1 + 1]);
  }

private:
  static int azBin(float az) // az in [-pi, pi]
  {
    const int a = static_cast<int>(std::floor(az / kBin));
    return ((a % kAz) + kAz) % kAz;
  }
  static int elBin(float el) // el in [-pi/2, pi/2]
  {
    return std::clamp(static_cast<int>(std::floor((el + 0.5f * static_cast<float>(M_PI)) / kBin)), 0, kEl - 1);
  }
  std::vector<int> start_, cells_;
};

} // namespace grid_plane
} // namespace roomscan
