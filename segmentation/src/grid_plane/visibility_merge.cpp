// SPDX-License-Identifier: BSD-3-Clause
// Step 5: the visibility merge of coplanar regions.
#include "visibility_merge.h"
#include "direction_bins.h"
#include "polygon.h"

#include <roomscan/polygon2d.h>

#include <pcl/console/print.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <utility>

namespace roomscan {
namespace grid_plane {

namespace {

constexpr int kVoteSamples = 8; ///< points cast per cell near a gap

/** The ray samples: the centroid of every occupied cell; every cell is one vote (dense cells near the sensor must
  * not outvote the rest). */
std::vector<Eigen::Vector3f>
rayEnds(const CellGrid& grid)
{
  std::vector<Eigen::Vector3f> ray_end(grid.cells());
#pragma omp parallel for schedule(static) num_threads(grid.threads)
  for (int c = 0; c < grid.cells(); ++c) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (int k = grid.start[c]; k < grid.start[c + 1]; ++k)
      s += grid.points[k].cast<double>();
    ray_end[c] = (s / std::max(1, grid.count(c))).cast<float>();
  }
  return ray_end;
}

/** The box of every region's samples, and their convex hull, found once in the region's own plane: projected onto
  * the plane of a pair (an affine map of the region's plane) it is the hull of the projected samples. */
struct RegionShapes
{
  std::vector<Eigen::AlignedBox3f> box;
  std::vector<std::vector<Eigen::Vector3f>> hull;
};

RegionShapes
regionShapes(const RefinedRegions& refined)
{
  const int region_count = static_cast<int>(refined.planes.size());
  RegionShapes out;
  out.box.resize(region_count);
  out.hull.resize(region_count);
  for (int r = 0; r < region_count; ++r) {
    for (const auto& x : refined.samples[r])
      out.box[r].extend(x);
    const PlaneFit& f = refined.planes[r];
    if (!f.ok) {
      out.hull[r] = refined.samples[r];
      continue;
    }
    const Eigen::Vector3f u = f.major, v = f.normal.cross(f.major);
    std::vector<Eigen::Vector2f> q;
    q.reserve(refined.samples[r].size());
    for (const auto& x : refined.samples[r])
      q.emplace_back((x - f.centroid).dot(u), (x - f.centroid).dot(v));
    for (const auto& h : convexHull2d(std::move(q)))
      out.hull[r].push_back(f.centroid + h.x() * u + h.y() * v);
  }
  return out;
}

/** True for two parts of one surface that a scanner's calibration bent (a rotating scanner's ceiling comes out as
  * parts a few degrees apart, each flat within the noise): both large enough to be planes on their own (cells_a,
  * cells_b support cells), less than bent_merge_angle_deg apart, and where they meet (taken halfway between their
  * centroids) within merge_distance of each other. The larger plane extrapolated to the smaller one's centroid,
  * metres away, is off by sin(angle) times that distance. Whether one plane then explains both is gapView()'s test. */
bool
bentParts(const PlaneFit& fa, std::size_t cells_a, const PlaneFit& fb, std::size_t cells_b, const GridPlaneParams& p)
{
  if (!(p.bent_merge_angle_deg > 0) || !fa.ok || !fb.ok || static_cast<int>(std::min(cells_a, cells_b)) < p.min_cells)
    return false;
  const float cos_ab = fa.normal.dot(fb.normal);
  if (std::abs(cos_ab) < std::cos(p.bent_merge_angle_deg * static_cast<float>(M_PI) / 180.0f))
    return false;
  const Eigen::Vector3f mid = 0.5f * (fa.centroid + fb.centroid);
  const float ra = fa.normal.dot(mid) - fa.d, rb = fb.normal.dot(mid) - fb.d;
  return std::abs(ra - std::copysign(1.0f, cos_ab) * rb) <= p.merge_distance;
}

/** The coplanar region pairs near each other. Coplanar: the smaller region's centroid lies on the larger one's
  * plane (the small one's own plane is too uncertain to be extrapolated to the large one's centroid metres away). */
std::vector<std::pair<int, int>>
coplanarPairs(const RefinedRegions& refined, const RegionShapes& shapes, const GridPlaneParams& p, float cos_merge)
{
  const int region_count = static_cast<int>(refined.planes.size());
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < region_count; ++a)
    for (int b = a + 1; b < region_count; ++b) {
      if (static_cast<int>(refined.support[a].size() + refined.support[b].size()) < p.min_cells)
        continue; // both pieces too small to ever form a plane
      const Eigen::AlignedBox3f &box_a = shapes.box[a], &box_b = shapes.box[b];
      if (box_a.isEmpty() || box_b.isEmpty() || box_a.exteriorDistance(box_b) > p.max_merge_gap)
        continue; // too far apart to be one surface broken up by shadows
      const bool a_larger = refined.clear[a].n >= refined.clear[b].n;
      const PlaneFit& larger = refined.planes[a_larger ? a : b];
      const PlaneFit& smaller = refined.planes[a_larger ? b : a];
      if (!larger.ok || !smaller.ok || std::abs(larger.normal.dot(smaller.normal)) < cos_merge)
        continue;
      const float offset = std::abs(larger.normal.dot(smaller.centroid) - larger.d);
      if (offset > p.merge_distance &&
          !bentParts(refined.planes[a], refined.support[a].size(), refined.planes[b], refined.support[b].size(), p)) {
        if (offset < 4 * p.merge_distance)
          PCL_DEBUG("[roomscan::GridPlaneSegmentation] regions %d and %d: parallel, %.3f m apart\n", a, b, offset);
        continue;
      }
      pairs.emplace_back(a, b);
    }
  return pairs;
}

/** A coplanar pair seen in its joint plane: the hulls of both regions and of both together, and where rays from
  * the sensor cross the plane. */
struct GapView
{
  PlaneFit plane;
  Eigen::Vector3f u, v, viewpoint;
  float view_d, view_side; ///< the plane's offset from the viewpoint; view_side makes `behind` positive beyond it
  ConvexPolygon ha, hb, hab;

