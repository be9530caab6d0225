// SPDX-License-Identifier: BSD-3-Clause
// Tests of ScanSmoothing: oracle, known answers on simulated planes and steps, robustness, real DLUT scans.
#include <roomscan/cloud_io.h>
#include <roomscan/filters/scan_smoothing.h>
#include <roomscan/point_types.h>

#include <gtest/gtest.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using roomscan::PointScan;
using roomscan::ScanSmoothing;
using roomscan::ScanSmoothingParams;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kDeg = M_PI / 180.0;

/** Silences PCL_ERROR/PCL_WARN of tests that provoke them on purpose. */
class QuietPcl
{
public:
  QuietPcl() : level_(pcl::console::getVerbosityLevel()) { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
  ~QuietPcl() { pcl::console::setVerbosityLevel(level_); }

private:
  pcl::console::VERBOSITY_LEVEL level_;
};

template<typename PointT>
typename pcl::PointCloud<PointT>::Ptr
smoothed(const pcl::PointCloud<PointT>& cloud, const ScanSmoothingParams& params = {},
         const pcl::Indices* indices = nullptr)
{
  ScanSmoothing<PointT> smoothing(params);
  smoothing.setInputCloud(std::make_shared<pcl::PointCloud<PointT>>(cloud));
  if (indices)
    smoothing.setIndices(std::make_shared<pcl::Indices>(*indices));
  auto out = std::make_shared<pcl::PointCloud<PointT>>();
  smoothing.filter(*out);
  return out;
}

bool
sameFloat(float a, float b)
{
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

bool
samePoint(const pcl::PointXYZ& a, const pcl::PointXYZ& b)
{
  return sameFloat(a.x, b.x) && sameFloat(a.y, b.y) && sameFloat(a.z, b.z);
}

bool
samePoint(const pcl::PointXYZI& a, const pcl::PointXYZI& b)
{
  return sameFloat(a.x, b.x) && sameFloat(a.y, b.y) && sameFloat(a.z, b.z) && sameFloat(a.intensity, b.intensity);
}

bool
samePoint(const PointScan& a, const PointScan& b)
{
  return sameFloat(a.x, b.x) && sameFloat(a.y, b.y) && sameFloat(a.z, b.z) && sameFloat(a.range, b.range) &&
         sameFloat(a.tilt, b.tilt) && a.beam == b.beam && a.line == b.line;
}

// --- A fake tilting scanner (geometry of shared/protocol/TILT_UNIT.md) --------------------------------------

/** Untilted beam direction d(a) = (sin a, -cos a, 0), then the tilt R(theta) about the y axis. */
Eigen::Vector3d
rotateTilt(const Eigen::Vector3d& v, double tilt)
{
  return {v.x() * std::cos(tilt) - v.z() * std::sin(tilt), v.y(), v.x() * std::sin(tilt) + v.z() * std::cos(tilt)};
}

/** Ray caster of a scene: range along the unit ray (origin, dir), NaN for no return. */
using Scene = std::function<double(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir)>;

/** Range to the plane <n, x> = d within the box |y| <= y_max, or NaN. */
double
hitPlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const Eigen::Vector3d& n, double d, double y_min,
         double y_max)
{
  const double denom = n.dot(dir);
  if (std::abs(denom) < 1e-9)
    return std::nan("");
  const double t = (d - n.dot(origin)) / denom;
  const Eigen::Vector3d hit = origin + t * dir;
  return t > 0.0 && hit.y() >= y_min && hit.y() < y_max ? t : std::nan("");
}

/** One sweep of a 361-beam LMS (0.5 deg) tilting from tilt_min to tilt_max: row = scan line, column = beam.
  * Range noise is Gaussian (sigma), optionally clipped to +-clip; returns beyond 8 m are NaN.
  */
pcl::PointCloud<PointScan>
scanSweep(const Scene& scene, double mirror_offset, double sigma, double clip, std::uint32_t seed,
          double tilt_min = -25.0 * kDeg, double tilt_max = 25.0 * kDeg, int lines = 101)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  pcl::PointCloud<PointScan> cloud(361, static_cast<std::uint32_t>(lines));
  cloud.is_dense = true;
  for (int row = 0; row < lines; ++row) {
    const double tilt = tilt_min + (tilt_max - tilt_min) * row / std::max(lines - 1, 1);
    const Eigen::Vector3d centre = rotateTilt(Eigen::Vector3d(0.0, 0.0, mirror_offset), tilt);
    for (int beam = 0; beam < 361; ++beam) {
      const double a = beam * 0.5 * kDeg;
      const Eigen::Vector3d dir = rotateTilt(Eigen::Vector3d(std::sin(a), -std::cos(a), 0.0), tilt);
      PointScan& p = cloud.at(beam, row);
      p.tilt = static_cast<float>(tilt);
      p.beam = static_cast<std::uint16_t>(beam);
      p.line = static_cast<std::uint32_t>(row);
      const double truth = scene(centre, dir);
      double e = noise(rng);
      if (clip > 0.0)
        e = std::clamp(e, -clip, clip);
      if (!(truth < 8.0)) {
        p.x = p.y = p.z = p.range = kNaN;
        cloud.is_dense = false;
        continue;
      }
      const double r = truth + e;
      p.getVector3fMap() = (centre + r * dir).cast<float>();
      p.range = static_cast<float>(r);
    }
  }
  return cloud;
}

