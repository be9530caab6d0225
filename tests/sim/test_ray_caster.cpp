// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/sim/ray_caster.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using roomscan::RayCaster;
using roomscan::RayHit;
using roomscan::Shape;

namespace {

/** The six inner faces of the box room [-a, a] x [-b, b] x [-c, c] as parallelograms, face ids 0..5. */
std::vector<Shape>
boxRoom(double a, double b, double c)
{
  std::vector<Shape> s;
  auto rect = [&](Eigen::Vector3d o, Eigen::Vector3d e1, Eigen::Vector3d e2) {
    Shape r;
    r.type = Shape::Type::parallelogram;
    r.face = static_cast<int>(s.size());
    r.o = o;
    r.e1 = e1;
    r.e2 = e2;
    s.push_back(r);
  };
  rect({a, -b, -c}, {0, 2 * b, 0}, {0, 0, 2 * c});
  rect({-a, -b, -c}, {0, 2 * b, 0}, {0, 0, 2 * c});
  rect({-a, b, -c}, {2 * a, 0, 0}, {0, 0, 2 * c});
  rect({-a, -b, -c}, {2 * a, 0, 0}, {0, 0, 2 * c});
  rect({-a, -b, c}, {2 * a, 0, 0}, {0, 2 * b, 0});
  rect({-a, -b, -c}, {2 * a, 0, 0}, {0, 2 * b, 0});
  return s;
}

Shape
triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, int face)
{
  Shape t;
  t.type = Shape::Type::triangle;
  t.face = face;
  t.o = a;
  t.e1 = b - a;
  t.e2 = c - a;
  return t;
}

Shape
box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, double yaw, int face)
{
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Shape b;
  b.type = Shape::Type::box;
  b.face = face;
  b.o = centre;
  b.e1 = R.col(0) * half.x();
  b.e2 = R.col(1) * half.y();
  b.e3 = R.col(2) * half.z();
  return b;
}

/** n random triangles in the cube [-extent, extent]^3: mostly small, some large, some slivers. */
std::vector<Shape>
triangleSoup(std::mt19937& rng, int n, double extent)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Shape> soup;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c(u(rng) * extent, u(rng) * extent, u(rng) * extent);
    const double size = i % 17 == 0 ? extent : 0.05 * extent;
    const Eigen::Vector3d a = c + size * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d b = c + size * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d d = i % 11 == 0 ? Eigen::Vector3d(a + 1e-7 * (b - a)) // sliver
                                          : Eigen::Vector3d(c + size * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    soup.push_back(triangle(a, b, d, i));
  }
  return soup;
}

/** The hierarchy must give exactly the brute-force answer: same shape, same face, same double distance. */
::testing::AssertionResult
sameHit(const RayCaster& rc, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t, RayHit* out = nullptr)
{
  const RayHit a = rc.cast(o, d, max_t), b = rc.castBruteForce(o, d, max_t);
  if (out)
    *out = a;
  if (a.face == b.face && a.shape == b.shape && (a.face < 0 || a.t == b.t))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "o = " << o.transpose() << ", d = " << d.transpose() << ": hierarchy "
                                       << a.shape << " / " << a.face << " at " << a.t << ", brute force " << b.shape
                                       << " / " << b.face << " at " << b.t;
}

/** A ray from o through p (unit direction), or a random one when p == o. */
Eigen::Vector3d
towards(const Eigen::Vector3d& o, const Eigen::Vector3d& p)
{
  return (p - o).normalized();
}

} // namespace

TEST(RayCaster, DistancesToABoxRoomFromItsCentreAreAnalytic)
{
  RayCaster rc;
  rc.build(boxRoom(4.0, 3.0, 1.5));
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double expected = std::min({4.0 / std::abs(d.x()), 3.0 / std::abs(d.y()), 1.5 / std::abs(d.z())});
    const auto hit = rc.cast(Eigen::Vector3d::Zero(), d);
    ASSERT_GE(hit.face, 0);
    EXPECT_NEAR(hit.t, expected, 1e-9);
  }
  EXPECT_EQ(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()).face, 0);
  EXPECT_EQ(rc.cast(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitZ()).face, 5);
  EXPECT_LT(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 3.0).face, 0); // beyond max_t
}

