// SPDX-License-Identifier: BSD-3-Clause
// collectInliers: the inlier lists of the planes from a label per point, in parallel blocks.
#include <roomscan/segmentation/grid_plane_core.h>

#include <algorithm>

namespace roomscan {

void
collectInliers(const int* label, std::size_t n, std::vector<Plane>& planes, int threads)
{
  (void)threads; // (without OpenMP)
  // Blocks of a fixed length (not one per thread) are counted in parallel; then every block writes its points at
  // its offsets in each plane: ascending, as one pass would give them.
  constexpr std::size_t kBlock = std::size_t(1) << 16;
  const int B = static_cast<int>(std::max<std::size_t>(1, (n + kBlock - 1) / kBlock));
  const std::size_t P = planes.size();
  std::vector<std::size_t> at(static_cast<std::size_t>(B) * P, 0); // per block and plane: count, then offset
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int b = 0; b < B; ++b) {
    // Counted at label + 1 (slot 0: no plane), without a branch, in four rows by i mod 4 (a run of one label
    // would otherwise make every increment wait for the one before).
    const std::size_t W = P + 1;
    std::vector<std::size_t> rows(4 * W, 0); // (local: neighbouring blocks' rows share cache lines)
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i)
      ++rows[(i & 3) * W + static_cast<std::size_t>(label[i] + 1)];
    for (std::size_t l = 0; l < P; ++l)
      at[b * P + l] = rows[l + 1] + rows[W + l + 1] + rows[2 * W + l + 1] + rows[3 * W + l + 1];
  }
  for (std::size_t l = 0; l < P; ++l) {
    std::size_t total = 0;
    for (int b = 0; b < B; ++b) {
      std::size_t& v = at[static_cast<std::size_t>(b) * P + l];
      const std::size_t c = v;
      v = total;
      total += c;
    }
    planes[l].inliers.resize(total);
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int b = 0; b < B; ++b) {
    // Where the next point of label l goes, at l + 1; the points of no plane are all written to one scratch slot.
    pcl::index_t scratch = 0;
    std::vector<pcl::index_t*> next(P + 1, &scratch);
    for (std::size_t l = 0; l < P; ++l)
      next[l + 1] = planes[l].inliers.data() + at[static_cast<std::size_t>(b) * P + l];
    // The pointer of the current run's label stays in a register until the label changes.
    int run = -1;
    pcl::index_t* at_run = next[0];
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const int l = label[i];
      if (l != run) {
        next[static_cast<std::size_t>(run + 1)] = at_run;
        run = l;
        at_run = next[static_cast<std::size_t>(l + 1)];
      }
      *at_run = static_cast<pcl::index_t>(i);
      at_run += l >= 0;
    }
  }
}

} // namespace roomscan