pcl::PointCloud<pcl::PointXYZ>
toXYZ(const pcl::PointCloud<PointScan>& cloud)
{
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(cloud, xyz);
  return xyz;
}

template<typename PointT>
double
rmsToPlane(const pcl::PointCloud<PointT>& cloud, const Eigen::Vector3d& n, double d)
{
  double sum = 0.0;
  std::size_t count = 0;
  for (const auto& p : cloud.points) {
    if (!std::isfinite(p.x))
      continue;
    const double e = n.dot(p.getVector3fMap().template cast<double>()) - d;
    sum += e * e;
    ++count;
  }
  return count ? std::sqrt(sum / count) : std::nan("");
}

// --- Brute-force reference --------------------------------------------------------------------------------

/** What ScanSmoothing must give for one point, computed independently in double precision. */
struct Expected
{
  bool valid = false;     ///< the point takes part (finite, indexed)
  bool ambiguous = false; ///< some neighbour sits within 1e-4 m of the jump threshold: float rounding may flip it
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double range = 0.0;
};

template<typename PointT>
Eigen::Vector3d
referenceRayStart(const pcl::PointCloud<PointT>& cloud, const PointT& p, double mirror_offset)
{
  Eigen::Vector3d start = cloud.sensor_origin_.template head<3>().template cast<double>();
  if constexpr (std::is_same_v<PointT, PointScan>)
    start += cloud.sensor_orientation_.template cast<double>() *
             rotateTilt(Eigen::Vector3d(0.0, 0.0, mirror_offset), static_cast<double>(p.tilt));
  return start;
}

template<typename PointT>
std::vector<Expected>
referenceSmooth(const pcl::PointCloud<PointT>& cloud, const ScanSmoothingParams& params,
                const std::vector<bool>& active)
{
  const std::size_t n = cloud.size();
  const std::size_t width = cloud.height > 1 ? cloud.width : n;
  std::vector<double> range(n, std::nan(""));
  std::vector<Expected> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const PointT& p = cloud[i];
    if (!active[i] || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    const Eigen::Vector3d ray =
      p.getVector3fMap().template cast<double>() - referenceRayStart(cloud, p, params.mirror_offset);
    double r = ray.norm();
    if (!(r > 0.0) || !std::isfinite(r))
      continue; // no direction (at the ray start, or no tilt)
    if constexpr (std::is_same_v<PointT, PointScan>)
      r = p.range;
    if (r > 0.0 && std::isfinite(r))
      range[i] = r;
  }
  const long half = params.window_size / 2;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(range[i]))
      continue;
    const long row = static_cast<long>(i / width), col = static_cast<long>(i % width);
    const double threshold = static_cast<double>(params.max_range_jump) + params.relative_range_jump * range[i];
    // Mark every usable beam of the window, then (symmetric) drop those whose mirror beam is not usable.
    std::vector<bool> usable(static_cast<std::size_t>(2 * half + 1), false);
    for (long c = col - half; c <= col + half; ++c) {
      if (c < 0 || c >= static_cast<long>(width))
        continue;
      const double r = range[static_cast<std::size_t>(row * static_cast<long>(width) + c)];
      if (std::isnan(r))
        continue;
      const double jump = std::abs(r - range[i]);
      if (std::abs(jump - threshold) < 1e-4 && c != col)
        out[i].ambiguous = true;
      usable[static_cast<std::size_t>(c - col + half)] = jump <= threshold;
    }
    double sum = 0.0;
    int used = 0;
    for (long k = -half; k <= half; ++k) {
      const bool mirror = usable[static_cast<std::size_t>(half - k)];
      if (usable[static_cast<std::size_t>(k + half)] && (mirror || !params.symmetric_window)) {
        sum += range[static_cast<std::size_t>(row * static_cast<long>(width) + col + k)];
        ++used;
      }
    }
    const PointT& p = cloud[i];
    const Eigen::Vector3d start = referenceRayStart(cloud, p, params.mirror_offset);
    const Eigen::Vector3d dir = (p.getVector3fMap().template cast<double>() - start).normalized();
    out[i].valid = true;
    out[i].range = sum / used;
    out[i].position = start + out[i].range * dir;
  }
  return out;
}

