// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/exceptions.h>
#include <roomscan/sim/trajectory.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <pcl/common/transforms.h>

#include <cmath>
#include <utility>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace roomscan {

namespace {

constexpr double kDeg = M_PI / 180.0;

std::uint64_t
splitmix64(std::uint64_t& state)
{
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/** Standard normal sample of the counter-based stream (seed, measurement, beam): Box-Muller. */
double
gaussian(std::uint64_t seed, std::int64_t m, int j)
{
  std::uint64_t state =
    seed * 0xD1B54A32D192ED03ULL ^ (static_cast<std::uint64_t>(m) << 20) ^ static_cast<std::uint64_t>(j);
  splitmix64(state);
  const double u1 = (static_cast<double>(splitmix64(state) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

/** std::round (halves away from zero) without the library call for the magnitudes of quantized ranges. */
inline double
roundHalfAway(double x)
{
  if (!(std::abs(x) < 0x1.0p52))
    return std::round(x);
  const double t = static_cast<double>(static_cast<std::int64_t>(x)); // trunc; x - t is exact
  const double rest = x - t;
  // No branch: the fraction is random, a branch on it would mispredict every other time.
  return std::copysign(t + static_cast<double>(rest >= 0.5) - static_cast<double>(rest <= -0.5), x);
}

/** R(theta) of TILT_UNIT.md: rotation about y, positive = nose up. */
Eigen::Vector3d
tiltRotate(double theta, const Eigen::Vector3d& p)
{
  const double c = std::cos(theta), s = std::sin(theta);
  return {p.x() * c - p.z() * s, p.y(), p.x() * s + p.z() * c};
}

[[noreturn]] void
bad(const std::string& field, double value, const std::string& valid)
{
  std::ostringstream s;
  s << "roomscan::VirtualTiltScanner::Params::" << field << " = " << value << " is invalid: " << valid;
  throw std::invalid_argument(s.str());
}

} // namespace

void
VirtualTiltScanner::Params::placeAt(const Eigen::Isometry3d& pose)
{
  position = pose.translation();
  yaw_deg = headingOf(pose) / kDeg;
}

Eigen::Isometry3d
VirtualTiltScanner::Params::standingPose() const
{
  return Eigen::Translation3d(position) * Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ());
}

void
VirtualTiltScanner::Params::validate() const
{
  if (!(noise_sigma >= 0.0) || !std::isfinite(noise_sigma))
    bad("noise_sigma", noise_sigma, "must be >= 0 m");
  if (!(tilt_min_deg >= -kUnitLimitDeg && tilt_min_deg <= kUnitLimitDeg))
    bad("tilt_min_deg", tilt_min_deg, "must lie within the tilt unit's range [-45, 45] deg");
  if (!(tilt_max_deg >= -kUnitLimitDeg && tilt_max_deg <= kUnitLimitDeg))
    bad("tilt_max_deg", tilt_max_deg, "must lie within the tilt unit's range [-45, 45] deg");
  if (!(tilt_max_deg - tilt_min_deg >= 1.0))
    bad("tilt_max_deg", tilt_max_deg, "must exceed tilt_min_deg by at least 1 deg");
  if (!(tilt_speed_deg_s > 0.0) || !std::isfinite(tilt_speed_deg_s))
    bad("tilt_speed_deg_s", tilt_speed_deg_s, "must be > 0 deg/s");
  if (tilt_speed_deg_s * scanner.measurementDuration() > (tilt_max_deg - tilt_min_deg) / 4)
    bad("tilt_speed_deg_s", tilt_speed_deg_s, "is too fast: fewer than 4 measurements per sweep");
  if (!(lead_in_deg >= 0.0) || tilt_min_deg + lead_in_deg > tilt_max_deg)
    bad("lead_in_deg", lead_in_deg, "must be >= 0 deg and keep the start inside the sweep limits");
  if (!std::isfinite(mirror_offset) || std::abs(mirror_offset) > 0.5)
    bad("mirror_offset", mirror_offset, "must be within [-0.5, 0.5] m");
  if (threads < 0)
    bad("threads", threads, "must be >= 0 (0 = all cores)");
  if (!(gt_cell_size > 0.0))
    bad("gt_cell_size", gt_cell_size, "must be > 0 m");
  if (scanner.beams() < 2 || !(scanner.max_range > scanner.min_range) || !(scanner.period > 0.0) ||
      scanner.rotations < 1)
    bad("scanner.fov_deg", scanner.fov_deg, "the scanner model is inconsistent");
}

VirtualTiltScanner::VirtualTiltScanner(const Scene& scene, const Params& params) : scene_(scene), params_(params)
{
  params_.validate();
  const Eigen::Vector3d position = params.position.allFinite() ? params.position : scene.defaultPosition();
  const double yaw = std::isfinite(params.yaw_deg) ? params.yaw_deg * kDeg : scene.defaultYaw();
  if (!scene.insideRoom(position)) {
    std::ostringstream s;
    s << "scene '" << scene.name() << "': scanner pose (" << position.x() << ", " << position.y() << ", "
      << position.z() << ") is outside every room";
    throw DataError(s.str());
  }
  pose_ = Eigen::Translation3d(position) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  step_ = std::max(
    1, static_cast<int>(std::lround(params.tilt_speed_deg_s * params.scanner.measurementDuration() / kTickDeg)));
  lo_ = static_cast<std::int32_t>(std::ceil(params.tilt_min_deg / kTickDeg - 1e-9));
  hi_ = static_cast<std::int32_t>(std::floor(params.tilt_max_deg / kTickDeg + 1e-9));
  start_ = std::min(hi_, static_cast<std::int32_t>(std::lround((params.tilt_min_deg + params.lead_in_deg) / kTickDeg)));
}

std::int64_t
VirtualTiltScanner::turnMeasurement(int k) const
{
  const std::int64_t n0 = (start_ - lo_) / step_;
  const std::int64_t n_up = (hi_ - (start_ - n0 * step_)) / step_;
  return n0 + k * n_up;
}

std::int32_t
VirtualTiltScanner::ticksAtMeasurement(std::int64_t m) const
{
  const std::int64_t n0 = (start_ - lo_) / step_;
  const std::int32_t p_lo = static_cast<std::int32_t>(start_ - n0 * step_);
  const std::int64_t n_up = (hi_ - p_lo) / step_;
  if (m <= n0)
    return static_cast<std::int32_t>(start_ - m * step_);
  const std::int64_t phase = (m - n0) % (2 * n_up);
  return static_cast<std::int32_t>(phase <= n_up ? p_lo + phase * step_ : p_lo + (2 * n_up - phase) * step_);
}

int
VirtualTiltScanner::directionOfMeasurement(std::int64_t m) const
{
  return ticksAtMeasurement(m + 1) > ticksAtMeasurement(m) ? 1 : -1;
}

double
VirtualTiltScanner::tiltAt(double t) const
{
  const double dur = params_.scanner.measurementDuration();
  const auto m = static_cast<std::int64_t>(std::floor(t / dur));
  const double f = t / dur - m;
  const double a = ticksAtMeasurement(m), b = ticksAtMeasurement(m + 1);
  return (a + (b - a) * f) * kTickDeg * kDeg;
}

SimulatedSweep
VirtualTiltScanner::simulateRange(std::int64_t first, std::int64_t count) const
{
  const ScannerModel& sc = params_.scanner;
  const int W = sc.beams();
  const int H = static_cast<int>(count);
  const double dur = sc.measurementDuration();
  SimulatedSweep sweep;
  sweep.cloud.resize(static_cast<std::size_t>(W) * H);
  sweep.cloud.width = W;
  sweep.cloud.height = H;
  sweep.cloud.is_dense = false;
  sweep.faces.assign(sweep.cloud.size(), -1);
  sweep.telegram.resize(H);
  sweep.start_time.resize(H);
  // Per-beam constants: untilted direction and the fraction of the measurement at which it fires.
  std::vector<Eigen::Vector3d> dirs(W);
  std::vector<double> frac(W);
  for (int j = 0; j < W; ++j) {
    const double a = sc.beamAngleDeg(j) * kDeg;
    dirs[j] = Eigen::Vector3d(std::sin(a), -std::cos(a), 0.0);
    frac[j] = sc.beamTime(j) / dur;
  }
  const Eigen::Vector3d mirror(0.0, 0.0, params_.mirror_offset);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Matrix3d Rw = pose_.linear();
  const Eigen::Vector3d tw = pose_.translation();
  const RayCaster& caster = scene_.caster();
  const int threads = params_.threads;
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads > 0 ? threads : omp_get_max_threads())
  for (int i = 0; i < H; ++i) {
    const std::int64_t m = first + i;
    sweep.telegram[i] = static_cast<std::uint32_t>(m);
    sweep.start_time[i] = m * dur;
    const double th0 = ticksAtMeasurement(m) * kTickDeg * kDeg;
    const double th1 = ticksAtMeasurement(m + 1) * kTickDeg * kDeg;
    int hint = -1; // neighbouring beams mostly hit the same shape: test it first (same result, faster)
    for (int j = 0; j < W; ++j) {
      const double theta = th0 + (th1 - th0) * frac[j];
      const Eigen::Vector3d o_s = tiltRotate(theta, mirror);
      const Eigen::Vector3d d_s = tiltRotate(theta, dirs[j]);
      const RayHit hit = caster.cast(Rw * o_s + tw, Rw * d_s, sc.max_range + 1.0, hint);
      hint = hit.shape;
      PointScan& p = sweep.cloud[static_cast<std::size_t>(i) * W + j];
      p.tilt = static_cast<float>(theta);
      p.beam = static_cast<std::uint16_t>(j);
      p.line = static_cast<std::uint32_t>(i);
      double r = std::numeric_limits<double>::infinity();
      if (hit.face >= 0) {
        r = hit.t + (params_.noise_sigma > 0.0 ? params_.noise_sigma * gaussian(params_.seed, m, j) : 0.0);
        r = roundHalfAway(r / sc.range_resolution) * sc.range_resolution;
      }
      if (hit.face >= 0 && r <= sc.max_range && r >= sc.min_range && r > 0.0) {
        const Eigen::Vector3d q = o_s + r * d_s;
        p.x = static_cast<float>(q.x());
        p.y = static_cast<float>(q.y());
        p.z = static_cast<float>(q.z());
        p.range = static_cast<float>(r);
        sweep.faces[static_cast<std::size_t>(i) * W + j] = hit.face;
      } else {
        p.x = p.y = p.z = p.range = nan;
      }
    }
  }
  sweep.cloud.sensor_origin_.setZero();
  sweep.cloud.sensor_orientation_.setIdentity();
  return sweep;
}

std::vector<SimulatedSweep>
VirtualTiltScanner::simulate(int sweeps, bool keep_partial) const
{
  if (sweeps < 0)
    throw std::invalid_argument("roomscan::VirtualTiltScanner::simulate: sweeps = " + std::to_string(sweeps) +
                                " must be >= 0");
  std::vector<SimulatedSweep> out;
  if (keep_partial && turnMeasurement(0) > 0) {
    out.push_back(simulateRange(0, turnMeasurement(0)));
    out.back().partial = true;
  }
  for (int k = 0; k < sweeps; ++k)
    out.push_back(simulateRange(turnMeasurement(k), turnMeasurement(k + 1) - turnMeasurement(k)));
  return out;
}

void
VirtualTiltScanner::groundTruth(const SimulatedSweep& sweep, std::vector<int>& labels,
                                std::vector<GroundTruthPlane>& planes) const
{
  const auto& faces = scene_.faces();
  const double cell = params_.gt_cell_size;
  // Points per (face, cell) in the sweep's own frame.
  std::unordered_map<int, std::unordered_map<std::uint64_t, int>> cells;
  std::unordered_map<int, std::size_t> counts;
  for (std::size_t i = 0; i < sweep.cloud.size(); ++i) {
    const int f = sweep.faces[i];
    if (f < 0)
      continue;
    const auto& p = sweep.cloud[i];
    const auto key = [&](float v) { return static_cast<std::uint64_t>(std::floor(v / cell) + (1 << 20)) & 0x1FFFFF; };
    ++cells[f][(key(p.x) << 42) | (key(p.y) << 21) | key(p.z)];
    ++counts[f];
  }
  planes.clear();
  std::vector<bool> significant(faces.size(), false);
  // The sweep's frame relative to the scene: scene = pose_ * sensor_frame; a transformed sweep carries its
  // own sensor origin/orientation (transformSweep), which maps its frame to the original sensor frame.
  const Eigen::Isometry3d sweep_to_sensor = (Eigen::Translation3d(sweep.cloud.sensor_origin_.head<3>().cast<double>()) *
                                             sweep.cloud.sensor_orientation_.cast<double>())
                                              .inverse();
  const Eigen::Isometry3d sweep_to_scene = pose_ * sweep_to_sensor;
  for (const auto& [f, per_cell] : cells) {
    const SceneFace& face = faces[f];
    if (!face.planar)
      continue;
    GroundTruthPlane g;
    g.id = f;
    g.name = face.name;
    g.label = face.label;
    g.points = counts[f];
    for (const auto& [k, n] : per_cell)
      g.cells += n >= params_.gt_min_points_per_cell ? 1 : 0;
    g.significant = static_cast<int>(g.cells) >= params_.gt_min_cells;
    significant[f] = g.significant;
    // n_w . (A x + b) = d_w  ->  (A^T n_w) . x = d_w - n_w . b
    const Eigen::Vector3d n = sweep_to_scene.linear().transpose() * face.normal;
    double d = face.d - face.normal.dot(sweep_to_scene.translation());
    Eigen::Vector3d nn = n;
    const Eigen::Vector3d origin = sweep.cloud.sensor_origin_.head<3>().cast<double>();
    if (nn.dot(origin) - d < 0.0) {
      nn = -nn;
      d = -d;
    }
    g.normal = nn.cast<float>();
    g.d = static_cast<float>(d);
    planes.push_back(g);
  }
  std::sort(planes.begin(), planes.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  labels.assign(sweep.cloud.size(), -1);
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (sweep.faces[i] >= 0 && significant[sweep.faces[i]])
      labels[i] = sweep.faces[i];
}

void
transformSweep(const Eigen::Isometry3f& T, SimulatedSweep& sweep, std::vector<GroundTruthPlane>& planes)
{
  pcl::transformPointCloud(sweep.cloud, sweep.cloud, T.matrix());
  const Eigen::Isometry3f old =
    Eigen::Translation3f(sweep.cloud.sensor_origin_.head<3>()) * sweep.cloud.sensor_orientation_;
  const Eigen::Isometry3f now = T * old;
  sweep.cloud.sensor_origin_.head<3>() = now.translation();
  sweep.cloud.sensor_origin_[3] = 0.0f;
  sweep.cloud.sensor_orientation_ = Eigen::Quaternionf(now.linear());
  for (auto& g : planes) {
    const Eigen::Vector3f n = T.linear() * g.normal;
    g.d = g.d + n.dot(T.translation());
    g.normal = n;
  }
}

} // namespace roomscan
