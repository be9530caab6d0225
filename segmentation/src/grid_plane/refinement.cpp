// SPDX-License-Identifier: BSD-3-Clause
// Step 4: refinement of the regions' points and planes.
#include "refinement.h"

#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

namespace roomscan {
namespace grid_plane {

namespace {

/** A label with kAmbiguous set: a second region's plane lies within inlier_distance of the point too. */
constexpr int kAmbiguous = 1 << 30;
/** Cells summed per block (see sumRegions). */
constexpr int kPartBlock = 512;

/** The points of one region in one cell: the unambiguous ones, and the others. */
struct CellPart
{
  int region;
  Moments clear, ambiguous;
};

/** The refinement's state across its passes. */
class Refinement
{
public:
  Refinement(const CellGrid& grid, const Regions& regions, std::vector<PlaneFit> planes,
             const std::vector<CellResult>& cells, const GridPlaneParams& p, float noise_sigma, std::vector<int>& label)
    : grid_(grid),
      regions_(regions),
      cells_(cells),
      p_(p),
      noise_sigma_(noise_sigma),
      label_(label),
      region_count_(regions.size()),
      cell_count_(grid.cells()),
      cos_merge_(std::cos(p.merge_angle_deg * static_cast<float>(M_PI) / 180.0f)),
      t2_(p.inlier_distance * p.inlier_distance)
  {
    out_.planes = std::move(planes);
    out_.clear.resize(region_count_);
    out_.all.resize(region_count_);
    out_.samples.resize(region_count_);
    out_.support.resize(region_count_);
    if (p_.refine)
      listNearRegions();
    one_slot_.assign(cell_count_, -1);
    gain_.assign(near_.size(), 0.0f);
    alias_.resize(region_count_);
    std::iota(alias_.begin(), alias_.end(), 0);
    for (auto& buf : parts_)
      buf.resize(std::min(cell_count_, kPartBlock));
  }

  RefinedRegions run()
  {
    const int passes = p_.refine ? p_.refine_passes : 1;
    for (int pass = 0; pass < passes; ++pass) {
      const bool last_pass = pass + 1 == passes;
      label_.assign(grid_.points.size(), -1);
      std::fill(gain_.begin(), gain_.end(), 0.0f);
      labelPoints();
      sumRegions(last_pass);
      refitPlanes();
      // A region whose plane explains its points hardly better than the planes of the other regions around them
      // is no surface of its own: a plane across the edge where two surfaces meet, fitted to a column of cells
      // that hold strips of both, takes only points that those surfaces hold within the noise; a piece of a
      // surface split off by region growing lies on the plane of the rest. Under Gaussian noise sigma, a plane
      // that brings its points closer to the data by less than min_plane_gain sigma^2 each (in the truncated
      // squared distance, against the next plane of each point) is not supported by them. Between two passes such
      // a region gives its cells to the region that is the next plane of most of its points when that region's
      // plane is its own (a piece of the same surface), and is dropped otherwise; the next pass hands its points
      // back.
      if (p_.refine && !last_pass && p_.min_plane_gain > 0 && noise_sigma_ > 0)
        out_.weak_regions += absorbWeakRegions();
    }
    if (p_.refine)
      for (int& l : label_)
        if (l >= 0)
          l &= ~kAmbiguous;
    return std::move(out_);
  }

private:
  /** The regions of every cell and its neighbours, ascending, found once for all passes: in parallel blocks of
    * cells, each listed on its own and appended in block order. */
  void listNearRegions()
  {
    constexpr int kNearBlock = 2048;
    const int blocks = (cell_count_ + kNearBlock - 1) / kNearBlock;
    std::vector<std::vector<int>> block_near(blocks), block_count(blocks);
#pragma omp parallel for schedule(dynamic, 1) num_threads(grid_.threads)
    for (int b = 0; b < blocks; ++b) {
      std::vector<int>& out = block_near[b];
      for (int c = b * kNearBlock; c < std::min(cell_count_, (b + 1) * kNearBlock); ++c) {
        const std::size_t first = out.size();
        int nbs[27];
        const int count = grid_.neighbourhood(c, nbs);
        for (int q = 0; q < count; ++q) {
          const int r = regions_.region_of[nbs[q]];
          if (r >= 0 && std::find(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), r) == out.end())
            out.push_back(r);
        }
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
        block_count[b].push_back(static_cast<int>(out.size() - first));
      }
    }
    near_start_.assign(1, 0);
    near_start_.reserve(cell_count_ + 1);
    for (int b = 0; b < blocks; ++b) {
      near_.insert(near_.end(), block_near[b].begin(), block_near[b].end());
      for (int n : block_count[b])
        near_start_.push_back(near_start_.back() + n);
    }
  }

