// SPDX-License-Identifier: BSD-3-Clause
// The generator of the trajectory code: splitmix64 with its own uniform and Gaussian draws, so that a seed gives the
// same walk and the same drift with every standard library (std:: distributions are implementation-defined).
#pragma once

#include <cmath>
#include <cstdint>

namespace roomscan::trajectory {

/** \brief One step of splitmix64 (Steele, Lea and Flood 2014): advances state, returns a well-mixed value. */
inline std::uint64_t
splitmix64(std::uint64_t& state)
{
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/** \brief A seeded stream of uniform and Gaussian numbers. salt keeps the streams of different uses of one seed
  * apart (the walk and the odometry drift of a run).
  */
class SeededRandom
{
public:
  SeededRandom(std::uint64_t seed, std::uint64_t salt) : state_(seed ^ (salt * 0xD1B54A32D192ED03ULL))
  {
    splitmix64(state_);
  }

  /** \brief Uniform in [0, 1). */
  double uniform() { return static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53; }

  /** \brief Uniform in [lo, hi]. */
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /** \brief True or false, each half of the time. */
  bool coin() { return (splitmix64(state_) >> 63) != 0; }

  /** \brief Standard normal (Box-Muller, one of the pair). */
  double gaussian()
  {
    const double u1 = uniform() + 0x1.0p-54; // (0, 1): the logarithm stays finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

private:
  std::uint64_t state_;
};

} // namespace roomscan::trajectory