/** A random organized cloud with NaN holes, range steps and a random sensor pose. */
template<typename PointT>
pcl::PointCloud<PointT>
randomCloud(std::mt19937& rng, std::uint32_t width, std::uint32_t height, double mirror_offset)
{
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  pcl::PointCloud<PointT> cloud(width, height);
  cloud.sensor_origin_ = Eigen::Vector4f(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng), 0.0f);
  cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(unit(rng) * 2.0 - 1.0, Eigen::Vector3f::UnitZ()) *
                                                 Eigen::AngleAxisf(unit(rng) - 0.5, Eigen::Vector3f::UnitY()));
  cloud.is_dense = false;
  for (std::uint32_t row = 0; row < height; ++row) {
    double level = 1.0 + 5.0 * unit(rng);
    const double tilt = (unit(rng) - 0.5) * 1.2;
    for (std::uint32_t col = 0; col < width; ++col) {
      if (unit(rng) < 0.1)
        level = 1.0 + 5.0 * unit(rng); // a depth discontinuity
      level += (unit(rng) - 0.5) * 0.06;
      PointT& p = cloud.at(col, row);
      bool nan_tilt = false;
      if constexpr (std::is_same_v<PointT, PointScan>) {
        // Every beam has its own tilt, as from the assembler; now and then one far off (or NaN).
        nan_tilt = unit(rng) < 0.01; // set after the position: a point with x, y, z but no tilt
        p.tilt = static_cast<float>(unit(rng) < 0.03 ? tilt + 0.5 : tilt + 0.0004 * col);
        p.beam = static_cast<std::uint16_t>(col);
        p.line = row;
      }
      if constexpr (std::is_same_v<PointT, pcl::PointXYZI>)
        p.intensity = static_cast<float>(unit(rng) * 100.0);
      if (unit(rng) < 0.15) {
        p.x = p.y = p.z = kNaN;
        if constexpr (std::is_same_v<PointT, PointScan>)
          p.range = kNaN;
        continue;
      }
      const double az = col * 0.5 * kDeg + unit(rng) * 0.001, el = tilt + 0.1 * unit(rng);
      const Eigen::Vector3d dir(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az), std::sin(el));
      const float r = static_cast<float>(level);
      const Eigen::Vector3d start = referenceRayStart(cloud, p, mirror_offset);
      p.getVector3fMap() = (start + static_cast<double>(r) * dir).template cast<float>();
      if constexpr (std::is_same_v<PointT, PointScan>) {
        p.range = r;
        if (nan_tilt && mirror_offset != 0.0)
          p.tilt = kNaN;
      }
    }
  }
  return cloud;
}

template<typename PointT>
void
checkAgainstReference(std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> dim(1, 40);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int windows[] = {1, 3, 5, 9, 61};
  const float jumps[] = {0.0f, 0.0205f, 0.0505f, kInf};
  std::size_t checked = 0, ambiguous = 0, moved = 0;
  for (int trial = 0; trial < 60; ++trial) {
    ScanSmoothingParams params;
    params.window_size = windows[trial % 5];
    params.max_range_jump = jumps[(trial / 5) % 4];
    params.relative_range_jump = trial % 3 == 0 ? 0.01f : 0.0f;
    params.symmetric_window = trial % 7 < 4;
    params.mirror_offset = std::is_same_v<PointT, PointScan> ? static_cast<float>(trial % 2 ? 0.1 : 0.0) : 0.0f;
    const std::uint32_t width = dim(rng), height = 2 + dim(rng) % 12;
    const auto cloud = randomCloud<PointT>(rng, width, height, params.mirror_offset);

    const bool subset = trial % 4 == 3;
    std::vector<bool> active(cloud.size(), !subset);
    pcl::Indices indices;
    if (subset) {
      for (std::size_t i = 0; i < cloud.size(); ++i)
        if (unit(rng) < 0.7) {
          indices.push_back(static_cast<pcl::index_t>(i));
          active[i] = true;
        }
    }
    const auto out = smoothed(cloud, params, subset ? &indices : nullptr);
    const auto expected = referenceSmooth(cloud, params, active);
    ASSERT_EQ(out->width, cloud.width);
    ASSERT_EQ(out->height, cloud.height);
    ASSERT_EQ(out->is_dense, cloud.is_dense);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const PointT& in = cloud[i];
      const PointT& got = (*out)[i];
      if (!expected[i].valid) {
        EXPECT_TRUE(samePoint(in, got)) << "trial " << trial << " point " << i << " must pass through unchanged";
        continue;
      }
      if (expected[i].ambiguous) {
        ++ambiguous;
        continue;
      }
      ++checked;
      const Eigen::Vector3d p = got.getVector3fMap().template cast<double>();
      EXPECT_LT((p - expected[i].position).norm(), 2e-5) << "trial " << trial << " point " << i;
      moved += (p - in.getVector3fMap().template cast<double>()).norm() > 1e-4;
      if constexpr (std::is_same_v<PointT, PointScan>) {
        EXPECT_NEAR(got.range, expected[i].range, 2e-5) << "trial " << trial << " point " << i;
        EXPECT_TRUE(sameFloat(got.tilt, in.tilt) && got.beam == in.beam && got.line == in.line);
      }
      if constexpr (std::is_same_v<PointT, pcl::PointXYZI>) {
        EXPECT_EQ(got.intensity, in.intensity);
      }
    }
  }
  EXPECT_GT(checked, 5000u);
  EXPECT_GT(moved, checked / 4) << "the oracle must exercise real smoothing, not only identities";
  EXPECT_LT(ambiguous, checked / 100);
}

} // namespace