  /** The candidate regions of cell c for its points, into cand (their indices in near_ into slot): distinct after
    * absorption, with a plane, and within reach of the cell. A plane farther than inlier_distance from the whole
    * cell (a cube) cannot take any of its points, nor change any point's gain or vote: its distance counts as
    * inlier_distance either way. Returns how many. */
  int candidatesOf(int c, int* cand, int* slot) const
  {
    const Eigen::Vector3f centre = grid_.centre(c);
    int nc = 0;
    for (int j = near_start_[c]; j < near_start_[c + 1]; ++j) {
      const int r = alias_[near_[j]];
      const PlaneFit& f = out_.planes[r];
      if (f.ok && std::find(cand, cand + nc, r) == cand + nc &&
          std::abs(f.normal.dot(centre) - f.d) <=
            p_.inlier_distance + 0.5f * p_.cell_size * f.normal.cwiseAbs().sum() * 1.001f + 1e-4f) {
        slot[nc] = j;
        cand[nc++] = r;
      }
    }
    return nc;
  }

  /** The labels of every point, and the gains of the candidates of the cells with several. */
  void labelPoints()
  {
#pragma omp parallel for schedule(dynamic, 16) num_threads(grid_.threads)
    for (int c = 0; c < cell_count_; ++c) {
      one_slot_[c] = -1;
      if (p_.refine) {
        int cand[27], slot[27]; // slot: where a candidate's gain is kept
        const int nc = candidatesOf(c, cand, slot);
        if (nc == 1) {
          // The common case: a cell inside a region (no point can be ambiguous). Its moments and gain are summed
          // by cellParts(), and in the last pass its labels are written by that sum.
          one_slot_[c] = slot[0];
        } else if (nc > 1) {
          labelByNearest(c, cand, slot, nc);
        }
      } else if (regions_.region_of[c] >= 0) {
        const PlaneFit& f = cells_[c].fit;
        for (int k = grid_.start[c]; k < grid_.start[c + 1]; ++k)
          if (std::abs(f.normal.dot(grid_.points[k]) - f.d) < p_.inlier_distance)
            label_[k] = regions_.region_of[c];
      }
    }
  }

  /** Every point of cell c goes to the nearest of its nc candidates (within inlier_distance), marked ambiguous when
    * the second nearest lies within inlier_distance too; the gain of the nearest grows by what it saves. */
  void labelByNearest(int c, const int* cand, const int* slot, int nc)
  {
    Eigen::Vector4f pc[27]; // (normal, d) of the candidates
    for (int j = 0; j < nc; ++j)
      pc[j] << out_.planes[cand[j]].normal, out_.planes[cand[j]].d;
    auto take = [&](int k, float best, float second, int who_j) {
      const int who = who_j >= 0 ? cand[who_j] : -1;
      label_[k] = who >= 0 && second < p_.inlier_distance ? who | kAmbiguous : who;
      if (who >= 0)
        gain_[slot[who_j]] += second * second - best * best;
    };
    const int end = grid_.start[c + 1];
    int k = grid_.start[c];
    for (; k + 4 <= end; k += 4) {
      const kernels::NearestTwo r = kernels::simd::nearestTwo4(grid_.points[k].data(), pc, nc, p_.inlier_distance);
      for (int q = 0; q < 4; ++q)
        take(k + q, r.best[q], r.second[q], r.who[q]);
    }
    for (; k < end; ++k) {
      // Eigen's 4-vector dot product adds as (a0 + a2) + (a1 + a3): with x = (x, y, z, -1) that is the kernel's
      // (n0 x + n2 z) + (n1 y - d).
      const Eigen::Vector4f x(grid_.points[k].x(), grid_.points[k].y(), grid_.points[k].z(), -1.0f);
      float best = p_.inlier_distance, second = p_.inlier_distance;
      int who_j = -1;
      for (int j = 0; j < nc; ++j) {
        const float e = std::abs(pc[j].dot(x));
        if (e < best) {
          second = best;
          best = e;
          who_j = j;
        } else if (e < second) {
          second = e;
        }
      }
      take(k, best, second, who_j);
    }
  }