TEST(RayCaster, BoxCylinderDiscAndHoleAgreeWithBruteForce)
{
  std::vector<Shape> shapes = boxRoom(5.0, 5.0, 2.0);
  shapes[0].holes.emplace_back(0.4, 0.0, 0.6, 0.5); // a door-sized hole in the +x wall
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.5, 3.5);
  for (int i = 0; i < 60; ++i) {
    Shape b;
    b.type = Shape::Type::box;
    b.face = 100 + 6 * i;
    b.o = {u(rng), u(rng), u(rng) / 3.0};
    const Eigen::Matrix3d R = Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    b.e1 = R.col(0) * 0.3;
    b.e2 = R.col(1) * 0.2;
    b.e3 = R.col(2) * 0.1;
    shapes.push_back(b);
  }
  Shape cyl;
  cyl.type = Shape::Type::cylinder;
  cyl.face = 50;
  cyl.o = {1.0, 1.0, -2.0};
  cyl.e1 = Eigen::Vector3d::UnitZ();
  cyl.r = 0.3;
  cyl.h = 4.0;
  shapes.push_back(cyl);
  Shape disc;
  disc.type = Shape::Type::disc;
  disc.face = 51;
  disc.o = {-1.0, 0.5, -1.0};
  disc.e3 = Eigen::Vector3d::UnitZ();
  disc.r = 0.5;
  shapes.push_back(disc);
  RayCaster rc;
  rc.build(shapes);
  int hits_on_objects = 0, through_hole = 0;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d o(0.1, -0.2, 0.3);
    const Eigen::Vector3d d = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const auto a = rc.cast(o, d), b = rc.castBruteForce(o, d);
    ASSERT_EQ(a.face, b.face) << i;
    if (a.face >= 0) {
      ASSERT_NEAR(a.t, b.t, 1e-12);
    }
    hits_on_objects += a.face >= 50 ? 1 : 0;
    through_hole += a.face < 0 ? 1 : 0;
  }
  EXPECT_GT(hits_on_objects, 100);
  EXPECT_GT(through_hole, 10); // rays leave through the hole: no hit
}

TEST(RayCaster, CylinderAndBoxHitsAreExact)
{
  Shape cyl;
  cyl.type = Shape::Type::cylinder;
  cyl.face = 1;
  cyl.o = {3.0, 0.0, -1.0};
  cyl.e1 = Eigen::Vector3d::UnitZ();
  cyl.r = 0.5;
  cyl.h = 2.0;
  Shape box;
  box.type = Shape::Type::box;
  box.face = 10;
  box.o = {0.0, 4.0, 0.0};
  box.e1 = {0.5, 0, 0};
  box.e2 = {0, 1.0, 0};
  box.e3 = {0, 0, 0.25};
  RayCaster rc;
  rc.build({cyl, box});
  auto h = rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(h.face, 1);
  EXPECT_NEAR(h.t, 2.5, 1e-12);
  h = rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  EXPECT_EQ(h.face, 10 + 3); // enters through the box's -y face
  EXPECT_NEAR(h.t, 3.0, 1e-12);
  EXPECT_LT(rc.cast(Eigen::Vector3d(0, 0, 5), Eigen::Vector3d::UnitX()).face, 0);
}

TEST(RayCaster, TrianglesAndEmptyScenes)
{
  RayCaster empty;
  empty.build({});
  EXPECT_LT(empty.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()).face, 0);
  Shape t;
  t.type = Shape::Type::triangle;
  t.face = 4;
  t.o = {2, -1, -1};
  t.e1 = {0, 2, 0};
  t.e2 = {0, 0, 2};
  RayCaster rc;
  rc.build({t});
  const auto h = rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, -0.2, -0.2).normalized());
  EXPECT_EQ(h.face, 4);
  EXPECT_NEAR(h.t, 2.0 * Eigen::Vector3d(1, -0.2, -0.2).norm(), 1e-12);
  EXPECT_LT(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0.4, 0.4).normalized()).face, 0);
}