// --- Oracle ----------------------------------------------------------------------------------------------

TEST(ScanSmoothing, MatchesBruteForceReferenceXYZ)
{
  checkAgainstReference<pcl::PointXYZ>(1);
}
TEST(ScanSmoothing, MatchesBruteForceReferenceXYZI)
{
  checkAgainstReference<pcl::PointXYZI>(2);
}
TEST(ScanSmoothing, MatchesBruteForceReferencePointScanWithMirrorOffset)
{
  checkAgainstReference<PointScan>(3);
}

TEST(ScanSmoothingCore, AveragesOnlyNeighboursWithinTheJump)
{
  const float in[] = {1.0f, 1.02f, kNaN, 1.04f, 2.0f, 2.01f, 2.0f};
  float out[7];
  ScanSmoothingParams params;
  params.window_size = 3;
  params.max_range_jump = 0.05f;
  params.symmetric_window = false;
  roomscan::smoothScanLine(in, 7, params, out);
  EXPECT_FLOAT_EQ(out[0], (1.0f + 1.02f) / 2);
  EXPECT_FLOAT_EQ(out[1], (1.0f + 1.02f) / 2); // the NaN neighbour is skipped
  EXPECT_TRUE(std::isnan(out[2]));
  EXPECT_FLOAT_EQ(out[3], 1.04f); // both neighbours out of reach: NaN and a 0.96 m jump
  EXPECT_FLOAT_EQ(out[4], (2.0f + 2.01f) / 2);
  EXPECT_FLOAT_EQ(out[5], (2.0f + 2.01f + 2.0f) / 3);
  params.max_range_jump = kInf; // the paper's plain window average
  roomscan::smoothScanLine(in, 7, params, out);
  EXPECT_FLOAT_EQ(out[3], (1.04f + 2.0f) / 2);
  EXPECT_FLOAT_EQ(out[4], (1.04f + 2.0f + 2.01f) / 3);
}

TEST(ScanSmoothingCore, SymmetricWindowUsesNeighboursInPairs)
{
  // A range ramp of 3 cm per beam with a hole: one-sided windows would shift its points, pairs do not.
  const float in[] = {2.00f, 2.03f, 2.06f, kNaN, 2.12f, 2.15f, 2.18f, 2.21f};
  float out[8];
  ScanSmoothingParams params; // window 5, jump 0.05 m: the beams 2 away (6 cm) are out of reach
  params.max_range_jump = kInf;
  roomscan::smoothScanLine(in, 8, params, out);
  EXPECT_FLOAT_EQ(out[0], 2.00f); // no left partner at the line start
  EXPECT_FLOAT_EQ(out[2], 2.06f); // right partner of 2.03 is the hole; that of 2.00 is 2.12 -> pair 2 counts
  EXPECT_NEAR(out[1], 2.03f, 1e-6);
  for (int i : {4, 5})
    EXPECT_NEAR(out[i], in[i], 1e-6) << i;
  EXPECT_FLOAT_EQ(out[7], 2.21f);
  params.symmetric_window = false;
  roomscan::smoothScanLine(in, 8, params, out);
  EXPECT_NEAR(out[0], (2.00f + 2.03f + 2.06f) / 3, 1e-6); // pulled up the ramp by 3 cm
}

// --- Known answers on simulated scans ----------------------------------------------------------------------

