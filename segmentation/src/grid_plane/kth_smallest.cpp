// SPDX-License-Identifier: BSD-3-Clause
// detail::kthSmallest: the medians of residuals (noise estimates, trimming thresholds).
#include <roomscan/segmentation/grid_plane_core.h>

#include <algorithm>

namespace roomscan {
namespace detail {

// Quickselect whose three-way partitions have no data-dependent branch (the order of residuals is unpredictable,
// and mispredicted branches were most of std::nth_element's time). The partitions ping-pong between v and scratch.
float
kthSmallest(std::vector<float>& v, std::size_t k, std::vector<float>& scratch)
{
  scratch.resize(v.size());
  const float* a = v.data(); // the range still holding the k-th, in one buffer; the other one is dst
  bool dst_is_scratch = true;
  std::size_t n = v.size();
  while (n > 8) {
    float* dst = dst_is_scratch ? scratch.data() : v.data();
    const float x = a[0], y = a[n / 2], z = a[n - 1];
    const float pivot = std::max(std::min(x, y), std::min(std::max(x, y), z)); // median of the three
    // The smaller ones to the front of dst, the greater ones to its back (written before they are counted; the
    // two ends never overwrite each other's kept elements).
    std::size_t lt = 0, gt = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const float e = a[i];
      dst[lt] = e;
      lt += e < pivot;
      dst[n - 1 - gt] = e;
      gt += e > pivot;
    }
    if (k < lt) {
      a = dst;
      n = lt;
    } else if (k >= n - gt) {
      a = dst + (n - gt);
      k -= n - gt;
      n = gt;
    } else {
      return pivot; // the k-th is one of those equal to the pivot
    }
    dst_is_scratch = !dst_is_scratch;
  }
  float small[8];
  std::copy(a, a + n, small);
  std::nth_element(small, small + k, small + n);
  return small[k];
}

} // namespace detail
} // namespace roomscan
