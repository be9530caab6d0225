// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/io/ray_caster.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using roomscan::RayCaster;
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