TEST(ScanSmoothing, Window5ReducesPlaneResidualAtLeast1_8x)
{
  // A wall 3 m ahead, turned by 15 deg, 4 m wide; 1 cm Gaussian range noise.
  const Eigen::Vector3d n = Eigen::Vector3d(std::cos(15 * kDeg), std::sin(15 * kDeg), 0.0);
  const double d = 3.0;
  const Scene wall = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& dir) {
    return hitPlane(o, dir, n, d, -2.0, 2.0);
  };
  for (double mirror_offset : {0.0, 0.1}) {
    const auto scan = scanSweep(wall, mirror_offset, 0.01, 0.0, 7);
    const double before = rmsToPlane(scan, n, d);
    ASSERT_GT(before, 0.007);
    const auto xyz = toXYZ(scan);
    if (mirror_offset == 0.0) {
      const double after = rmsToPlane(*smoothed(xyz), n, d);
      EXPECT_GE(before / after, 1.8) << "PointXYZ: rms " << before << " -> " << after << " m";
    }
    ScanSmoothingParams params;
    params.mirror_offset = static_cast<float>(mirror_offset);
    const double after = rmsToPlane(*smoothed(scan, params), n, d);
    EXPECT_GE(before / after, 1.8) << "PointScan, mirror offset " << mirror_offset << ": rms " << before << " -> "
                                   << after << " m";
  }
}

TEST(ScanSmoothing, StepEdgeLeavesNoMixedPoints)
{
  // Foreground wall x = 3 m on the right (y < 0), background wall x = 3.5 m: the range steps by 0.5 m at y = 0.
  // Noise 1 cm, clipped to 1.5 cm so that every input point lies within 2 cm of its surface.
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  const Scene step = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& dir) {
    const double fg = hitPlane(o, dir, n, 3.0, -3.0, 0.0);
    return std::isfinite(fg) ? fg : hitPlane(o, dir, n, 3.5, -3.0, 3.0);
  };
  const auto scan = toXYZ(scanSweep(step, 0.0, 0.01, 0.015, 11));
  const auto mixed = [](const pcl::PointCloud<pcl::PointXYZ>& cloud) {
    std::size_t count = 0;
    for (const auto& p : cloud.points)
      count += std::isfinite(p.x) && std::abs(p.x - 3.0f) > 0.02f && std::abs(p.x - 3.5f) > 0.02f;
    return count;
  };
  ASSERT_EQ(mixed(scan), 0u);
  const auto edge_aware = smoothed(scan);
  EXPECT_EQ(mixed(*edge_aware), 0u);
  // The test can see mixed points: the plain window average does make them at the step.
  ScanSmoothingParams plain;
  plain.max_range_jump = kInf;
  EXPECT_GT(mixed(*smoothed(scan, plain)), 50u);
  // And edge awareness still smooths: the foreground wall got flatter.
  pcl::PointCloud<pcl::PointXYZ> fg_in, fg_out;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (std::isfinite(scan[i].x) && scan[i].x < 3.25f) {
      fg_in.push_back(scan[i]);
      fg_out.push_back((*edge_aware)[i]);
    }
  EXPECT_GE(rmsToPlane(fg_in, n, 3.0) / rmsToPlane(fg_out, n, 3.0), 1.5);
}

TEST(ScanSmoothing, PointScanMovesAlongTheRayFromTheMirrorCentre)
{
  const Eigen::Vector3d n(0.0, 0.0, 1.0);
  const Scene floor = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& dir) {
    return hitPlane(o, dir, n, -0.8, -4.0, 4.0);
  };
  const double offset = 0.12;
  auto scan = scanSweep(floor, offset, 0.01, 0.0, 5, -40 * kDeg, -10 * kDeg, 31);
  scan.sensor_origin_ = Eigen::Vector4f(1.0f, 2.0f, 0.5f, 0.0f);
  for (auto& p : scan.points)
    p.getVector3fMap() += scan.sensor_origin_.head<3>();
  ScanSmoothingParams params;
  params.mirror_offset = static_cast<float>(offset);
  const auto out = smoothed(scan, params);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const PointScan& a = scan[i];
    const PointScan& b = (*out)[i];
    ASSERT_EQ(std::isfinite(a.x), std::isfinite(b.x));
    EXPECT_TRUE(sameFloat(a.tilt, b.tilt) && a.beam == b.beam && a.line == b.line) << i;
    if (!std::isfinite(a.x))
      continue;
    const Eigen::Vector3f centre =
      scan.sensor_origin_.head<3>() +
      rotateTilt(Eigen::Vector3d(0.0, 0.0, offset), static_cast<double>(a.tilt)).cast<float>();
    const Eigen::Vector3f ra = a.getVector3fMap() - centre, rb = b.getVector3fMap() - centre;
    EXPECT_NEAR(rb.norm(), b.range, 2e-5) << "the output range is the distance from the mirror centre";
    EXPECT_LT(ra.normalized().cross(rb.normalized()).norm(), 1e-5) << "the direction must not change";
    moved += std::abs(a.range - b.range) > 1e-4f;
  }
  EXPECT_GT(moved, scan.size() / 2);
}