  Eigen::Vector2f to2(const Eigen::Vector3f& x) const
  {
    return Eigen::Vector2f((x - plane.centroid).dot(u), (x - plane.centroid).dot(v));
  }
  /** Where the ray from the viewpoint to `end` crosses the plane; s = 1 when it ends on the plane. */
  std::optional<Eigen::Vector2f> cross(const Eigen::Vector3f& end, float& s) const
  {
    const Eigen::Vector3f dir = end - viewpoint;
    const float denom = plane.normal.dot(dir);
    if (std::abs(denom) < 1e-6f)
      return std::nullopt;
    s = view_d / denom;
    if (s <= 0)
      return std::nullopt;
    return to2(viewpoint + s * dir);
  }
};

/** The pair's GapView; none when one plane does not explain both: the rms distance of their points to the joint
  * plane (from the moments) must stay within half the inlier distance (two pieces of a curved wall 10 deg apart
  * do not). */
std::optional<GapView>
gapView(int a, int b, const RefinedRegions& refined, const RegionShapes& shapes, const GridPlaneParams& p,
        const Eigen::Vector3f& viewpoint)
{
  Moments both = refined.clear[a];
  both.add(refined.clear[b]);
  const PlaneFit joint = fitPca(both);
  if (!joint.ok || joint.eigenvalues[0] > 0.25f * p.inlier_distance * p.inlier_distance)
    return std::nullopt;
  const Eigen::Vector3f u = joint.major, v = joint.normal.cross(joint.major);
  const float view_d = joint.d - joint.normal.dot(viewpoint);
  GapView g{
    joint, u, v, viewpoint, view_d, view_d < 0 ? 1.0f : -1.0f, ConvexPolygon({}), ConvexPolygon({}), ConvexPolygon({})};
  std::vector<Eigen::Vector2f> sa, sb;
  for (const auto& x : shapes.hull[a])
    sa.push_back(g.to2(x));
  for (const auto& x : shapes.hull[b])
    sb.push_back(g.to2(x));
  std::vector<Eigen::Vector2f> sab = sa;
  sab.insert(sab.end(), sb.begin(), sb.end());
  g.ha = ConvexPolygon(convexHull2d(sa));
  g.hb = ConvexPolygon(convexHull2d(sb));
  g.hab = ConvexPolygon(convexHull2d(sab));
  return g;
}

/** The cells to test: those whose centroid ray may cross the plane within hab grown by a cell (inside its bounding
  * rectangle R). Their directions lie in the cone over R, bounded in azimuth and elevation by samples of R's
  * boundary; when the cone holds a pole (or is wider than pi) every azimuth is tested. */
void
cellsInCone(const GapView& g, const DirectionBins& bins, int cells, float cell_size, std::vector<int>& out)
{
  const Eigen::Vector2f lo = g.hab.lo - Eigen::Vector2f::Constant(cell_size),
                        hi = g.hab.hi + Eigen::Vector2f::Constant(cell_size);
  const Eigen::Vector3f& viewpoint = g.viewpoint;
  if (g.hab.edges < 3) { // degenerate: every cell
    out.resize(cells);
    std::iota(out.begin(), out.end(), 0);
    return;
  }
  bool pole[2] = {false, false}; // does the ray straight down / up cross R?
  for (int up = 0; up < 2; ++up) {
    float t = 0;
    const auto x = g.cross(viewpoint + Eigen::Vector3f(0, 0, up ? 1.0f : -1.0f), t);
    pole[up] = x && x->x() >= lo.x() && x->y() >= lo.y() && x->x() <= hi.x() && x->y() <= hi.y();
  }
  const Eigen::Vector3f mid = g.plane.centroid + 0.5f * (lo.x() + hi.x()) * g.u + 0.5f * (lo.y() + hi.y()) * g.v;
  const float az_ref = std::atan2(mid.y() - viewpoint.y(), mid.x() - viewpoint.x());
  float az0 = 0, az1 = 0, el0 = 10, el1 = -10;
  constexpr int kSteps = 16;
  for (int e = 0; e < 4; ++e)
    for (int k = 0; k < kSteps; ++k) {
      const float f = static_cast<float>(k) / kSteps;
      const Eigen::Vector2f q = e == 0   ? Eigen::Vector2f(lo.x() + f * (hi.x() - lo.x()), lo.y())
                                : e == 1 ? Eigen::Vector2f(hi.x(), lo.y() + f * (hi.y() - lo.y()))
                                : e == 2 ? Eigen::Vector2f(hi.x() - f * (hi.x() - lo.x()), hi.y())
                                         : Eigen::Vector2f(lo.x(), hi.y() - f * (hi.y() - lo.y()));
      const Eigen::Vector3f d = g.plane.centroid + q.x() * g.u + q.y() * g.v - viewpoint;
      const float daz = std::remainder(std::atan2(d.y(), d.x()) - az_ref, 2.0f * static_cast<float>(M_PI));
      const float el = std::atan2(d.z(), std::hypot(d.x(), d.y()));
      az0 = std::min(az0, daz);
      az1 = std::max(az1, daz);
      el0 = std::min(el0, el);
      el1 = std::max(el1, el);
    }
  if (pole[0] || pole[1] || az1 - az0 > 0.9f * static_cast<float>(M_PI)) {
    // Every azimuth; the elevations still end at R's boundary, or at the pole the cone holds (the floor below the
    // sensor: no cell above the horizon of R's rim can cross it).
    bins.collectElevations(pole[0] ? -0.5f * static_cast<float>(M_PI) : el0,
                           pole[1] ? 0.5f * static_cast<float>(M_PI) : el1, out);
  } else {
    bins.collect(az_ref + az0, az_ref + az1, el0, el1, out);
  }
}

struct Votes
{
  bool ok = false; ///< the pair has a GapView
  double see = 0, hidden = 0, on_plane = 0;
};

/** The votes of the rays towards the gap. A cell whose centroid ray lands near the gap (within a cell) has up to
  * kVoteSamples of its points cast, in cell order (so that the sums do not depend on the bins); every cell weighs 1
  * in total, shared by them. */
Votes
castVotes(const CellGrid& grid, const Regions& regions, const GapView& g, int a, int b,
          const std::vector<Eigen::Vector3f>& ray_end, const std::vector<int>& candidates, const GridPlaneParams& p,
          std::vector<int>& near_gap)
{
  near_gap.clear();
  for (int c : candidates) {
    if (regions.region_of[c] == a || regions.region_of[c] == b)
      continue; // its ray ends on the plane, within a or b
    float s = 0;
    const auto xc = g.cross(ray_end[c], s);
    // (Most of the remaining rays cross the plane far from both: the test against the joint hull comes first.)
    if (!xc || !insideConvex(g.hab, *xc, -p.cell_size) || insideConvex(g.ha, *xc, p.cell_size) ||
        insideConvex(g.hb, *xc, p.cell_size))
      continue;
    near_gap.push_back(c);
  }
  std::sort(near_gap.begin(), near_gap.end());
  const float half = 0.5f * p.cell_size; // the hulls come from cell centroids: grown by half a cell
  const PlaneFit& joint = g.plane;
  Votes v;
  v.ok = true;
  for (int c : near_gap) {
    float s = 0;
    const int n_cell = grid.count(c);
    const int stride = (n_cell + kVoteSamples - 1) / kVoteSamples;
    const double w = 1.0 / ((n_cell + stride - 1) / stride);
    for (int k = grid.start[c]; k < grid.start[c + 1]; k += stride) {
      const Eigen::Vector3f& x_end = grid.points[k];
      const auto x = g.cross(x_end, s);
      if (!x || insideConvex(g.ha, *x, -half) || insideConvex(g.hb, *x, -half) || !insideConvex(g.hab, *x, 0.0f))
        continue;
      // Depth of the ray's end behind the plane along the normal (along the ray a far wall's own noise would look
      // deep for grazing rays), and along the ray (a recess is entered at a moderate angle, while a surface seen
      // through a gap and lying a little lower, such as a wall behind two desks, is reached far beyond it).
      const float behind = g.view_side * (joint.d - joint.normal.dot(x_end));
      const float behind_ray = (1.0f - s) * (x_end - g.viewpoint).norm();
      if (behind > std::max(p.recess_depth, p.inlier_distance) ||
          (behind > p.inlier_distance && behind_ray > 2.0f * p.recess_depth))
        v.see += w;
      else if (behind < -p.inlier_distance)
        v.hidden += w;
      else
        v.on_plane += w; // the surface itself continues in the gap, or a shallow recess (door, niche) does
    }
  }
  return v;
}

/** The votes of every pair, in parallel (each pair on its own). */
std::vector<Votes>
voteOnPairs(const CellGrid& grid, const Regions& regions, const RefinedRegions& refined, const RegionShapes& shapes,
            const std::vector<std::pair<int, int>>& pairs, const GridPlaneParams& p)
{
  const std::vector<Eigen::Vector3f> ray_end = rayEnds(grid);
  const DirectionBins bins(ray_end, grid.viewpoint);
  std::vector<Votes> votes(pairs.size());
#pragma omp parallel num_threads(grid.threads)
  {
    std::vector<int> candidates, near_gap;
#pragma omp for schedule(dynamic, 1)
    for (std::size_t pi = 0; pi < pairs.size(); ++pi) {
      const int a = pairs[pi].first, b = pairs[pi].second;
      const std::optional<GapView> g = gapView(a, b, refined, shapes, p, grid.viewpoint);
      if (!g)
        continue;
      cellsInCone(*g, bins, grid.cells(), p.cell_size, candidates);
      votes[pi] = castVotes(grid, regions, *g, a, b, ray_end, candidates, p, near_gap);
    }
  }
  return votes;
}

} // namespace