TEST(RayCaster, TriangleSoupsAgreeExactlyWithBruteForce)
{
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  int hits = 0, misses = 0;
  for (const int n : {1, 2, 5, 37, 400, 5000}) {
    RayCaster rc;
    rc.build(triangleSoup(rng, n, 2.0));
    ASSERT_EQ(rc.size(), static_cast<std::size_t>(n));
    EXPECT_GT(rc.nodeCount(), 0u);
    EXPECT_GT(rc.depth(), 0);
    const int rays = n >= 400 ? 1500 : 300;
    for (int i = 0; i < rays; ++i) {
      // Origins inside and outside the soup; directions random, at a vertex, at an edge or at a centroid.
      const Eigen::Vector3d o = Eigen::Vector3d(u(rng), u(rng), u(rng)) * (i % 2 == 0 ? 1.5 : 6.0);
      const Shape& target = rc.shapes()[static_cast<std::size_t>(i) % rc.size()];
      Eigen::Vector3d d;
      switch (i % 4) {
        case 0:
          d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
          break;
        case 1:
          d = towards(o, target.o + target.e1); // exactly at a vertex
          break;
        case 2:
          d = towards(o, target.o + 0.5 * target.e2); // on an edge
          break;
        default:
          d = towards(o, target.o + (target.e1 + target.e2) / 3.0);
      }
      RayHit hit;
      ASSERT_TRUE(sameHit(rc, o, d, std::numeric_limits<double>::infinity(), &hit)) << "n = " << n << ", ray " << i;
      (hit.face >= 0 ? hits : misses) += 1;
      if (hit.face >= 0) { // a limit just at and just beyond the hit
        ASSERT_TRUE(sameHit(rc, o, d, hit.t)) << "n = " << n << ", ray " << i;
        ASSERT_TRUE(sameHit(rc, o, d, std::nextafter(hit.t, 1e300))) << "n = " << n << ", ray " << i;
        EXPECT_EQ(rc.cast(o, d, std::nextafter(hit.t, 1e300)).t, hit.t);
        EXPECT_LT(rc.cast(o, d, hit.t).face < 0 ? 0.0 : rc.cast(o, d, hit.t).t, hit.t); // strictly below max_t
      }
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 300);
}

TEST(RayCaster, AxisParallelAndGrazingRaysAgreeWithBruteForce)
{
  // Axis-aligned boxes on a grid, flat axis-aligned rectangles (zero-thickness bounds) and triangles in axis
  // planes: rays along the axes (zero direction components), in the planes of the flat shapes, from their
  // faces and along their edges.
  std::vector<Shape> shapes = boxRoom(6.0, 6.0, 3.0);
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) {
      shapes.push_back(box({2.0 * i, 2.0 * j, 0.0}, {0.5, 0.25, 0.5}, 0.0, 100 + 6 * static_cast<int>(shapes.size())));
      Shape flat;
      flat.type = Shape::Type::parallelogram;
      flat.face = 1000 + static_cast<int>(shapes.size());
      flat.o = {2.0 * i + 0.75, 2.0 * j - 0.5, -1.0};
      flat.e1 = {0.0, 1.0, 0.0};
      flat.e2 = {0.0, 0.0, 2.0};
      shapes.push_back(flat);
      shapes.push_back(triangle({2.0 * i - 1.0, 2.0 * j, 1.0}, {2.0 * i - 0.5, 2.0 * j, 1.0},
                                {2.0 * i - 1.0, 2.0 * j + 0.5, 1.0}, 2000 + static_cast<int>(shapes.size())));
    }
  RayCaster rc;
  rc.build(shapes);
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
  int hits = 0, on_objects = 0;
  // Origins on a lattice that contains the box faces (+-0.5, +-0.25), the rectangles' plane (x = 0.75 mod 2),
  // their edges (y = +-0.5, z = -1, 1) and the triangles' plane (z = 1).
  const double xs[] = {-5.0, -4.5, -1.25, -0.5, 0.0, 0.75, 1.0, 1.5, 2.75};
  const double ys[] = {-3.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.7};
  const double zs[] = {-2.5, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0};
  for (const double x : xs)
    for (const double y : ys)
      for (const double z : zs)
        for (const auto& d : axes) {
          const Eigen::Vector3d o(x, y, z);
          RayHit hit;
          ASSERT_TRUE(sameHit(rc, o, d, std::numeric_limits<double>::infinity(), &hit));
          hits += hit.face >= 0 ? 1 : 0;
          on_objects += hit.face >= 100 ? 1 : 0;
          // The same ray tilted by a hair: grazing instead of parallel.
          for (const double eps : {1e-12, -1e-9}) {
            const Eigen::Vector3d tilted = (d + eps * Eigen::Vector3d(1.0, 1.0, 1.0)).normalized();
            ASSERT_TRUE(sameHit(rc, o, tilted, std::numeric_limits<double>::infinity()));
          }
        }
  EXPECT_GT(hits, 2000);
  EXPECT_GT(on_objects, 500);
}