// --- Robustness ----------------------------------------------------------------------------------------------

TEST(ScanSmoothing, AllNanRowsStayNanAndOtherRowsAreSmoothed)
{
  auto scan =
    scanSweep([](const Eigen::Vector3d& o,
                 const Eigen::Vector3d& dir) { return hitPlane(o, dir, Eigen::Vector3d::UnitX(), 3.0, -3.0, 3.0); },
              0.0, 0.01, 0.0, 3, -5 * kDeg, 5 * kDeg, 6);
  for (std::uint32_t row : {0u, 3u, 5u})
    for (std::uint32_t col = 0; col < scan.width; ++col)
      scan.at(col, row).x = scan.at(col, row).y = scan.at(col, row).z = scan.at(col, row).range = kNaN;
  scan.is_dense = false;
  const auto out = smoothed(scan);
  ASSERT_EQ(out->width, scan.width);
  ASSERT_EQ(out->height, scan.height);
  EXPECT_FALSE(out->is_dense);
  std::size_t moved = 0;
  for (std::uint32_t row = 0; row < scan.height; ++row)
    for (std::uint32_t col = 0; col < scan.width; ++col) {
      const auto &a = scan.at(col, row), &b = out->at(col, row);
      if (row == 0 || row == 3 || row == 5)
        EXPECT_TRUE(samePoint(a, b));
      else
        moved += std::isfinite(a.x) && a.x != b.x;
    }
  EXPECT_GT(moved, 100u);
}

TEST(ScanSmoothing, OneColumnCloudIsUnchanged)
{
  pcl::PointCloud<pcl::PointXYZ> cloud(1, 7);
  for (std::uint32_t r = 0; r < 7; ++r)
    cloud.at(0, r) = pcl::PointXYZ(1.0f + 0.01f * r, 0.1f * r, 0.0f);
  cloud.at(0, 4).x = cloud.at(0, 4).y = cloud.at(0, 4).z = kNaN;
  cloud.is_dense = false;
  const auto out = smoothed(cloud);
  ASSERT_EQ(out->width, 1u);
  ASSERT_EQ(out->height, 7u);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    EXPECT_TRUE(samePoint(cloud[i], (*out)[i])) << i; // one beam per line: nothing to average with
}

TEST(ScanSmoothing, OneRowCloud)
{
  QuietPcl quiet;
  pcl::PointCloud<PointScan> line(9, 1);
  for (std::uint16_t c = 0; c < 9; ++c) {
    auto& p = line[c];
    p.range = 2.0f + (c % 2 ? 0.01f : -0.01f);
    p.x = p.range;
    p.y = 0.0f;
    p.z = 0.0f;
    p.tilt = 0.0f;
    p.beam = c;
    p.line = 42;
  }
  // One PointScan line in one row: a scan line, smoothed.
  const auto out = smoothed(line);
  ASSERT_EQ(out->size(), 9u);
  EXPECT_EQ(out->height, 1u);
  EXPECT_NEAR((*out)[4].range, 1.998f, 1e-6); // (3 * 1.99 + 2 * 2.01) / 5
  EXPECT_NEAR((*out)[4].x, (*out)[4].range, 1e-6);

  // Several PointScan lines in one row: not re-organized, rejected.
  auto mixed = line;
  mixed[5].line = 43;
  EXPECT_TRUE(smoothed(mixed)->empty());

  // A plain XYZ row is unorganized: rejected, unless the caller says it is one scan line.
  const auto xyz = toXYZ(line);
  const auto rejected = smoothed(xyz);
  EXPECT_TRUE(rejected->empty());
  EXPECT_EQ(rejected->width * rejected->height, 0u);
  ScanSmoothingParams single;
  single.single_row_is_scan_line = true;
  const auto accepted = smoothed(xyz, single);
  ASSERT_EQ(accepted->size(), 9u);
  EXPECT_NEAR((*accepted)[4].x, 1.998f, 1e-6);
}

