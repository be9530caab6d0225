// SPDX-License-Identifier: BSD-3-Clause
// findScanAxis: the tilt axis of an organized scan from its rows, on scans whose axis is known exactly.
#include <roomscan/scan_origin.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
constexpr float kDeg = static_cast<float>(M_PI) / 180.0f;

/** A nodding 2D scanner at `centre` tilting about `axis` inside a 10 x 8 x 3 m box room centred on the origin:
  * row r is one 180 deg profile (beams every 0.5 deg, from along the axis to against it) at tilt `tilt0 + r * step`.
  * `pushbroom` moves the profile along its normal instead of tilting it.
  */
Cloud
noddingScan(const Eigen::Vector3f& centre, const Eigen::Vector3f& axis, float tilt0_deg, float step_deg, int rows,
            float noise = 0.0f, bool pushbroom = false)
{
  const Eigen::Vector3f half(5.0f, 4.0f, 1.5f);
  const Eigen::Vector3f a = axis.normalized();
  const Eigen::Vector3f side = a.unitOrthogonal();
  std::mt19937 rng(5);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  Cloud cloud(361, rows);
  for (int r = 0; r < rows; ++r) {
    const float tilt = (tilt0_deg + static_cast<float>(r) * step_deg) * kDeg;
    const Eigen::Vector3f in_plane = Eigen::AngleAxisf(pushbroom ? tilt0_deg * kDeg : tilt, a) * side;
    const Eigen::Vector3f normal = a.cross(in_plane);
    const Eigen::Vector3f origin =
      pushbroom ? Eigen::Vector3f(centre + 0.02f * static_cast<float>(r) * normal) : centre;
    for (int b = 0; b < 361; ++b) {
      const float beam = static_cast<float>(b) * 0.5f * kDeg;
      const Eigen::Vector3f dir = std::cos(beam) * a + std::sin(beam) * in_plane;
      float t = std::numeric_limits<float>::infinity();
      for (int k = 0; k < 3; ++k)
        if (std::abs(dir(k)) > 1e-6f)
          t = std::min(t, ((dir(k) > 0 ? half(k) : -half(k)) - origin(k)) / dir(k));
      const Eigen::Vector3f p = origin + (t + noise * gauss(rng)) * dir;
      cloud.at(b, r).getVector3fMap() = p;
    }
  }
  return cloud;
}

} // namespace

TEST(ScanAxis, FindsTheTiltAxisOfANoddingScannerAwayFromTheOrigin)
{
  const Eigen::Vector3f centre(0.3f, -1.0f, 0.8f), axis = Eigen::Vector3f(0.1f, 1.0f, 0.0f).normalized();
  const Cloud cloud = noddingScan(centre, axis, -30.0f, 0.5f, 120, 0.01f);
  const auto found = roomscan::findScanAxis(cloud);
  ASSERT_TRUE(found);
  EXPECT_GT(std::abs(found->direction.dot(axis)), std::cos(0.1f * kDeg));
  // The row planes fix the line; along it, the point closest to the origin is reported.
  const Eigen::Vector3f expected = centre - centre.dot(axis) * axis;
  EXPECT_LT((found->point - expected).norm(), 0.005f) << found->point.transpose();
  EXPECT_EQ(found->rows, 120u);
  // The beams leave at even angle steps from the centre only: that fixes the centre along the axis.
  const auto beam_centre = roomscan::findBeamCentre(cloud, *found);
  ASSERT_TRUE(beam_centre);
  EXPECT_LT((*beam_centre - centre).norm(), 0.005f) << beam_centre->transpose();
  EXPECT_TRUE(roomscan::isNodding(*found)) << found->turn;
  // Asked for the point closest to another origin, the same line.
  const auto near_centre = roomscan::findScanAxis(cloud, centre);
  ASSERT_TRUE(near_centre);
  EXPECT_LT((near_centre->point - centre).norm(), 0.005f);
}