TEST(RayCaster, RaysStartingInsideBoxesSeeTheOtherShapes)
{
  // Overlapping and nested rotated boxes; a ray from inside a box does not hit that box (boxes are seen from
  // outside) but what lies beyond, including a box around it.
  std::vector<Shape> shapes = boxRoom(5.0, 5.0, 2.5);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 40; ++i) { // around the nested pair at the centre, overlapping each other
    const double r = 3.25 + 0.75 * u(rng), phi = 3.2 * u(rng);
    shapes.push_back(box({r * std::cos(phi), r * std::sin(phi), u(rng)},
                         Eigen::Vector3d(0.6, 0.4, 0.3) * (1.0 + 0.5 * u(rng)), 3.0 * u(rng), 100 + 6 * i));
  }
  shapes.push_back(box({0.0, 0.0, 0.0}, {0.2, 0.2, 0.2}, 0.3, 900)); // nested in the next one
  shapes.push_back(box({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, 0.0, 906));
  RayCaster rc;
  rc.build(shapes);
  std::normal_distribution<double> g(0.0, 1.0);
  int box_hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const int inside = 6 + i % static_cast<int>(shapes.size() - 6);
    const Shape& container = shapes[static_cast<std::size_t>(inside)];
    const Eigen::Vector3d o =
      container.o + 0.9 * (u(rng) * container.e1 + u(rng) * container.e2 + u(rng) * container.e3);
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    RayHit hit;
    ASSERT_TRUE(sameHit(rc, o, d, std::numeric_limits<double>::infinity(), &hit)) << i;
    ASSERT_GE(hit.face, 0) << i; // the room is closed
    EXPECT_NE(hit.shape, inside) << i;
    if (container.face == 900) { // inside the inner box is inside the outer one too
      EXPECT_TRUE(hit.face < 900 || hit.face >= 912) << i;
    }
    box_hits += hit.face >= 100 ? 1 : 0;
  }
  EXPECT_GT(box_hits, 2000);
  // From between the nested boxes towards the centre: the inner box, entered through the face looked at.
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d o = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * 0.8;
    RayHit hit;
    ASSERT_TRUE(sameHit(rc, o, -o.normalized(), std::numeric_limits<double>::infinity(), &hit)) << i;
    EXPECT_GE(hit.face, 900);
    EXPECT_LT(hit.face, 906);
  }
}

