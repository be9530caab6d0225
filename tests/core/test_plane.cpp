// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/plane.h>

#include <gtest/gtest.h>

#include <cmath>

using roomscan::Plane;

namespace {

Plane
makePlane(const Eigen::Vector3f& n, float d)
{
  Plane p;
  p.normal = n.normalized();
  p.d = d;
  p.centroid = p.normal * d;
  p.setInPlaneAxes(Eigen::Vector3f::UnitX());
  return p;
}

} // namespace

TEST(Plane, DistancesAndProjection)
{
  const Plane p = makePlane({0, 0, 1}, 2.0f);
  EXPECT_FLOAT_EQ(p.signedDistance({1, 2, 5}), 3.0f);
  EXPECT_FLOAT_EQ(p.distance({1, 2, -1}), 3.0f);
  EXPECT_TRUE(p.project({1, 2, 5}).isApprox(Eigen::Vector3f(1, 2, 2)));
}

TEST(Plane, InPlaneFrameIsRightHandedAndRoundTrips)
{
  Plane p = makePlane({1, 1, 0}, 1.0f);
  p.setInPlaneAxes({0, 0, 1});
  EXPECT_NEAR(p.u.dot(p.normal), 0.0f, 1e-6f);
  EXPECT_TRUE(p.u.cross(p.v).isApprox(p.normal, 1e-5f));
  const Eigen::Vector3f q = p.fromPlane({0.5f, -0.25f});
  EXPECT_NEAR(p.distance(q), 0.0f, 1e-6f);
  EXPECT_TRUE(p.toPlane(q).isApprox(Eigen::Vector2f(0.5f, -0.25f), 1e-5f));
}

TEST(Plane, RectangleAreaAndCorners)
{
  Plane p = makePlane({0, 0, 1}, 0.0f);
  p.rect_min = {-1.0f, -0.5f};
  p.rect_max = {2.0f, 0.5f};
  EXPECT_FLOAT_EQ(p.rectangleArea(), 3.0f);
  EXPECT_FLOAT_EQ(p.area(), 3.0f); // no outline: the rectangle
  const auto c = p.rectangleCorners();
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector3f(-1.0f, -0.5f, 0.0f)));
  EXPECT_TRUE(c[2].isApprox(Eigen::Vector3f(2.0f, 0.5f, 0.0f)));
  p.outline = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_FLOAT_EQ(p.area(), 0.5f);
}

TEST(Plane, OrientTowardsFlipsNormalOffsetAndKeepsTheRectangle)
{
  Plane p = makePlane({0, 0, 1}, 1.0f);
  p.rect_min = {-1.0f, -2.0f};
  p.rect_max = {1.0f, 3.0f};
  const auto before = p.rectangleCorners();
  p.orientTowards({0, 0, -5});
  EXPECT_TRUE(p.normal.isApprox(Eigen::Vector3f(0, 0, -1)));
  EXPECT_FLOAT_EQ(p.d, -1.0f);
  EXPECT_GT(p.signedDistance({0, 0, -5}), 0.0f);
  EXPECT_TRUE(p.u.cross(p.v).isApprox(p.normal));
  const auto after = p.rectangleCorners();
  float lo = 1e9f, hi = -1e9f;
  for (const auto& c : after) {
    lo = std::min(lo, c.y());
    hi = std::max(hi, c.y());
  }
  EXPECT_FLOAT_EQ(lo, std::min({before[0].y(), before[2].y()}));
  EXPECT_FLOAT_EQ(hi, std::max({before[0].y(), before[2].y()}));
  EXPECT_FLOAT_EQ(p.rectangleArea(), 10.0f);
}

TEST(Plane, AngleBetweenIgnoresOrientation)
{
  const Plane a = makePlane({0, 0, 1}, 0.0f);
  const Plane b = makePlane({0, 0, -1}, 0.0f);
  const Plane c = makePlane({1, 0, 1}, 0.0f);
  EXPECT_NEAR(roomscan::angleBetween(a, b), 0.0f, 1e-3f);
  EXPECT_NEAR(roomscan::angleBetween(a, c), M_PI / 4, 1e-5f);
}

TEST(Plane, IntersectionOfTwoWallsIsTheCorner)
{
  const Plane wx = makePlane({1, 0, 0}, 3.0f);  // x = 3
  const Plane wy = makePlane({0, -1, 0}, 2.0f); // y = -2
  const auto line = roomscan::intersect(wx, wy);
  ASSERT_TRUE(line.has_value());
  EXPECT_TRUE(line->point.isApprox(Eigen::Vector3f(3, -2, 0), 1e-5f));
  EXPECT_NEAR(std::abs(line->direction.z()), 1.0f, 1e-6f);
  EXPECT_NEAR(wx.distance(line->point + 4.0f * line->direction), 0.0f, 1e-5f);
  EXPECT_FALSE(roomscan::intersect(wx, makePlane({1, 0, 0}, 5.0f)).has_value());
}

TEST(Plane, CoefficientsArePclForm)
{
  const Plane p = makePlane({0, 1, 0}, 2.5f);
  const auto c = p.toCoefficients();
  ASSERT_EQ(c.values.size(), 4u);
  EXPECT_FLOAT_EQ(c.values[1], 1.0f);
  EXPECT_FLOAT_EQ(c.values[3], -2.5f);
}

TEST(PlaneClass, NamesRoundTripAndUnknownNamesThrow)
{
  for (auto c : {roomscan::PlaneClass::floor, roomscan::PlaneClass::ceiling, roomscan::PlaneClass::wall,
                 roomscan::PlaneClass::door, roomscan::PlaneClass::table, roomscan::PlaneClass::cupboard,
                 roomscan::PlaneClass::window, roomscan::PlaneClass::other, roomscan::PlaneClass::unknown})
    EXPECT_EQ(roomscan::planeClassFromString(roomscan::toString(c)), c);
  EXPECT_THROW(roomscan::planeClassFromString("sofa"), std::invalid_argument);
}