  /** The points of each region in cell c. */
  void cellParts(int c, bool last_pass, std::vector<CellPart>& out)
  {
    out.clear();
    auto partOf = [&out](int r) -> CellPart& {
      for (auto& e : out)
        if (e.region == r)
          return e;
      out.push_back(CellPart{r, {}, {}});
      return out.back();
    };
    const int c0 = grid_.start[c], n = grid_.count(c);
    if (one_slot_[c] >= 0) { // (refinement only: the points are unambiguous)
      const int r = alias_[near_[one_slot_[c]]];
      const PlaneFit& f = out_.planes[r];
      float sum_e2 = 0;
      const Moments m = bandMoments(grid_.cellPoints(c), n, f.normal, f.d, p_.inlier_distance, grid_.points[c0],
                                    &sum_e2, last_pass ? label_.data() + c0 : nullptr, r);
      gain_[one_slot_[c]] = static_cast<float>(m.n) * t2_ - sum_e2;
      if (m.n > 0)
        partOf(r).clear = m;
      return;
    }
    // The moments of every label (region and kind) present in the cell, each in one pass over the cell.
    int distinct[64], nd = 0; // at most 27 candidate regions, each with and without kAmbiguous
    for (int k = c0, last = -1; k < c0 + n; ++k) {
      const int l = label_[k];
      if (l < 0 || l == last)
        continue;
      last = l;
      if (std::find(distinct, distinct + nd, l) == distinct + nd && nd < 64)
        distinct[nd++] = l;
    }
    for (int j = 0; j < nd; ++j) {
      const int l = distinct[j];
      const Moments run = labelMoments(grid_.cellPoints(c), n, grid_.points[c0], label_.data() + c0, l);
      CellPart& e = partOf(l & ~kAmbiguous);
      (p_.refine && !(l & kAmbiguous) ? e.clear : e.ambiguous).add(run);
    }
  }

  /** Adds the parts of the cells of block b to their regions, in cell order. A region's support: the cells in which
    * it holds at least half a cell's minimum of points after the refinement (a spurious plane through a room corner
    * keeps few points once its neighbours claim theirs). */
  void addBlock(int b)
  {
    const double min_support = std::max(3, p_.min_points_per_cell / 2);
    const std::vector<std::vector<CellPart>>& buf = parts_[b % 2];
    for (int c = b * kPartBlock; c < std::min(cell_count_, (b + 1) * kPartBlock); ++c)
      for (const CellPart& e : buf[c - b * kPartBlock]) {
        const int r = e.region;
        out_.clear[r].add(e.clear);
        Moments all = e.ambiguous;
        all.add(e.clear);
        if (all.n >= min_support)
          out_.support[r].push_back(c);
        out_.samples[r].push_back((all.s / all.n).cast<float>());
        out_.all[r].add(all);
      }
  }

  /** Per region: the moments of its points, its support and its point samples per cell. The points of each region
    * in each cell are summed in parallel, a block of cells at a time, and added to the region's sums in cell order
    * (one thread adds up block b - 1 while the others sum block b): the same sums in the same order at any thread
    * count. */
  void sumRegions(bool last_pass)
  {
    for (int r = 0; r < region_count_; ++r) {
      out_.clear[r] = Moments{};
      out_.samples[r].clear();
      out_.support[r].clear();
    }
    std::fill(out_.all.begin(), out_.all.end(), Moments{});
    const int blocks = (cell_count_ + kPartBlock - 1) / kPartBlock;
#pragma omp parallel num_threads(grid_.threads)
    for (int b = 0; b <= blocks; ++b) {
      if (b < blocks) {
#pragma omp for schedule(dynamic, 16) nowait
        for (int c = b * kPartBlock; c < std::min(cell_count_, (b + 1) * kPartBlock); ++c)
          cellParts(c, last_pass, parts_[b % 2][c - b * kPartBlock]);
      }
      if (b > 0) {
#pragma omp single nowait
        addBlock(b - 1);
      }
#pragma omp barrier
    }
  }

  /** Each region's plane from its unambiguous points: near the edge where two surfaces meet, the points lie within
    * inlier_distance of both planes, and for a narrow surface (a door jamb, the side of a cupboard) those few points
    * far out on both of its borders would tilt the plane, which would then claim still more of them. With too few
    * unambiguous points (a surface that is all border): the plane of all of them. */
  void refitPlanes()
  {
    for (int i = 0; i < region_count_; ++i) {
      PlaneFit f = p_.refine && out_.clear[i].n >= 0.25 * out_.all[i].n ? fitPca(out_.clear[i]) : PlaneFit{};
      if (!f.ok) {
        out_.clear[i] = out_.all[i];
        f = fitPca(out_.clear[i]);
      }
      out_.planes[i] = f;
    }
  }