TEST(RayCaster, TiesGoToTheLowestShapeIndexWhateverTheHierarchy)
{
  // The same triangle and rectangle three times each (faces 10, 11, 12 and 20, 21, 22), among other shapes.
  std::mt19937 rng(8);
  std::vector<Shape> shapes = triangleSoup(rng, 200, 3.0);
  for (auto& s : shapes)
    s.o += Eigen::Vector3d(0.0, 0.0, 10.0); // out of the way
  const Shape tri = triangle({2.0, -1.0, -1.0}, {2.0, 1.0, -1.0}, {2.0, -1.0, 1.0}, 10);
  Shape rect;
  rect.type = Shape::Type::parallelogram;
  rect.o = {-3.0, -1.0, -1.0};
  rect.e1 = {0.0, 2.0, 0.0};
  rect.e2 = {0.0, 0.0, 2.0};
  for (int k = 0; k < 3; ++k) {
    Shape t = tri, r = rect;
    t.face = 10 + k;
    r.face = 20 + k;
    shapes.insert(shapes.begin() + 50 * k, t); // scattered through the input
    shapes.insert(shapes.begin() + 50 * k + 7, r);
  }
  RayCaster rc;
  rc.build(shapes);
  std::uniform_real_distribution<double> u(0.0, 0.45);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(0.0, u(rng) - 0.5, u(rng) - 0.5); // inside the triangle's half of the square
    const RayHit a = rc.cast(p, Eigen::Vector3d::UnitX()), b = rc.cast(p, -Eigen::Vector3d::UnitX());
    EXPECT_EQ(a.face, 10);
    EXPECT_EQ(b.face, 20);
    EXPECT_TRUE(sameHit(rc, p, Eigen::Vector3d::UnitX(), 1e9));
    EXPECT_TRUE(sameHit(rc, p, -Eigen::Vector3d::UnitX(), 1e9));
  }
}

TEST(RayCaster, HintChangesNothing)
{
  std::mt19937 rng(13);
  std::vector<Shape> shapes = triangleSoup(rng, 800, 2.0);
  const auto room = boxRoom(4.0, 4.0, 4.0);
  shapes.insert(shapes.end(), room.begin(), room.end());
  shapes.push_back(box({1.0, 1.0, 1.0}, {0.3, 0.2, 0.1}, 0.4, 5000));
  RayCaster rc;
  rc.build(shapes);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_int_distribution<int> any(-3, static_cast<int>(shapes.size()) + 3);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d o = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 0.7;
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const RayHit plain = rc.cast(o, d, 50.0);
    ASSERT_TRUE(sameHit(rc, o, d, 50.0));
    for (const int hint : {plain.shape, any(rng), 1 << 30}) {
      const RayHit hinted = rc.cast(o, d, 50.0, hint);
      ASSERT_EQ(hinted.face, plain.face) << i << " hint " << hint;
      ASSERT_EQ(hinted.shape, plain.shape) << i << " hint " << hint;
      ASSERT_EQ(hinted.t, plain.t) << i << " hint " << hint;
    }
  }
}

TEST(RayCaster, DegenerateHierarchiesStayCorrect)
{
  // 3000 copies of one triangle (all centroids equal: split by position) and triangles at x = 2^-k (SAH peels
  // them off one by one: the depth limit).
  std::vector<Shape> same;
  for (int i = 0; i < 3000; ++i)
    same.push_back(triangle({1.0, -1.0, -1.0}, {1.0, 1.0, -1.0}, {1.0, -1.0, 1.0}, i));
  RayCaster rc;
  rc.build(same);
  EXPECT_EQ(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, -0.2, -0.2).normalized()).face, 0);
  EXPECT_LT(rc.cast(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitX()).face, 0);
  std::vector<Shape> spread;
  for (int k = 0; k < 300; ++k) {
    const double x = std::ldexp(1.0, -k / 3), w = 0.3 * x;
    spread.push_back(triangle({x, -w, -w}, {x, w, -w}, {x, -w, w}, k));
  }
  rc.build(spread);
  EXPECT_GT(rc.depth(), 5);
  std::mt19937 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o(-1.0, 0.01 * g(rng), 0.01 * g(rng));
    const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.05 * g(rng), 0.05 * g(rng)).normalized();
    ASSERT_TRUE(sameHit(rc, o, d, std::numeric_limits<double>::infinity())) << i;
  }
}

