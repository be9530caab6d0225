// SPDX-License-Identifier: BSD-3-Clause
#include "trajectory/seeded_random.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/sim/trajectory.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace roomscan {

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kQuaternionNormTolerance = 1e-3;

[[noreturn]] void
badLine(const std::string& source, int line, const std::string& what)
{
  throw DataError("'" + source + "' line " + std::to_string(line) + ": " + what);
}

/** The whitespace-separated words of a line, without its comment. */
std::vector<std::string>
words(const std::string& line)
{
  std::istringstream in(line.substr(0, line.find('#')));
  std::vector<std::string> out;
  for (std::string w; in >> w;)
    out.push_back(w);
  return out;
}

double
number(const std::string& word, const std::string& source, int line)
{
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  if (end == word.c_str() || *end != '\0')
    badLine(source, line, "'" + word + "' is not a number");
  if (!std::isfinite(v) || errno == ERANGE)
    badLine(source, line, "'" + word + "' is not a finite number");
  return v;
}

/** The shortest %g form that reads back as exactly v (a sweep index prints as "3", a time keeps every digit). */
std::string
shortest(double v)
{
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v)
      break;
  }
  return buf;
}

[[noreturn]] void
badNoise(const std::string& field, double value, const std::string& valid)
{
  std::ostringstream s;
  s << "roomscan::OdometryNoise::" << field << " = " << value << " is invalid: " << valid;
  throw std::invalid_argument(s.str());
}

} // namespace

Trajectory
parseTum(const std::string& text, const std::string& source)
{
  Trajectory out;
  std::istringstream in(text);
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const std::vector<std::string> w = words(line);
    if (w.empty())
      continue;
    if (w.size() != 8)
      badLine(source, line_number, std::to_string(w.size()) + " values, a TUM pose has 8 (index tx ty tz qx qy qz qw)");
    double v[8];
    for (int k = 0; k < 8; ++k)
      v[k] = number(w[k], source, line_number);
    // TUM order is qx qy qz qw; Eigen's constructor takes w first.
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
      std::ostringstream s;
      s << "the quaternion (qx qy qz qw) = (" << w[4] << " " << w[5] << " " << w[6] << " " << w[7] << ") has norm "
        << norm << ", not 1";
      badLine(source, line_number, s.str());
    }
    q.normalize();
    StampedPose p;
    p.stamp = v[0];
    p.pose = Eigen::Translation3d(v[1], v[2], v[3]) * q;
    p.line = line_number;
    out.push_back(p);
  }
  if (out.empty())
    throw DataError("'" + source + "' holds no pose (TUM lines: index tx ty tz qx qy qz qw)");
  return out;
}

Trajectory
readTum(const std::string& path)
{
  return parseTum(readFile(path), path);
}

std::string
formatTum(const Trajectory& t)
{
  std::string out;
  char buf[256];
  for (const auto& p : t) {
    Eigen::Quaterniond q(p.pose.linear());
    q.normalize();
    if (q.w() < 0.0)
      q.coeffs() = -q.coeffs();
    const Eigen::Vector3d x = p.pose.translation();
    // "+ 0.0" turns a negative zero into zero: the identity prints as zeros.
    std::snprintf(buf, sizeof(buf), " %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", x.x() + 0.0, x.y() + 0.0, x.z() + 0.0,
                  q.x() + 0.0, q.y() + 0.0, q.z() + 0.0, q.w() + 0.0);
    out += shortest(p.stamp) + buf;
  }
  return out;
}

void
writeTum(const std::string& path, const Trajectory& t)
{
  writeFileAtomic(path, formatTum(t));
}

Trajectory
relativeToFirst(const Trajectory& t)
{
  Trajectory out = t;
  if (t.empty())
    return out;
  const Eigen::Isometry3d inv = t.front().pose.inverse();
  for (auto& p : out)
    p.pose = inv * p.pose;
  out.front().pose.setIdentity(); // exactly, not up to rounding
  return out;
}

bool
isUpright(const Eigen::Isometry3d& pose, double tolerance_rad)
{
  const Eigen::Vector3d z = pose.linear().col(2);
  return std::atan2(z.head<2>().norm(), z.z()) <= tolerance_rad;
}

double
headingOf(const Eigen::Isometry3d& pose)
{
  const Eigen::Vector3d x = pose.linear().col(0);
  return std::atan2(x.y(), x.x());
}

void
OdometryNoise::validate() const
{
  if (!(translation_fraction >= 0.0 && translation_fraction <= 1.0))
    badNoise("translation_fraction", translation_fraction, "must lie in [0, 1] m per m");
  if (!(yaw_sigma_deg >= 0.0 && yaw_sigma_deg <= 180.0))
    badNoise("yaw_sigma_deg", yaw_sigma_deg, "must lie in [0, 180] deg");
}

Trajectory
simulateOdometry(const Trajectory& truth, const OdometryNoise& noise, std::uint64_t seed)
{
  noise.validate();
  Trajectory out = truth;
  if (truth.empty())
    return out;
  trajectory::SeededRandom random(seed, 0x0D0);
  out.front().pose.setIdentity();
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const Eigen::Isometry3d step = truth[k - 1].pose.inverse() * truth[k].pose;
    const double sigma = noise.translation_fraction * step.translation().norm();
    // Always three draws per step: the drift of step k does not depend on the sigmas of the others.
    const double ex = random.gaussian(), ey = random.gaussian(), eyaw = random.gaussian();
    Eigen::Isometry3d noisy = step;
    noisy.translation() += Eigen::Vector3d(sigma * ex, sigma * ey, 0.0);
    noisy.linear() = Eigen::AngleAxisd(noise.yaw_sigma_deg * kDeg * eyaw, Eigen::Vector3d::UnitZ()) * step.linear();
    out[k].pose = out[k - 1].pose * noisy;
  }
  return out;
}

std::uint64_t
sweepSeed(std::uint64_t seed, std::uint64_t k)
{
  std::uint64_t state = seed;
  trajectory::splitmix64(state);
  state ^= k * 0xBF58476D1CE4E5B9ULL;
  return trajectory::splitmix64(state);
}

} // namespace roomscan