TEST(ScanSmoothing, WindowLargerThanTheRowAveragesTheWholeRow)
{
  pcl::PointCloud<pcl::PointXYZ> cloud(4, 2);
  const float r[] = {2.00f, 2.01f, 2.03f, 2.02f, 5.0f, 5.1f, kNaN, 5.2f};
  for (std::size_t i = 0; i < 8; ++i)
    cloud[i] = pcl::PointXYZ(r[i], 0.0f, 0.0f);
  cloud.is_dense = false;
  ScanSmoothingParams params;
  params.window_size = 99;
  params.max_range_jump = kInf;
  params.symmetric_window = false;
  const auto out = smoothed(cloud, params);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR((*out)[i].x, (2.00f + 2.01f + 2.03f + 2.02f) / 4, 1e-6);
  for (std::size_t i : {4u, 5u, 7u})
    EXPECT_NEAR((*out)[i].x, (5.0f + 5.1f + 5.2f) / 3, 1e-6);
  EXPECT_TRUE(std::isnan((*out)[6].x));
  // Symmetric: the window shrinks to what both sides have.
  params.symmetric_window = true;
  const auto sym = smoothed(cloud, params);
  EXPECT_FLOAT_EQ((*sym)[0].x, 2.00f);
  EXPECT_NEAR((*sym)[1].x, (2.00f + 2.01f + 2.03f) / 3, 1e-6);
  EXPECT_NEAR((*sym)[2].x, (2.01f + 2.03f + 2.02f) / 3, 1e-6);
  EXPECT_NEAR((*sym)[5].x, 5.1f, 1e-6); // partner of 5.0 is the hole, partner of the +2 beam is outside
  EXPECT_TRUE(std::isnan((*sym)[6].x));
}

TEST(ScanSmoothing, InPlaceEqualsOutOfPlace)
{
  std::mt19937 rng(9);
  const auto cloud = randomCloud<PointScan>(rng, 50, 8, 0.05);
  ScanSmoothingParams params;
  params.mirror_offset = 0.05f;
  const auto expected = smoothed(cloud, params);
  auto inplace = std::make_shared<pcl::PointCloud<PointScan>>(cloud);
  ScanSmoothing<PointScan> smoothing(params);
  smoothing.setInputCloud(inplace);
  smoothing.filter(*inplace);
  ASSERT_EQ(inplace->width, cloud.width);
  ASSERT_EQ(inplace->height, cloud.height);
  EXPECT_EQ(inplace->sensor_origin_, cloud.sensor_origin_);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_TRUE(samePoint((*inplace)[i], (*expected)[i])) << i;
    moved += !samePoint((*inplace)[i], cloud[i]);
  }
  EXPECT_GT(moved, 0u);
}

TEST(ScanSmoothing, WindowOneIsTheIdentityAndDenseIsKept)
{
  auto scan = toXYZ(
    scanSweep([](const Eigen::Vector3d& o,
                 const Eigen::Vector3d& dir) { return hitPlane(o, dir, Eigen::Vector3d::UnitX(), 3.0, -30.0, 30.0); },
              0.0, 0.01, 0.0, 4, -5 * kDeg, 5 * kDeg, 5));
  // keep only the beams that hit (columns 60..300), so the cloud is dense
  pcl::PointCloud<pcl::PointXYZ> dense(241, scan.height);
  for (std::uint32_t r = 0; r < scan.height; ++r)
    for (std::uint32_t c = 0; c < 241; ++c)
      dense.at(c, r) = scan.at(c + 60, r);
  dense.is_dense = true;
  for (const auto& p : dense.points)
    ASSERT_TRUE(std::isfinite(p.x));
  ScanSmoothingParams one;
  one.window_size = 1;
  const auto same = smoothed(dense, one);
  EXPECT_TRUE(same->is_dense);
  for (std::size_t i = 0; i < dense.size(); ++i)
    EXPECT_TRUE(samePoint(dense[i], (*same)[i])) << i;
  const auto out = smoothed(dense);
  EXPECT_TRUE(out->is_dense);
  for (const auto& p : out->points)
    EXPECT_TRUE(std::isfinite(p.x));
}

TEST(ScanSmoothing, EmptyInputGivesEmptyOutput)
{
  QuietPcl quiet;
  const auto out = smoothed(pcl::PointCloud<pcl::PointXYZ>());
  EXPECT_TRUE(out->empty());
}

