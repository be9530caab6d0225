// SPDX-License-Identifier: BSD-3-Clause
// Convex polygons and cell outlines in 2D (the hull itself is the core's convexHull2d).
#include "polygon.h"

#include <roomscan/segmentation/grid_plane_core.h>
#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <algorithm>
#include <limits>
#include <map>
#include <utility>

namespace roomscan {

namespace grid_plane {

ConvexPolygon::ConvexPolygon(const std::vector<Eigen::Vector2f>& v)
{
  if (v.size() < 3)
    return;
  lo = hi = v[0];
  for (std::size_t i = 0; i < v.size(); ++i) {
    lo = lo.cwiseMin(v[i]);
    hi = hi.cwiseMax(v[i]);
    const Eigen::Vector2f e = v[(i + 1) % v.size()] - v[i];
    const float len = e.norm();
    if (!(len > 0))
      continue;
    const Eigen::Vector2f n(-e.y() / len, e.x() / len);
    nx.push_back(n.x());
    ny.push_back(n.y());
    c.push_back(n.dot(v[i]));
  }
  edges = static_cast<int>(c.size());
  while (c.size() % 4 != 0) {
    nx.push_back(0.0f);
    ny.push_back(0.0f);
    c.push_back(-std::numeric_limits<float>::max());
  }
}

bool
insideConvex(const ConvexPolygon& poly, const Eigen::Vector2f& q, float margin)
{
  if (poly.edges < 3)
    return false;
  const float grow = std::max(0.0f, -margin);
  if (q.x() < poly.lo.x() - grow || q.y() < poly.lo.y() - grow || q.x() > poly.hi.x() + grow ||
      q.y() > poly.hi.y() + grow)
    return false;
  return !kernels::simd::outsideAnyHalfPlane(poly.nx.data(), poly.ny.data(), poly.c.data(), poly.c.size(), q.x(), q.y(),
                                             margin);
}

std::vector<Eigen::Vector2f>
cellOutline(const std::vector<Eigen::Vector2f>& pts, float res)
{
  if (pts.empty())
    return {};
  Eigen::Vector2f lo = pts[0], hi = pts[0];
  for (const auto& q : pts) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const int W = static_cast<int>((hi.x() - lo.x()) / res) + 1, H = static_cast<int>((hi.y() - lo.y()) / res) + 1;
  if (static_cast<long long>(W) * H > 4000000)
    return {};
  std::vector<int> grid(static_cast<std::size_t>(W) * H, 0);
  for (const auto& q : pts) {
    const int x = std::min(W - 1, static_cast<int>((q.x() - lo.x()) / res));
    const int y = std::min(H - 1, static_cast<int>((q.y() - lo.y()) / res));
    grid[static_cast<std::size_t>(y) * W + x] = 1;
  }
  // Largest 4-connected component.
  std::vector<int> comp(grid.size(), -1);
  int best = -1;
  std::size_t best_size = 0;
  std::vector<int> stack;
  for (int start = 0, c = 0; start < W * H; ++start) {
    if (!grid[start] || comp[start] >= 0)
      continue;
    std::size_t size = 0;
    stack.assign(1, start);
    comp[start] = c;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      ++size;
      const int x = k % W, y = k / W;
      const int nb[4] = {x > 0 ? k - 1 : -1, x + 1 < W ? k + 1 : -1, y > 0 ? k - W : -1, y + 1 < H ? k + W : -1};
      for (int j : nb)
        if (j >= 0 && grid[j] && comp[j] < 0) {
          comp[j] = c;
          stack.push_back(j);
        }
    }
    if (size > best_size) {
      best_size = size;
      best = c;
    }
    ++c;
  }
  auto occ = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && comp[y * W + x] == best; };
  // Directed boundary edges, counter-clockwise around the component, keyed by their start corner.
  std::multimap<std::pair<int, int>, std::pair<int, int>> edges;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (!occ(x, y))
        continue;
      if (!occ(x, y - 1))
        edges.insert({{x, y}, {x + 1, y}});
      if (!occ(x + 1, y))
        edges.insert({{x + 1, y}, {x + 1, y + 1}});
      if (!occ(x, y + 1))
        edges.insert({{x + 1, y + 1}, {x, y + 1}});
      if (!occ(x - 1, y))
        edges.insert({{x, y + 1}, {x, y}});
    }
  // Chain the loop starting at the lowest corner (on the outer boundary).
  std::vector<std::pair<int, int>> loop;
  auto it = edges.begin();
  const std::pair<int, int> first = it->first;
  std::pair<int, int> cur = first;
  while (true) {
    auto e = edges.find(cur);
    if (e == edges.end())
      break;
    loop.push_back(cur);
    cur = e->second;
    edges.erase(e);
    if (cur == first)
      break;
  }
  std::vector<Eigen::Vector2f> poly;
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = loop[(i + n - 1) % n];
    const auto& b = loop[i];
    const auto& c = loop[(i + 1) % n];
    if ((b.first - a.first) * (c.second - b.second) - (b.second - a.second) * (c.first - b.first) != 0)
      poly.emplace_back(lo.x() + b.first * res, lo.y() + b.second * res); // keep corners only
  }
  return poly;
}

} // namespace grid_plane
} // namespace roomscan
