// SPDX-License-Identifier: BSD-3-Clause
// The checks that keep cylinders off surfaces that are none (found false on the real scans): foliage, which the
// sensor sees into; a strip sloping across the axis; an axis tilted from a known up. Exact synthetic surfaces seen
// from the origin, so the truth is known.
#include <roomscan/segmentation/cylinder_core.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <vector>

namespace {

using roomscan::Cylinder;
using roomscan::CylinderParams;

constexpr double kPi = 3.14159265358979323846;

/** Points on the half of a cylinder that faces the origin, every `step` metres, with 2 mm of noise.
  * \param[in] band (angle in [0, 1] across the arc) -> the heights [lo, hi] seen there */
template<typename Band>
void
addSurface(std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& base, const Eigen::Vector3f& axis, float radius,
           Band band, std::mt19937& rng, float step = 0.02f)
{
  Eigen::Vector3f towards = -base; // from the axis to the viewpoint, across the axis
  towards = (towards - towards.dot(axis) * axis).normalized();
  const Eigen::Vector3f side = axis.cross(towards);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  const double arc = 160.0 * kPi / 180.0;
  const int columns = static_cast<int>(arc * radius / step);
  for (int c = 0; c <= columns; ++c) {
    const double s = static_cast<double>(c) / columns;
    const double phi = -0.5 * arc + s * arc;
    const Eigen::Vector3f radial =
      static_cast<float>(std::cos(phi)) * towards + static_cast<float>(std::sin(phi)) * side;
    const auto [lo, hi] = band(s);
    for (float t = lo; t <= hi; t += step)
      points.push_back(base + t * axis + (radius + noise(rng)) * radial);
  }
}

/** n points spread through the inside of a cylinder of that radius between heights lo and hi. */
void
addInside(std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& base, float radius, float lo, float hi, int n,
          std::mt19937& rng)
{
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), h(lo, hi);
  for (int k = 0; k < n;) {
    const Eigen::Vector2f q(u(rng), u(rng));
    if (q.norm() > 1.0f)
      continue;
    points.push_back(base + Eigen::Vector3f(radius * q.x(), radius * q.y(), h(rng)));
    ++k;
  }
}

CylinderParams
upright()
{
  CylinderParams p;
  p.up = Eigen::Vector3f::UnitZ();
  return p;
}

std::vector<Cylinder>
detect(const std::vector<Eigen::Vector3f>& points, const CylinderParams& params)
{
  return roomscan::detectCylinders(points, params, Eigen::Vector3f::Zero());
}

const auto kWhole = [](double) { return std::pair<float, float>(0.0f, 1.0f); };

} // namespace

TEST(CylinderSurfaceChecks, ABinIsFoundButFoliageOfItsShapeIsNot)
{
  std::mt19937 rng(3);
  std::vector<Eigen::Vector3f> bin;
  addSurface(bin, {2.0f, 0.0f, 0.0f}, Eigen::Vector3f::UnitZ(), 0.3f, kWhole, rng);
  const auto found = detect(bin, upright());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].radius, 0.3f, 0.005f);
  // Leaves: the same outer surface, and as many points again inside it, which a solid would hide.
  std::vector<Eigen::Vector3f> foliage = bin;
  addInside(foliage, {2.0f, 0.0f, 0.0f}, 0.2f, 0.1f, 0.9f, static_cast<int>(bin.size()), rng);
  EXPECT_TRUE(detect(foliage, upright()).empty()) << "a cylinder on points the sensor saw inside it";
}

TEST(CylinderSurfaceChecks, APotUnderItsPlantsLeavesIsStillFound)
{
  // One cluster: a pot of radius 0.2 m up to 0.4 m, the plant's leaves from 0.42 m up, around a larger shell.
  std::mt19937 rng(5);
  const Eigen::Vector3f base(2.0f, 0.5f, 0.0f);
  std::vector<Eigen::Vector3f> points;
  addSurface(
    points, base, Eigen::Vector3f::UnitZ(), 0.2f, [](double) { return std::pair<float, float>(0.0f, 0.4f); }, rng);
  addSurface(
    points, base, Eigen::Vector3f::UnitZ(), 0.45f, [](double) { return std::pair<float, float>(0.42f, 1.4f); }, rng);
  addInside(points, base, 0.35f, 0.5f, 1.3f, 2500, rng);
  const auto found = detect(points, upright());
  ASSERT_EQ(found.size(), 1u) << "the pot alone";
  EXPECT_NEAR(found[0].radius, 0.2f, 0.005f);
  EXPECT_LT(found[0].axis_point.z() + found[0].extent.y(), 0.45f);
}

TEST(CylinderSurfaceChecks, AStripSlopingAcrossTheAxisIsNoCylinder)
{
  std::mt19937 rng(7);
  std::vector<Eigen::Vector3f> strip, level;
  // 0.2 m tall, its bottom rising 0.8 m across the arc; the level band of the same size is a cylinder.
  addSurface(
    strip, {2.0f, 0.0f, 0.0f}, Eigen::Vector3f::UnitZ(), 0.5f,
    [](double s) { return std::pair<float, float>(0.8f * s, 0.8f * s + 0.2f); }, rng);
  addSurface(
    level, {2.0f, 0.0f, 0.0f}, Eigen::Vector3f::UnitZ(), 0.5f,
    [](double) { return std::pair<float, float>(0.4f, 0.6f); }, rng);
  EXPECT_TRUE(detect(strip, upright()).empty());
  const auto found = detect(level, upright());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].radius, 0.5f, 0.005f);
}

TEST(CylinderSurfaceChecks, AnAxisTiltedFromAKnownUpIsRefusedUnlessAllowed)
{
  std::mt19937 rng(9);
  const Eigen::Vector3f axis =
    Eigen::AngleAxisf(40.0f * static_cast<float>(kPi) / 180.0f, Eigen::Vector3f::UnitY()) * Eigen::Vector3f::UnitZ();
  std::vector<Eigen::Vector3f> points;
  addSurface(points, {2.0f, 0.0f, 0.0f}, axis, 0.25f, kWhole, rng);
  EXPECT_TRUE(detect(points, upright()).empty()) << "40 deg from up with max_axis_tilt_deg 15";
  CylinderParams any = upright();
  any.max_axis_tilt_deg = 90.0f;
  const auto found = detect(points, any);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].radius, 0.25f, 0.005f);
  EXPECT_GT(std::abs(found[0].axis.dot(axis)), std::cos(1.0 * kPi / 180.0));
  CylinderParams unknown; // up unknown: any axis
  EXPECT_EQ(detect(points, unknown).size(), 1u);
}
