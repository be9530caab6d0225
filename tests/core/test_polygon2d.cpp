// SPDX-License-Identifier: BSD-3-Clause
// convexHull2d: the hull of many points (where the interior points are dropped before the sort) against the
// definition: every input point inside or on it, every vertex an input point, strictly convex, counter-clockwise.
#include <roomscan/polygon2d.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

template<typename Vec>
double
turn(const Vec& o, const Vec& a, const Vec& b)
{
  return (double(a.x()) - o.x()) * (double(b.y()) - o.y()) - (double(a.y()) - o.y()) * (double(b.x()) - o.x());
}

/** Checks h against the definition of the hull of points, with a tolerance for rounding [length^2]. */
template<typename Vec>
void
expectHullOf(const std::vector<Vec>& h, const std::vector<Vec>& points, double tolerance)
{
  ASSERT_GE(h.size(), 3u);
  for (std::size_t k = 0; k < h.size(); ++k) {
    EXPECT_NE(std::find(points.begin(), points.end(), h[k]), points.end()) << "vertex " << k << " is no input point";
    EXPECT_GT(turn(h[k], h[(k + 1) % h.size()], h[(k + 2) % h.size()]), 0.0) << "not strictly convex at " << k;
  }
  std::size_t outside = 0;
  for (const Vec& q : points)
    for (std::size_t k = 0; k < h.size(); ++k)
      if (turn(h[k], h[(k + 1) % h.size()], q) < -tolerance) {
        ++outside;
        break;
      }
  EXPECT_EQ(outside, 0u) << "points outside the hull: a vertex was lost";
}

/** A plane's inliers: a dense noisy rectangle with a notch, far from the origin like map coordinates. */
template<typename Vec>
std::vector<Vec>
inliers(double offset, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0.0, 4.0), y(0.0, 2.5);
  std::vector<Vec> out;
  while (out.size() < 40000) {
    const double a = x(rng), b = y(rng);
    if (a > 3.0 && b > 2.0)
      continue;
    out.emplace_back(offset + a, offset + b);
  }
  return out;
}

} // namespace

TEST(ConvexHull2d, ManyPointsGiveTheHullOfAllOfThemInFloatAndDouble)
{
  for (const double offset : {0.0, 100.0}) {
    const auto d = inliers<Eigen::Vector2d>(offset, 3);
    expectHullOf(roomscan::convexHull2d(d), d, 1e-9);
    const auto f = inliers<Eigen::Vector2f>(offset, 4);
    expectHullOf(roomscan::convexHull2d(f), f, offset > 0 ? 1e-3 : 1e-5);
  }
}

TEST(ConvexHull2d, PointsOnACircleAreAllVertices)
{
  // Every point is a vertex: the interior filter must drop none of them.
  std::vector<Eigen::Vector2d> circle;
  for (int k = 0; k < 500; ++k)
    circle.emplace_back(std::cos(2 * M_PI * k / 500.0), std::sin(2 * M_PI * k / 500.0));
  EXPECT_EQ(roomscan::convexHull2d(circle).size(), 500u);
}

TEST(ConvexHull2d, CollinearAndFewPoints)
{
  std::vector<Eigen::Vector2d> line;
  for (int k = 0; k < 100; ++k)
    line.emplace_back(k, 2 * k);
  EXPECT_EQ(roomscan::convexHull2d(line).size(), 2u); // the two ends
  EXPECT_EQ(roomscan::convexHull2d(std::vector<Eigen::Vector2d>{{1, 1}, {1, 1}}).size(), 1u);
}
