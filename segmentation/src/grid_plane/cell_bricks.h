// SPDX-License-Identifier: BSD-3-Clause
// CellBricks: the 26-neighbourhood of a cell, found through bricks of 4 x 4 x 4 cells.
#pragma once

#include "cell_map.h"
#include "grid_keys.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace roomscan {
namespace grid_plane {

/** The occupied cells again, in bricks of 4 x 4 x 4 cells: a hash of the bricks and, per brick, the numbers of
  * its 64 cells (-1: empty). A neighbourhood then costs the lookups of the one to eight bricks it overlaps (3.4 on
  * average) instead of 26 cell lookups, most of them for empty cells, whose probes are what costs. */
class CellBricks
{
public:
  explicit CellBricks(const std::vector<std::uint64_t>& keys) : map_(keys.size() / 8 + 16)
  {
    empty_.fill(-1);
    for (std::size_t c = 0; c < keys.size(); ++c) {
      const Eigen::Vector3i k = unpackKey(keys[c]);
      const int next = static_cast<int>(cells_.size() / kBrickCells);
      const int b = map_.findOrInsert(brickKey(k.x() >> 2, k.y() >> 2, k.z() >> 2), next);
      if (b == next)
        cells_.resize(cells_.size() + kBrickCells, -1);
      cells_[static_cast<std::size_t>(b) * kBrickCells + local(k.x(), k.y(), k.z())] = static_cast<int>(c);
    }
  }
  /** The occupied cells of the 3 x 3 x 3 block around the cell with key key (itself included), in z-y-x order;
    * returns how many there are. */
  int neighbourhood(std::uint64_t key, int out[27]) const
  {
    const Eigen::Vector3i k = unpackKey(key);
    const Eigen::Vector3i lo = k - Eigen::Vector3i::Ones();
    // (>> of a negative coordinate: arithmetic, i.e. floor division by 4; & 3 its remainder)
    const Eigen::Vector3i b0(lo.x() >> 2, lo.y() >> 2, lo.z() >> 2);
    const int wx = ((lo.x() + 2) >> 2) - b0.x(), wy = ((lo.y() + 2) >> 2) - b0.y(), wz = ((lo.z() + 2) >> 2) - b0.z();
    const int* brick[8]; // the bricks the block overlaps, [iz][iy][ix] (empty_: no occupied cell in it)
    for (int iz = 0; iz <= wz; ++iz)
      for (int iy = 0; iy <= wy; ++iy)
        for (int ix = 0; ix <= wx; ++ix) {
          const int b = map_.find(brickKey(b0.x() + ix, b0.y() + iy, b0.z() + iz));
          brick[4 * iz + 2 * iy + ix] =
            b >= 0 ? cells_.data() + static_cast<std::size_t>(b) * kBrickCells : empty_.data();
        }
    // Per axis and offset: the brick (as its part of the index into brick) and the place within it (local()
    // of that axis alone: the three parts are or-ed).
    int bx[3], by[3], bz[3], px[3], py[3], pz[3];
    for (int o = 0; o < 3; ++o) {
      bx[o] = ((lo.x() + o) >> 2) - b0.x();
      by[o] = 2 * (((lo.y() + o) >> 2) - b0.y());
      bz[o] = 4 * (((lo.z() + o) >> 2) - b0.z());
      px[o] = local(lo.x() + o, 0, 0);
      py[o] = local(0, lo.y() + o, 0);
      pz[o] = local(0, 0, lo.z() + o);
    }
    int count = 0; // (written every time, kept when occupied: occupancy is too irregular for a branch)
    for (int dz = 0; dz < 3; ++dz)
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx) {
          const int nb = brick[bz[dz] + by[dy] + bx[dx]][pz[dz] | py[dy] | px[dx]];
          out[count] = nb;
          count += nb >= 0;
        }
    return count;
  }

private:
  static constexpr int kBrickCells = 64;
  static std::uint64_t brickKey(int x, int y, int z) { return packKey(x, y, z); }
  static int local(int x, int y, int z) { return ((z & 3) << 4) | ((y & 3) << 2) | (x & 3); }
  CellMap map_;
  std::vector<int> cells_;
  std::array<int, kBrickCells> empty_; // the cells of a brick that holds none
};

} // namespace grid_plane
} // namespace roomscan
