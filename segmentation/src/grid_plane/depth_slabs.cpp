// SPDX-License-Identifier: BSD-3-Clause
// Step 7: the slabs that a depth camera's quantization cut an oblique surface into, joined.
#include "depth_slabs.h"
#include "grid_keys.h"
#include "moments.h"
#include "planes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>

namespace roomscan {
namespace grid_plane {

namespace {

constexpr float kSlabAngleDeg = 3.0f; ///< a slab's normal lies within this of the depth axis
constexpr float kMaxTiltDeg = 30.0f;  ///< beyond this tilt a surface's levels are narrower than a cell: no slabs
constexpr float kBandLevels = 2.0f;   ///< a joined plane keeps its slabs' points within this many level spacings
constexpr float kMinLevels = 0.5f;    ///< two slabs of one surface lie 0.5 to 1.5 level spacings apart
constexpr float kMaxLevels = 1.5f;
constexpr float kMaxRmsLevels = 0.8f; ///< the joint plane's rms, in level spacings at the deepest slab (see
                                      ///< mergeDepthSlabs)
constexpr float kDeg = 3.14159265358979f / 180.0f;

/** A plane facing the camera: its depth and its support cells (packed keys, ascending). */
struct Slab
{
  int plane;
  float depth;
  std::vector<std::uint64_t> cells;
  Moments moments; ///< of its inliers
};

std::vector<Slab>
slabsOf(const CellGrid& grid, const DepthQuantization& quant, const std::vector<Plane>& planes)
{
  std::vector<Slab> slabs;
  for (int i = 0; i < static_cast<int>(planes.size()); ++i) {
    const Plane& pl = planes[i];
    if (std::abs(pl.normal[quant.axis]) < std::cos(kSlabAngleDeg * kDeg))
      continue;
    Slab s{i, std::abs(pl.centroid[quant.axis] - grid.viewpoint[quant.axis]), {}, {}};
    for (const auto k : pl.inliers)
      s.moments.add(grid.points[k]);
    for (const auto& c : pl.support_cells)
      s.cells.push_back(packKey(c.x(), c.y(), c.z()));
    std::sort(s.cells.begin(), s.cells.end());
    slabs.push_back(std::move(s));
  }
  return slabs;
}

/** True when a support cell of a is one of the 26 neighbours of one of b (or the same cell). */
bool
touching(const Slab& a, const Slab& b)
{
  const Slab& few = a.cells.size() <= b.cells.size() ? a : b;
  const Slab& many = &few == &a ? b : a;
  for (const std::uint64_t k : few.cells) {
    const Eigen::Vector3i c = unpackKey(k);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (std::binary_search(many.cells.begin(), many.cells.end(), packKey(c.x() + dx, c.y() + dy, c.z() + dz)))
            return true;
  }
  return false;
}

/** The PCA plane of the slabs `members` (indices into slabs), and the level spacing at the deepest of them. */
PlaneFit
fitSlabs(const DepthQuantization& quant, const std::vector<Slab>& slabs, const std::vector<int>& members,
         float& spacing)
{
  Moments m;
  float deepest = 0;
  for (const int s : members) {
    m.add(slabs[s].moments);
    deepest = std::max(deepest, slabs[s].depth);
  }
  spacing = quant.levelSpacing(deepest);
  return fitPca(m);
}

/** The rms distance [m] of the slabs' points to fit (the smallest eigenvalue is their mean squared distance). */
float
rmsOf(const PlaneFit& fit)
{
  return fit.ok ? std::sqrt(std::max(0.0f, fit.eigenvalues.x())) : std::numeric_limits<float>::infinity();
}

/** The plane of the slabs `members` if it explains them as one surface seen through the quantization: tilted less
  * than kMaxTiltDeg from facing the camera, its rms under kMaxRmsLevels of the level spacing at the deepest. */
std::optional<PlaneFit>
explains(const DepthQuantization& quant, const std::vector<Slab>& slabs, const std::vector<int>& members)
{
  float spacing = 0;
  const PlaneFit f = fitSlabs(quant, slabs, members, spacing);
  if (!f.ok || std::abs(f.normal[quant.axis]) < std::cos(kMaxTiltDeg * kDeg) || rmsOf(f) > kMaxRmsLevels * spacing)
    return std::nullopt;
  return f;
}

/** True when slabs a and b lie one level apart (see kMinLevels) and touch. */
bool
neighbours(const DepthQuantization& quant, const Slab& a, const Slab& b)
{
  const float apart = std::abs(a.depth - b.depth);
  const float spacing = quant.levelSpacing(0.5f * (a.depth + b.depth));
  return apart >= kMinLevels * spacing && apart <= kMaxLevels * spacing && touching(a, b);
}

/** The slabs of `members` in chains of neighbours, each chain ascending. */
std::vector<std::vector<int>>
chains(const DepthQuantization& quant, const std::vector<Slab>& slabs, const std::vector<int>& members)
{
  const int n = static_cast<int>(members.size());
  std::vector<int> chain(n, -1);
  std::vector<std::vector<int>> out;
  for (int i = 0; i < n; ++i) {
    if (chain[i] >= 0)
      continue;
    chain[i] = static_cast<int>(out.size());
    std::vector<int> todo{i}, c;
    while (!todo.empty()) {
      const int k = todo.back();
      todo.pop_back();
      c.push_back(members[k]);
      for (int j = 0; j < n; ++j)
        if (chain[j] < 0 && neighbours(quant, slabs[members[k]], slabs[members[j]])) {
          chain[j] = chain[i];
          todo.push_back(j);
        }
    }
    std::sort(c.begin(), c.end());
    out.push_back(std::move(c));
  }
  return out;
}

/** The surfaces among the slabs. A chain of neighbouring slabs that one plane does not explain gives up the slab
  * without which the rest fits best (a door recessed a level or two behind its wall, say), and its chains are
  * judged again; the slabs given up form surfaces of their own in a next round. Chains of one slab are left out. */
std::vector<std::vector<int>>
surfaces(const DepthQuantization& quant, const std::vector<Slab>& slabs)
{
  std::vector<std::vector<int>> out;
  std::vector<int> round(slabs.size());
  std::iota(round.begin(), round.end(), 0);
  while (round.size() > 1) {
    std::vector<int> given_up;
    std::vector<std::vector<int>> todo = chains(quant, slabs, round);
    while (!todo.empty()) {
      std::vector<int> c = std::move(todo.back());
      todo.pop_back();
      if (c.size() < 2) {
        given_up.insert(given_up.end(), c.begin(), c.end());
        continue;
      }
      if (explains(quant, slabs, c)) {
        out.push_back(std::move(c));
        continue;
      }
      std::size_t worst = 0;
      float best_rms = std::numeric_limits<float>::infinity();
      for (std::size_t k = 0; k < c.size(); ++k) {
        std::vector<int> rest = c;
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k));
        float spacing = 0;
        const float rms = rmsOf(fitSlabs(quant, slabs, rest, spacing));
        if (rms < best_rms) {
          best_rms = rms;
          worst = k;
        }
      }
      given_up.push_back(c[worst]);
      c.erase(c.begin() + static_cast<std::ptrdiff_t>(worst));
      for (auto& part : chains(quant, slabs, c))
        todo.push_back(std::move(part));
    }
    if (given_up.size() >= round.size())
      break; // (nothing found this round: the next would be the same)
    std::sort(given_up.begin(), given_up.end());
    round = std::move(given_up);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/** The plane of the slabs `members`, fitted f, with all their inliers and support cells; widest_band becomes at
  * least the band it keeps them in [m]. */
Plane
jointPlane(const CellGrid& grid, const DepthQuantization& quant, const GridPlaneParams& p,
           const std::vector<Slab>& slabs, const std::vector<int>& members, const PlaneFit& f,
           const std::vector<Plane>& planes, float& widest_band)
{
  Plane joint;
  float deepest = 0;
  for (const int s : members) {
    deepest = std::max(deepest, slabs[s].depth);
    const Plane& pl = planes[slabs[s].plane];
    joint.inliers.insert(joint.inliers.end(), pl.inliers.begin(), pl.inliers.end());
    joint.support_cells.insert(joint.support_cells.end(), pl.support_cells.begin(), pl.support_cells.end());
  }
  joint.normal = f.normal;
  joint.d = f.d;
  joint.centroid = f.centroid;
  joint.eigenvalues = f.eigenvalues;
  joint.setInPlaneAxes(f.major);
  std::sort(joint.support_cells.begin(), joint.support_cells.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  joint.support_cells.erase(std::unique(joint.support_cells.begin(), joint.support_cells.end()),
                            joint.support_cells.end());
  // The staircase reaches half a level spacing off the plane on either side, the camera's noise and distortion
  // further: the bounds keep what lies within kBandLevels spacings (3 sigma of the noise that kMaxRmsLevels allows).
  GridPlaneParams wide = p;
  wide.inlier_distance = std::max(p.inlier_distance, kBandLevels * quant.levelSpacing(deepest));
  widest_band = std::max(widest_band, wide.inlier_distance);
  boundPlane(grid, wide, joint);
  return joint;
}

} // namespace

int
mergeDepthSlabs(const CellGrid& grid, const DepthQuantization& quant, const GridPlaneParams& p,
                std::vector<Plane>& planes, float& widest_band)
{
  widest_band = p.inlier_distance;
  if (!quant.found())
    return 0;
  const std::vector<Slab> slabs = slabsOf(grid, quant, planes);
  std::vector<Plane> joined;
  std::vector<bool> gone(planes.size(), false);
  int merges = 0;
  for (const auto& members : surfaces(quant, slabs)) {
    const std::optional<PlaneFit> f = explains(quant, slabs, members);
    for (const int s : members)
      gone[slabs[s].plane] = true;
    merges += static_cast<int>(members.size()) - 1;
    joined.push_back(jointPlane(grid, quant, p, slabs, members, *f, planes, widest_band));
  }
  if (merges == 0)
    return 0;
  std::vector<Plane> out;
  for (std::size_t i = 0; i < planes.size(); ++i)
    if (!gone[i])
      out.push_back(std::move(planes[i]));
  for (auto& pl : joined)
    out.push_back(std::move(pl));
  std::stable_sort(out.begin(), out.end(),
                   [](const Plane& a, const Plane& b) { return a.inliers.size() > b.inliers.size(); });
  for (int g = 0; g < static_cast<int>(out.size()); ++g)
    out[g].id = g;
  planes = std::move(out);
  return merges;
}

} // namespace grid_plane
} // namespace roomscan