MergedRegions
mergeHiddenGaps(const CellGrid& grid, const Regions& regions, const RefinedRegions& refined, const GridPlaneParams& p)
{
  const int region_count = static_cast<int>(refined.planes.size());
  MergedRegions out;
  std::vector<int>& parent = out.root;
  parent.resize(region_count);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int a) {
    while (parent[a] != a)
      a = parent[a] = parent[parent[a]];
    return a;
  };
  if (p.visibility_merge && region_count > 1) {
    const float cos_merge = std::cos(p.merge_angle_deg * static_cast<float>(M_PI) / 180.0f);
    const RegionShapes shapes = regionShapes(refined);
    const std::vector<std::pair<int, int>> pairs = coplanarPairs(refined, shapes, p, cos_merge);
    const std::vector<Votes> votes = voteOnPairs(grid, regions, refined, shapes, pairs, p);
    std::vector<std::pair<int, int>> merge_pairs, apart_pairs; // the verdicts, in pair order
    for (std::size_t pi = 0; pi < pairs.size(); ++pi) {
      const int a = pairs[pi].first, b = pairs[pi].second;
      const auto [ok, see, hidden, on_plane] = votes[pi];
      if (!ok)
        continue;
      const bool apart = see >= 1.0 && see >= p.see_through_ratio * (see + hidden + on_plane);
      PCL_DEBUG("[roomscan::GridPlaneSegmentation] coplanar regions %d (%zu cells) and %d (%zu cells): gap seen "
                "through by %.1f cells, hidden by %.1f, on the plane %.1f: %s\n",
                a, refined.support[a].size(), b, refined.support[b].size(), see, hidden, on_plane,
                apart ? "kept apart" : "merged");
      (apart ? apart_pairs : merge_pairs).emplace_back(a, b);
    }
    out.kept_apart = apart_pairs.size();
    // Merge, but never join two groups that contain a pair the sensor saw apart, nor two groups that fail the
    // coplanarity test of a pair as wholes (merging is not transitive): a small region where two surfaces meet (a
    // wall and a door recessed behind it) can have its centroid on both planes, and would chain them into one.
    // For two single regions the test is the pair's own (a region's plane is the fit of its clear moments).
    std::vector<Moments> group_moments(refined.clear.begin(), refined.clear.end()); // at every group's root
    std::vector<std::size_t> group_cells(region_count);                             // at every group's root
    for (int i = 0; i < region_count; ++i)
      group_cells[i] = refined.support[i].size();
    auto coplanarGroups = [&](int ra, int rb) {
      const bool a_larger = group_moments[ra].n >= group_moments[rb].n;
      const PlaneFit larger = fitPca(group_moments[a_larger ? ra : rb]),
                     smaller = fitPca(group_moments[a_larger ? rb : ra]);
      return larger.ok && smaller.ok && std::abs(larger.normal.dot(smaller.normal)) >= cos_merge &&
             (std::abs(larger.normal.dot(smaller.centroid) - larger.d) <= p.merge_distance ||
              bentParts(larger, group_cells[a_larger ? ra : rb], smaller, group_cells[a_larger ? rb : ra], p));
    };
    for (const auto& [a, b] : merge_pairs) {
      const int ra = root(a), rb = root(b);
      if (ra == rb)
        continue;
      const bool conflict = std::any_of(apart_pairs.begin(), apart_pairs.end(), [&](const auto& q) {
        const int x = root(q.first), y = root(q.second);
        return (x == ra && y == rb) || (x == rb && y == ra);
      });
      if (conflict || !coplanarGroups(ra, rb))
        continue;
      ++out.merges;
      parent[rb] = ra;
      group_moments[ra].add(group_moments[rb]);
      group_cells[ra] += group_cells[rb];
    }
  }
  for (int i = 0; i < region_count; ++i)
    parent[i] = root(i);
  return out;
}

} // namespace grid_plane
} // namespace roomscan