TEST(RayCaster, GroupedTriangleTestsMatchTheScalarOneOnSharedEdgesAndOddTriangles)
{
  // A bumpy grid mesh (every ray aimed at a vertex or an edge midpoint hits where two to six triangles meet)
  // mixed with degenerate triangles (a point, collinear, huge: products overflow to inf and NaN) so that the
  // groups of 4 triangles tested together hold all of these in neighbouring lanes. cast() must agree bit for
  // bit with castBruteForce(), which tests one triangle at a time.
  constexpr int kN = 24;
  auto vertex = [](int i, int j) {
    const double x = 0.1 * i - 1.2, y = 0.1 * j - 1.2;
    return Eigen::Vector3d(x, y, 0.2 * std::sin(3.0 * x) * std::cos(2.0 * y));
  };
  std::vector<Shape> shapes;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const int face = static_cast<int>(shapes.size());
      shapes.push_back(triangle(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), face));
      shapes.push_back(triangle(vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1), face + 1));
      if ((i + j) % 5 == 0) {
        const Eigen::Vector3d c = vertex(i, j) + Eigen::Vector3d(0.03, 0.04, 0.0);
        shapes.push_back(triangle(c, c, c, face + 2)); // a point
        shapes.push_back(triangle(c, c + Eigen::Vector3d(0.05, 0.05, 0), c + Eigen::Vector3d(0.1, 0.1, 0),
                                  face + 3)); // collinear
        shapes.push_back(triangle(c, c + Eigen::Vector3d(1e200, 0, 0), c + Eigen::Vector3d(0, 1e200, 1e200),
                                  face + 4)); // huge
      }
    }
  RayCaster rc;
  rc.build(shapes);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int k = 0; k < 4000; ++k) {
    const int i = 1 + static_cast<int>(rng() % (kN - 1)), j = 1 + static_cast<int>(rng() % (kN - 1));
    const Eigen::Vector3d target = k % 3 == 0   ? vertex(i, j)
                                   : k % 3 == 1 ? Eigen::Vector3d((vertex(i, j) + vertex(i + 1, j)) / 2)
                                                : Eigen::Vector3d((vertex(i, j) + vertex(i + 1, j + 1)) / 2);
    const Eigen::Vector3d o(u(rng), u(rng), k % 2 == 0 ? 1.5 : -1.5); // from above and from below
    RayHit hit;
    ASSERT_TRUE(sameHit(rc, o, towards(o, target), std::numeric_limits<double>::infinity(), &hit)) << k;
    hits += hit.face >= 0 ? 1 : 0;
  }
  // Moeller-Trumbore is not watertight: ~8 % of these rays aimed exactly at edges slip through, in both paths.
  EXPECT_GT(hits, 3400);
}

