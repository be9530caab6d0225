// SPDX-License-Identifier: BSD-3-Clause
// roomscan register: the pose of one sweep in the frame of another, from their planes.
#include "command.h"
#include "output_paths.h"
#include "plane_options.h"
#include "progress.h"
#include "viewpoint_option.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/registration/plane_registration_pcl.h>
#include <roomscan/up_direction.h>

#include <pcl/common/transforms.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace roomscan::apps {

namespace {

struct RegisterOptions
{
  std::string source, target, init, out, aligned, up = "0,0,1";
  double max_tilt_deg = PlaneRegistrationParams().max_tilt_deg;
  bool quiet = false, force = false;
  PlaneOptions plane_options;
};

/** --init "tx ty tz qx qy qz qw" (commas allowed): the source pose in the target frame. \throws invalid_argument */
Eigen::Isometry3d
parseInit(const std::string& text)
{
  std::string spaced = text;
  for (char& c : spaced)
    c = c == ',' ? ' ' : c;
  std::stringstream ss(spaced);
  double v[7];
  for (double& x : v)
    if (!(ss >> x) || !std::isfinite(x))
      throw std::invalid_argument("--init must be 'tx ty tz qx qy qz qw' (7 numbers), got '" + text + "'");
  std::string rest;
  if (ss >> rest)
    throw std::invalid_argument("--init must be 'tx ty tz qx qy qz qw' (7 numbers), got '" + text + "'");
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > 1e-3)
    throw std::invalid_argument("--init: the quaternion (qx qy qz qw) must have norm 1, got " +
                                std::to_string(q.norm()));
  Eigen::Isometry3d pose = Eigen::Translation3d(v[0], v[1], v[2]) * q.normalized();
  return pose;
}

nlohmann::json
vec(const Eigen::Vector3d& v)
{
  return {v.x(), v.y(), v.z()};
}

nlohmann::json
resultDocument(const RegisterOptions& o, const PlaneRegistration<pcl::PointXYZ>& reg, double total_ms)
{
  const PlaneRegistrationResult& r = reg.getResult();
  const Eigen::Quaterniond q(r.pose.linear());
  nlohmann::json doc;
  doc["source"] = o.source;
  doc["target"] = o.target;
  doc["converged"] = r.converged;
  if (!r.converged)
    doc["reason"] = r.reason;
  doc["pose"] = {
    r.pose.translation().x(), r.pose.translation().y(), r.pose.translation().z(), q.x(), q.y(), q.z(), q.w()};
  nlohmann::json matrix = nlohmann::json::array(), covariance = nlohmann::json::array();
  for (int i = 0; i < 4; ++i)
    matrix.push_back({r.pose.matrix()(i, 0), r.pose.matrix()(i, 1), r.pose.matrix()(i, 2), r.pose.matrix()(i, 3)});
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 6; ++j)
      row.push_back(r.covariance(i, j));
    covariance.push_back(row);
  }
  doc["matrix"] = matrix;
  doc["covariance"] = covariance;
  doc["covariance_order"] = "rotation x, y, z [rad] (left, target frame), translation x, y, z [m]";
  doc["matched"] = nlohmann::json::array();
  for (const auto& [s, t] : r.matched)
    doc["matched"].push_back({s, t});
  nlohmann::json unconstrained = {{"translation", nlohmann::json::array()}, {"rotation", nlohmann::json::array()}};
  for (const auto& d : r.unconstrained_translation)
    unconstrained["translation"].push_back(vec(d));
  for (const auto& d : r.unconstrained_rotation)
    unconstrained["rotation"].push_back(vec(d));
  doc["unconstrained"] = unconstrained;
  doc["stats"] = {{"source_planes", reg.getSourcePlanes().size()},
                  {"target_planes", reg.getTargetPlanes().size()},
                  {"hypotheses", r.hypotheses},
                  {"rotations", r.rotations},
                  {"explained", r.explained},
                  {"rms", r.rms}};
  const PlaneRegistrationTiming& t = reg.getTiming();
  doc["timing_ms"] = {{"extract_source", t.extract_source},
                      {"extract_target", t.extract_target},
                      {"register", t.register_planes},
                      {"total", total_ms}};
  return doc;
}

