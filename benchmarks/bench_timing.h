// SPDX-License-Identifier: BSD-3-Clause
// Wall-clock timing and the median that every roomscan_bench table reports (one copy for all its parts).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

namespace roomscan::bench {

/** \brief The clock of every timing in roomscan_bench (monotonic, not CPU time). */
using Clock = std::chrono::steady_clock;

/** \brief Milliseconds elapsed since t0 [ms]. */
inline double
msSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/** \brief Median of v (the mean of the two middle values for an even count); NaN for an empty v, so that a
  * missing measurement never prints as a time of zero. */
inline double
median(std::vector<double> v)
{
  if (v.empty())
    return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

} // namespace roomscan::bench