TEST(RayCaster, FarFromTheOriginStaysExact)
{
  // Float node bounds and a float ray origin 10^5 m out: the node test must still never lose a hit.
  const Eigen::Vector3d offset(1.2e5, -3.4e5, 5.6e4);
  std::mt19937 rng(17);
  std::vector<Shape> shapes = triangleSoup(rng, 2000, 1.0);
  for (auto& s : shapes)
    s.o += offset;
  for (int i = 0; i < 30; ++i)
    shapes.push_back(box(offset + Eigen::Vector3d::Random() * 0.8, {0.01, 0.02, 0.03}, 0.1 * i, 10000 + 6 * i));
  RayCaster rc;
  rc.build(shapes);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d o = offset + 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Shape& target = shapes[static_cast<std::size_t>(i) % shapes.size()];
    const Eigen::Vector3d d = towards(o, i % 2 == 0 ? Eigen::Vector3d(target.o + target.e1 / 2) : target.o);
    RayHit hit;
    ASSERT_TRUE(sameHit(rc, o, d, std::numeric_limits<double>::infinity(), &hit)) << i;
    hits += hit.face >= 0 ? 1 : 0;
  }
  EXPECT_GT(hits, 1500);
  // One small triangle alone (its bounds are the root's), rays at its corners from origins that float cannot
  // represent: the rounded origin is millimetres off, the ulp it is moved by keeps the corners inside.
  int corner_hits = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d v0 = offset + Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Shape t = triangle(v0, v0 + Eigen::Vector3d(0.01, 0.0, 0.001), v0 + Eigen::Vector3d(0.0, 0.01, 0.002), 7);
    RayCaster one;
    one.build({t});
    const Eigen::Vector3d o = offset + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3.0 + Eigen::Vector3d(1e-4, 0, 0);
    for (const Eigen::Vector3d& corner : {t.o, Eigen::Vector3d(t.o + t.e1), Eigen::Vector3d(t.o + t.e2)}) {
      RayHit hit;
      ASSERT_TRUE(sameHit(one, o, towards(o, corner), std::numeric_limits<double>::infinity(), &hit)) << i;
      corner_hits += hit.face >= 0 ? 1 : 0;
    }
  }
  EXPECT_GT(corner_hits, 200);
}

TEST(RayCaster, OddRaysDoNotBreakTheTraversal)
{
  std::mt19937 rng(4);
  std::vector<Shape> shapes = triangleSoup(rng, 300, 1.0);
  const auto room = boxRoom(2.0, 2.0, 2.0);
  shapes.insert(shapes.end(), room.begin(), room.end());
  RayCaster rc;
  rc.build(shapes);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_LT(rc.cast(Eigen::Vector3d(nan, 0.0, 0.0), Eigen::Vector3d::UnitX()).face, 0);
  EXPECT_LT(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d(nan, 0.0, 0.0)).face, 0);
  EXPECT_LT(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()).face, 0);
  EXPECT_LT(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 0.0).face, 0);
  EXPECT_LT(rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), -1.0).face, 0);
  // Direction components too small for a float inverse, and signed zeros.
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1e-40, 1.0, 0.0), Eigen::Vector3d(-1e-300, 0.0, -1.0),
                                   Eigen::Vector3d(0.6, -0.0, 0.8), Eigen::Vector3d(-0.0, -0.0, 1.0)})
    for (const Eigen::Vector3d& o : {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.3, -0.2, 0.1)})
      EXPECT_TRUE(sameHit(rc, o, d.normalized(), std::numeric_limits<double>::infinity()));
}

TEST(RayCaster, ShapesKeepTheirOrderAndHitsNameThem)
{
  std::vector<Shape> shapes = boxRoom(3.0, 3.0, 3.0);
  shapes.push_back(box({1.5, 0.0, 0.0}, {0.2, 0.2, 0.2}, 0.0, 40));
  shapes.push_back(triangle({-1.0, -1.0, 1.0}, {1.0, -1.0, 1.0}, {-1.0, 1.0, 1.0}, 50));
  RayCaster rc;
  rc.build(shapes);
  ASSERT_EQ(rc.size(), shapes.size());
  for (std::size_t i = 0; i < shapes.size(); ++i)
    EXPECT_EQ(rc.shapes()[i].face, shapes[i].face);
  const RayHit b = rc.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(b.shape, 6);
  EXPECT_EQ(b.face, 40 + 1); // the box's -x face
  EXPECT_DOUBLE_EQ(b.t, 1.3);
  const RayHit t = rc.cast(Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(t.shape, 7);
  EXPECT_EQ(t.face, 50);
  const RayHit wall = rc.cast(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitY());
  EXPECT_EQ(wall.shape, 3);
  EXPECT_EQ(wall.face, 3);
  EXPECT_DOUBLE_EQ(wall.t, 3.0);
}