/** The source's x, y, z moved into the target frame (organized layout kept), its sensor pose there as VIEWPOINT. */
void
writeAligned(const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& source, const Eigen::Isometry3d& pose)
{
  pcl::PointCloud<pcl::PointXYZ> moved;
  const Eigen::Affine3f transform(pose.matrix().cast<float>());
  pcl::transformPointCloud(source, moved, transform);
  const Eigen::Isometry3f sensor =
    pose.cast<float>() * (Eigen::Translation3f(source.sensor_origin_.head<3>()) * source.sensor_orientation_);
  moved.sensor_origin_.head<3>() = sensor.translation();
  moved.sensor_origin_[3] = 0.0f;
  moved.sensor_orientation_ = Eigen::Quaternionf(sensor.linear());
  savePCD(path, moved);
}

int
runRegister(RegisterOptions& o)
{
  o.quiet = o.quiet || quiet();
  const GridPlaneParams params = o.plane_options.resolved();
  const bool have_guess = !o.init.empty();
  const Eigen::Matrix4f guess =
    have_guess ? Eigen::Matrix4f(parseInit(o.init).matrix().cast<float>()) : Eigen::Matrix4f::Identity();
  std::vector<std::string> outputs;
  for (const std::string& path : {o.out, o.aligned})
    if (!path.empty())
      outputs.push_back(path);
  checkOutputs(outputs, {o.source, o.target}, o.force);
  const auto start = std::chrono::steady_clock::now();
  const auto source = loadSensorCloud(o.source, "auto", false, o.quiet).cloud;
  const auto target = loadSensorCloud(o.target, "auto", false, o.quiet).cloud;
  PlaneRegistration<pcl::PointXYZ> reg;
  reg.setExtractionParams(params);
  PlaneRegistrationParams registration;
  registration.up = parseUpVector(o.up, "--up must be x,y,z").cast<double>().normalized();
  registration.max_tilt_deg = o.max_tilt_deg;
  reg.setRegistrationParams(registration);
  reg.setIdentityIsGuess(have_guess);
  reg.setInputSource(source);
  reg.setInputTarget(target);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  reg.align(aligned, guess);
  const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const PlaneRegistrationResult& r = reg.getResult();
  // Everything is computed: now write.
  if (!o.out.empty())
    writeFileAtomic(o.out, resultDocument(o, reg, total_ms).dump(1) + "\n");
  if (!o.aligned.empty() && r.converged)
    writeAligned(o.aligned, *source, r.pose);
  if (!r.converged) {
    std::fprintf(stderr, "roomscan: cannot register '%s' on '%s': %s\n", printable(o.source).c_str(),
                 printable(o.target).c_str(), r.reason.c_str());
    return 3;
  }
  if (!o.quiet) {
    const Eigen::Vector3d t = r.pose.translation();
    const double angle = Eigen::AngleAxisd(r.pose.linear()).angle() * 180.0 / M_PI;
    std::printf("%s -> %s: t = (%.4f, %.4f, %.4f) m, rotation %.3f deg, %zu planes matched, %zu directions "
                "unconstrained, %.1f ms\n",
                o.source.c_str(), o.target.c_str(), t.x(), t.y(), t.z(), angle, r.matched.size(),
                r.unconstrained_translation.size() + r.unconstrained_rotation.size(), total_ms);
  }
  return 0;
}

} // namespace

Runner
addRegister(CLI::App& sub)
{
  auto o = std::make_shared<RegisterOptions>();
  o->plane_options.params.outline = OutlineType::hull; // keeps coplanar furniture apart when matching
  sub.add_option("source", o->source, "The sweep to place (PCD, PLY or text; its sensor frame)")->required();
  sub.add_option("target", o->target, "The reference sweep")->required();
  sub.add_option("--init", o->init,
                 "Guess of the source pose in the target frame, 'tx ty tz qx qy qz qw' (odometry; without it every "
                 "hypothesis is searched)");
  sub.add_option("-o,--output", o->out,
                 "Write RESULT.json: pose, matrix, covariance, matched planes, unconstrained directions, converged, "
                 "reason, timing_ms (- = stdout)");
  sub.add_option("--aligned", o->aligned, "Write the source's x, y, z moved into the target frame as PCD");
  sub.add_flag("--force", o->force, "Allow an output to replace an input");
  sub.add_option("--up", o->up, "Both sensors' up in their own frames, x,y,z (see --max-tilt)")->capture_default_str();
  sub
    .add_option("--max-tilt", o->max_tilt_deg,
                "Without --init: rotations that tilt the source's up more than this from the target's are not "
                "searched [deg] (a robot's sensor stays upright; 180 searches all)")
    ->capture_default_str();
  addPlaneOptions(sub, o->plane_options);
  sub.add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  return [o] { return runRegister(*o); };
}

} // namespace roomscan::apps