TEST(ScanAxis, AScannerTurnedThroughAHalfTurnIsNotNodding)
{
  const Cloud cloud = noddingScan(Eigen::Vector3f(0.0f, 0.0f, 0.5f), Eigen::Vector3f::UnitZ(), 0.0f, 1.5f, 120);
  const auto found = roomscan::findScanAxis(cloud);
  ASSERT_TRUE(found);
  EXPECT_GT(std::abs(found->direction.z()), 0.9999f);
  EXPECT_FALSE(roomscan::isNodding(*found)) << found->turn;
}

TEST(ScanAxis, NoAxisWhereTheRowsShareNone)
{
  // Parallel profiles (a scanner carried along): no line is common to them.
  EXPECT_FALSE(roomscan::findScanAxis(noddingScan({0, 0, 1}, Eigen::Vector3f::UnitY(), 10.0f, 0.5f, 60, 0, true)));
  // Rows that are not profiles: 5 cm of noise in every direction leaves no row planar (range noise would).
  Cloud jittered = noddingScan({0, 0, 1}, Eigen::Vector3f::UnitY(), -30.0f, 0.5f, 60);
  std::mt19937 rng(9);
  std::normal_distribution<float> gauss(0.0f, 0.05f);
  for (auto& p : jittered)
    p.getVector3fMap() += Eigen::Vector3f(gauss(rng), gauss(rng), gauss(rng));
  EXPECT_FALSE(roomscan::findScanAxis(jittered));
  // Too few rows, and an unorganized cloud.
  EXPECT_FALSE(roomscan::findScanAxis(noddingScan({0, 0, 1}, Eigen::Vector3f::UnitY(), -30.0f, 0.5f, 5)));
  Cloud flat = noddingScan({0, 0, 1}, Eigen::Vector3f::UnitY(), -30.0f, 0.5f, 60);
  flat.width = static_cast<std::uint32_t>(flat.size());
  flat.height = 1;
  EXPECT_FALSE(roomscan::findScanAxis(flat));
}

TEST(ScanAxis, RowsWithMissingReturnsStillCount)
{
  Cloud cloud = noddingScan({0.0f, 0.0f, 0.7f}, Eigen::Vector3f::UnitY(), -20.0f, 0.5f, 80);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < cloud.size(); i += 3)
    cloud[i].x = cloud[i].y = cloud[i].z = nan; // a third of every row lost
  for (int b = 0; b < 361; ++b)
    cloud.at(b, 7).x = nan; // and a row with none
  const auto found = roomscan::findScanAxis(cloud);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->rows, 79u);
  EXPECT_LT((found->point - Eigen::Vector3f(0.0f, 0.0f, 0.7f)).norm(), 0.001f);
}

TEST(ScanAxis, BeamsEvenInTangentLikeACamerasHaveNoBeamCentre)
{
  // A wide pinhole camera at (0, 0, 0.5) looking along +x (its rows reach the side walls, so each is a plane, not a
  // line): row r holds the pixels of one image row, even in tangent.
  const Eigen::Vector3f half(5.0f, 4.0f, 1.5f), camera(0.0f, 0.0f, 0.5f);
  Cloud cloud(320, 40);
  for (int r = 0; r < 40; ++r)
    for (int c = 0; c < 320; ++c) {
      const Eigen::Vector3f dir =
        Eigen::Vector3f(1.0f, (static_cast<float>(c) - 159.5f) / 100.0f, (static_cast<float>(r) - 19.5f) / 200.0f)
          .normalized();
      float t = std::numeric_limits<float>::infinity();
      for (int k = 0; k < 3; ++k)
        if (std::abs(dir(k)) > 1e-6f)
          t = std::min(t, ((dir(k) > 0 ? half(k) : -half(k)) - camera(k)) / dir(k));
      cloud.at(c, r).getVector3fMap() = camera + t * dir;
    }
  const auto found = roomscan::findScanAxis(cloud, camera);
  ASSERT_TRUE(found);
  EXPECT_GT(std::abs(found->direction.y()), 0.9999f); // the image rows' common line
  EXPECT_LT((found->point - camera).norm(), 0.001f);
  EXPECT_FALSE(roomscan::findBeamCentre(cloud, *found));
}