  /** Votes for the heir of every weak region: the nearest other (not weak) plane within inlier_distance of each
    * ambiguous point of a weak region (its other points have none); in key order, ties go to the lower region. */
  std::vector<int> heirsOf(const std::vector<char>& weak) const
  {
    std::map<std::pair<int, int>, int> votes;
    for (int c = 0; c < cell_count_; ++c) {
      int cand[27], slot[27];
      const int nc = candidatesOf(c, cand, slot);
      if (nc < 2 || std::none_of(cand, cand + nc, [&](int r) { return weak[r] != 0; }))
        continue; // (labels of a cell with one candidate are never ambiguous)
      for (int k = grid_.start[c]; k < grid_.start[c + 1]; ++k) {
        const int l = label_[k];
        if (l < 0 || !(l & kAmbiguous) || !weak[l & ~kAmbiguous])
          continue;
        float best = p_.inlier_distance;
        int who = -1;
        for (int j = 0; j < nc; ++j) {
          const PlaneFit& f = out_.planes[cand[j]];
          const float e = std::abs(f.normal.dot(grid_.points[k]) - f.d);
          if (!weak[cand[j]] && e < best) {
            best = e;
            who = cand[j];
          }
        }
        if (who >= 0)
          ++votes[{l & ~kAmbiguous, who}];
      }
    }
    std::vector<int> heir(region_count_, -1), heir_votes(region_count_, 0);
    for (const auto& [pair, n] : votes)
      if (n > heir_votes[pair.first]) {
        heir[pair.first] = pair.second;
        heir_votes[pair.first] = n;
      }
    return heir;
  }

  /** The weak regions give their cells to a coplanar heir or are dropped; returns how many there were. */
  int absorbWeakRegions()
  {
    std::vector<double> saved(region_count_, 0.0);
    for (std::size_t j = 0; j < near_.size(); ++j)
      saved[alias_[near_[j]]] += gain_[j];
    const double min_gain = static_cast<double>(p_.min_plane_gain) * noise_sigma_ * noise_sigma_;
    std::vector<char> weak(region_count_, 0);
    int n_weak = 0;
    for (int i = 0; i < region_count_; ++i) {
      weak[i] = out_.planes[i].ok && out_.all[i].n > 0 && saved[i] < min_gain * out_.all[i].n;
      n_weak += weak[i];
    }
    if (n_weak == 0)
      return 0;
    const std::vector<int> heir = heirsOf(weak);
    std::vector<PlaneFit>& planes = out_.planes;
    for (int i = 0; i < region_count_; ++i) {
      if (!weak[i])
        continue;
      const PlaneFit& f = planes[i];
      const int h = heir[i];
      if (h >= 0 && std::abs(planes[h].normal.dot(f.normal)) >= cos_merge_ &&
          std::abs(planes[h].normal.dot(f.centroid) - planes[h].d) <= p_.inlier_distance)
        alias_[i] = h; // coplanar: a piece of the heir's surface
      planes[i].ok = false;
    }
    for (int i = 0; i < region_count_; ++i) {
      int a = i;
      while (alias_[a] != a)
        a = alias_[a];
      alias_[i] = a;
    }
    return n_weak;
  }

  const CellGrid& grid_;
  const Regions& regions_;
  const std::vector<CellResult>& cells_;
  const GridPlaneParams& p_;
  const float noise_sigma_;
  std::vector<int>& label_; ///< region of every point (with kAmbiguous until the end)
  const int region_count_, cell_count_;
  const float cos_merge_, t2_;
  RefinedRegions out_;
  std::vector<int> near_start_{0}, near_; ///< the regions near every cell: near_[near_start_[c], near_start_[c + 1])
  std::vector<int> one_slot_;             ///< cells with one candidate region: its index in near_ (-1 for the others)
  /** Per cell and candidate region (indexed like near_): what the region's plane saves the points it takes there,
    * sum of min(next plane's distance, inlier_distance)^2 - own distance^2. */
  std::vector<float> gain_;
  std::vector<int> alias_;                      ///< the region that took over a region's cells (itself when none did)
  std::vector<std::vector<CellPart>> parts_[2]; ///< the parts of the cells of two blocks
};

} // namespace

RefinedRegions
refineRegions(const CellGrid& grid, const Regions& regions, std::vector<PlaneFit> planes,
              const std::vector<CellResult>& cells, const GridPlaneParams& params, float noise_sigma,
              std::vector<int>& label)
{
  return Refinement(grid, regions, std::move(planes), cells, params, noise_sigma, label).run();
}

} // namespace grid_plane
} // namespace roomscan
