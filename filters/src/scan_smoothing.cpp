// SPDX-License-Identifier: BSD-3-Clause
// ScanSmoothing: parameter checks, the scan-line core, and explicit instantiation for the scan point types.
#include <roomscan/filters/impl/scan_smoothing.hpp>
#include <roomscan/instantiate.h>
#include <roomscan/point_types.h>

#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

[[noreturn]] void
invalidParam(const char* field, double value, const char* valid)
{
  std::ostringstream msg;
  msg << "roomscan::ScanSmoothing::" << field << " = " << value << " is invalid: " << valid;
  throw std::invalid_argument(msg.str());
}

} // namespace

void
ScanSmoothingParams::validate() const
{
  if (window_size < 1 || window_size % 2 == 0)
    invalidParam("window_size", window_size, "it must be odd and >= 1 (e.g. 3, 5, 7)");
  if (std::isnan(max_range_jump) || max_range_jump < 0.0f)
    invalidParam("max_range_jump", max_range_jump, "it must be >= 0 m, or inf for a plain window average");
  if (!std::isfinite(relative_range_jump) || relative_range_jump < 0.0f)
    invalidParam("relative_range_jump", relative_range_jump, "it must be finite and >= 0 (m per m of range)");
  if (!std::isfinite(mirror_offset))
    invalidParam("mirror_offset", mirror_offset, "it must be a finite distance in m");
}

void
smoothScanLine(const float* ranges, std::size_t count, const ScanSmoothingParams& params, float* smoothed)
{
  if (count == 0)
    return;
  const std::size_t half = std::min(static_cast<std::size_t>(std::max(params.window_size, 1) / 2), count - 1);
  // Blocks of beams, offset k in the outer loop: the inner loops have no bounds checks and vectorize.
  constexpr std::size_t kBlock = 512;
  float sum[kBlock], used[kBlock], threshold[kBlock];
  for (std::size_t begin = 0; begin < count; begin += kBlock) {
    const std::size_t end = std::min(count, begin + kBlock);
    for (std::size_t i = begin; i < end; ++i) {
      // Clamping to the largest float makes one comparison enough: NaN and +-inf neighbours always fail it,
      // and a NaN centre (NaN threshold) takes no neighbour.
      threshold[i - begin] =
        std::min(params.max_range_jump + params.relative_range_jump * ranges[i], std::numeric_limits<float>::max());
      sum[i - begin] = ranges[i];
      used[i - begin] = 1.0f;
    }
    for (std::size_t k = 1; k <= half; ++k) {
      // Beams with both neighbours at offset k inside the line.
      const std::size_t first = std::max(begin, k), last = std::min(end, count - k);
      if (params.symmetric_window) {
        for (std::size_t i = first; i < last; ++i) {
          const float centre = ranges[i], left = ranges[i - k], right = ranges[i + k], t = threshold[i - begin];
          // Selects of loaded values and plain arithmetic only, so that the loop vectorizes.
          const bool use_left = std::abs(left - centre) <= t, use_right = std::abs(right - centre) <= t;
          const float l = use_left ? left : 0.0f, r = use_right ? right : 0.0f;
          const float both = std::min(use_left ? 1.0f : 0.0f, use_right ? 1.0f : 0.0f);
          sum[i - begin] += both * (l + r);
          used[i - begin] += 2.0f * both;
        }
        continue; // a beam missing a neighbour at offset k has no pair there
      }
      for (std::size_t i = first; i < last; ++i) {
        const float centre = ranges[i], left = ranges[i - k], right = ranges[i + k], t = threshold[i - begin];
        const bool use_left = std::abs(left - centre) <= t, use_right = std::abs(right - centre) <= t;
        const float l = use_left ? left : 0.0f, r = use_right ? right : 0.0f;
        const float nl = use_left ? 1.0f : 0.0f, nr = use_right ? 1.0f : 0.0f;
        sum[i - begin] += l + r;
        used[i - begin] += nl + nr;
      }
      // Near the line ends only one of the two neighbours exists.
      const auto addOne = [&](std::size_t i, float neighbour) {
        if (std::abs(neighbour - ranges[i]) <= threshold[i - begin]) {
          sum[i - begin] += neighbour;
          used[i - begin] += 1.0f;
        }
      };
      for (std::size_t i = begin; i < std::min(end, k); ++i)
        if (i + k < count)
          addOne(i, ranges[i + k]);
      for (std::size_t i = std::max(begin, count - k); i < end; ++i)
        if (i >= k)
          addOne(i, ranges[i - k]);
    }
    for (std::size_t i = begin; i < end; ++i)
      smoothed[i] = sum[i - begin] / used[i - begin]; // used = 1 gives the centre exactly, NaN and inf too
  }
}

namespace detail {

void
sinCosTilts(const float* tilt, std::size_t count, float* sin_tilt, float* cos_tilt)
{
  const float* first = std::find_if(tilt, tilt + count, [](float t) { return std::isfinite(t); });
  const float reference = first != tilt + count ? *first : 0.0f;
  const float s0 = std::sin(reference), c0 = std::cos(reference);
  constexpr float kReach = 0.1f; // [rad]; the 8th-order term is below 1e-12 there
  for (std::size_t i = 0; i < count; ++i) {
    const float d = tilt[i] - reference, d2 = d * d;
    // Horner form with constant coefficients (multiplications, no divisions).
    const float cos_d = 1.0f - d2 * (1.0f / 2 - d2 * (1.0f / 24 - d2 * (1.0f / 720)));
    const float sin_d = d * (1.0f - d2 * (1.0f / 6 - d2 * (1.0f / 120 - d2 * (1.0f / 5040))));
    sin_tilt[i] = s0 * cos_d + c0 * sin_d;
    cos_tilt[i] = c0 * cos_d - s0 * sin_d;
  }
  for (std::size_t i = 0; i < count; ++i)
    if (!(std::abs(tilt[i] - reference) <= kReach)) {
      sin_tilt[i] = std::sin(tilt[i]);
      cos_tilt[i] = std::cos(tilt[i]);
    }
}

} // namespace detail

} // namespace roomscan

// PCLBase<roomscan::PointScan> (needed by Filter::filter()) is instantiated once in the core (src/point_types.cpp).
ROOMSCAN_INSTANTIATE(ScanSmoothing, ROOMSCAN_SCAN_POINT_TYPES)