TEST(ScanSmoothing, InvalidParamsThrow)
{
  const auto expectThrowNaming = [](const std::function<void()>& f, const std::string& field) {
    try {
      f();
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("roomscan::ScanSmoothing::" + field), std::string::npos) << e.what();
    }
  };
  ScanSmoothing<pcl::PointXYZ> smoothing;
  for (int w : {0, -1, 2, 4})
    expectThrowNaming([&] { smoothing.setWindowSize(w); }, "window_size");
  for (float j : {-0.01f, kNaN})
    expectThrowNaming([&] { smoothing.setMaxRangeJump(j); }, "max_range_jump");
  for (float j : {-0.01f, kNaN, kInf})
    expectThrowNaming([&] { smoothing.setRelativeRangeJump(j); }, "relative_range_jump");
  expectThrowNaming([&] { smoothing.setMirrorOffset(kNaN); }, "mirror_offset");
  ScanSmoothingParams bad;
  bad.window_size = 6;
  expectThrowNaming([&] { ScanSmoothing<PointScan> s(bad); }, "window_size");
  expectThrowNaming([&] { smoothing.setParams(bad); }, "window_size");
  // A rejected value leaves the filter as it was.
  EXPECT_EQ(smoothing.getWindowSize(), 5);
  EXPECT_FLOAT_EQ(smoothing.getMaxRangeJump(), 0.05f);
  EXPECT_NO_THROW(smoothing.setMaxRangeJump(kInf));
  EXPECT_NO_THROW(smoothing.setWindowSize(1));
  EXPECT_EQ(smoothing.getParams().window_size, 1);
}

// --- Real data -----------------------------------------------------------------------------------------------

TEST(ScanSmoothing, SmoothsARealDlutScanAndKeepsItsOrganization)
{
  const std::string path = std::string(ROOMSCAN_SHARED_DATA_DIR) + "/dlut/A601.pcd";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " is absent";
  pcl::PointCloud<pcl::PointXYZ> scan;
  roomscan::loadXYZ(path, scan); // 0 0 0 = no return -> NaN
  ASSERT_GT(scan.height, 1u);
  ScanSmoothingParams params;
  const auto out = smoothed(scan, params);
  ASSERT_EQ(out->width, scan.width);
  ASSERT_EQ(out->height, scan.height);
  EXPECT_EQ(out->is_dense, scan.is_dense);
  std::size_t nan = 0, moved = 0;
  double rough_in = 0.0, rough_out = 0.0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto &a = scan[i], &b = (*out)[i];
    ASSERT_EQ(std::isfinite(a.x), std::isfinite(b.x)) << i;
    if (!std::isfinite(a.x)) {
      ++nan;
      continue;
    }
    const Eigen::Vector3f pa = a.getVector3fMap(), pb = b.getVector3fMap();
    EXPECT_LE(std::abs(pb.norm() - pa.norm()), params.max_range_jump + 1e-5f) << i;
    EXPECT_LT(pa.normalized().cross(pb.normalized()).norm(), 1e-5f) << i;
    moved += pa != pb;
  }
  // Roughness: mean |second difference| of the range along rows, where three neighbours are on one surface.
  for (std::uint32_t r = 0; r < scan.height; ++r)
    for (std::uint32_t c = 1; c + 1 < scan.width; ++c) {
      const float a0 = scan.at(c - 1, r).getVector3fMap().norm(), a1 = scan.at(c, r).getVector3fMap().norm(),
                  a2 = scan.at(c + 1, r).getVector3fMap().norm();
      if (!std::isfinite(a0 + a1 + a2) || std::abs(a2 - a0) > 0.05f)
        continue;
      rough_in += std::abs(a0 - 2 * a1 + a2);
      rough_out += std::abs(out->at(c - 1, r).getVector3fMap().norm() - 2 * out->at(c, r).getVector3fMap().norm() +
                            out->at(c + 1, r).getVector3fMap().norm());
    }
  EXPECT_GT(nan, 0u) << "the DLUT scans have 0 0 0 returns";
  EXPECT_GT(moved, (scan.size() - nan) / 2);
  EXPECT_LT(rough_out, 0.7 * rough_in);
}

TEST(ScanSmoothingCore, TiltSinesAndCosinesMatchTheLibrary)
{
  // A line whose tilt creeps up as the unit turns, with one tilt far off and one missing.
  std::vector<float> tilt;
  for (int i = 0; i < 361; ++i)
    tilt.push_back(static_cast<float>(-1.2 + 0.0003 * i));
  tilt[100] = 0.7f;
  tilt[200] = kNaN;
  tilt.front() = kNaN; // the reference is then the first finite tilt
  std::vector<float> s(tilt.size()), c(tilt.size());
  roomscan::detail::sinCosTilts(tilt.data(), tilt.size(), s.data(), c.data());
  for (std::size_t i = 0; i < tilt.size(); ++i) {
    if (std::isnan(tilt[i])) {
      EXPECT_TRUE(std::isnan(s[i]) && std::isnan(c[i])) << i;
      continue;
    }
    EXPECT_NEAR(s[i], std::sin(static_cast<double>(tilt[i])), 2e-7) << i;
    EXPECT_NEAR(c[i], std::cos(static_cast<double>(tilt[i])), 2e-7) << i;
  }
}
