// SPDX-License-Identifier: BSD-3-Clause
// PlaneMap: the orchestrator of the stages in plane_map/ (fusion, association, optimization, map_json), and
// PlaneMapParams::validate.
#include <roomscan/mapping/plane_map.h>

#include "plane_map/association.h"
#include "plane_map/cylinders.h"
#include "plane_map/fusion.h"
#include "plane_map/labelling.h"
#include "plane_map/map_json.h"
#include "plane_map/optimization.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/output_file.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/planes_document.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

using namespace plane_map;

/** The band about a map plane in which points lie on it [standard deviations of its points] (labelUnexplained(),
  * single_view_contradiction), and labelUnexplained()'s margin about its outline [m]. On the map bench's walks 2 and 3
  * sigmas, and margins of 0 and 5 cm, label the same faces; 0.5 sigma finds fewer. */
constexpr double kBandSigmas = 3.0;
constexpr double kUnexplainedOutlineMargin = 0.05;

/** Two map planes a sweep saw apart are one surface all the same when their outlines share at least this much of the
  * smaller one's area. Over the map bench's survey the shares were 0 (hulls that touch, as two desks side by side:
  * the office loop's desks share under 0.1 %) or 9-14 % and more (a corridor's wall left in overlapping pieces). */
constexpr double kSameSurfaceOverlap = 0.05;

/** validate()'s check of one field (requireValid with this struct's name). */
void
require(bool ok, const char* field, double value, const char* valid)
{
  requireValid(ok, "roomscan::PlaneMapParams::validate", field, value, valid);
}

double
msSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/** A skipped sweep: the reason, the guess (identity without one) as the pose; the map is untouched. */
PlaneMapSweepResult
skipped(PlaneMapSweepResult r, const std::string& reason, const std::optional<Eigen::Isometry3d>& guess,
        PlaneMapStats& stats)
{
  r.converged = false;
  r.reason = reason;
  r.pose = guess ? *guess : Eigen::Isometry3d::Identity();
  std::fill(r.labels.begin(), r.labels.end(), -1);
  stats.skipped.emplace_back(r.sweep, reason);
  return r;
}

/** Share of the area of the sweep planes that take part in the registration (size and finiteness as registerPlanes
  * reads them) that the registration matched. */
double
sweepExplained(const std::vector<Plane>& planes, const PlaneRegistrationResult& reg,
               const PlaneRegistrationParams& params)
{
  std::set<int> matched;
  for (const auto& pair : reg.matched)
    matched.insert(pair.first);
  double total = 0.0, explained = 0.0;
  for (const Plane& p : planes) {
    const double area = p.area();
    if (!p.normal.allFinite() || !std::isfinite(p.d) || static_cast<int>(p.inliers.size()) < params.min_plane_points ||
        area < params.min_plane_area)
      continue;
    total += area;
    explained += matched.count(p.id) ? area : 0.0;
  }
  return total > 0.0 ? explained / total : 0.0;
}

PoseTable
poseTable(const std::vector<MapPose>& poses)
{
  PoseTable table;
  for (const MapPose& p : poses)
    table[p.sweep] = p.pose;
  return table;
}

/** A possible box face's inliers as MapObservation::face_points keeps them (facePointsOf). */
std::vector<Eigen::Vector3d>
facePoints(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Plane& plane)
{
  std::vector<Eigen::Vector3d> inliers;
  inliers.reserve(plane.inliers.size());
  for (const auto i : plane.inliers)
    if (i >= 0 && static_cast<std::size_t>(i) < cloud.size() && std::isfinite(cloud[i].x))
      inliers.push_back(cloud[i].getVector3fMap().cast<double>());
  return facePointsOf(inliers);
}

/** The face points of every map plane in the map frame (withoutStrays), as one cloud, and per plane (faces parallel
  * to planes) its points' indices in it as the plane's inliers: what CuboidComposer::setInputCloud takes. */
pcl::PointCloud<pcl::PointXYZ>::Ptr
facePointCloud(const std::vector<MapPlane>& planes, const PoseTable& poses, std::vector<Plane>& faces)
{
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (std::size_t k = 0; k < planes.size(); ++k) {
    faces[k].inliers.clear(); // (a plane without face points keeps the extent of its outline)
    std::vector<Eigen::Vector3d> in_map;
    for (const MapObservation& o : planes[k].observations) {
      const auto pose = poses.find(o.sweep);
      if (pose != poses.end())
        for (const auto& x : o.face_points)
          in_map.push_back(pose->second * x);
    }
    for (const auto& x : withoutStrays(in_map)) {
      faces[k].inliers.push_back(static_cast<int>(cloud->size()));
      cloud->push_back(pcl::PointXYZ(static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())));
    }
  }
  return cloud;
}

} // namespace

GridPlaneParams
PlaneMapParams::defaultExtraction()
{
  GridPlaneParams p;
  p.outline = OutlineType::hull;
  return p;
}

PlaneRegistrationParams
PlaneMapParams::defaultRegistration()
{
  PlaneRegistrationParams p;
  p.min_explained = 0.01;
  p.min_explained_with_guess = 0.01;
  return p;
}

void
PlaneMapParams::validate() const
{
  extraction.validate();
  registration.validate();
  require(min_plane_points >= 0, "min_plane_points", min_plane_points, ">= 0");
  require(local_sweeps >= 1, "local_sweeps", local_sweeps, ">= 1");
  require(min_sweep_explained > 0 && min_sweep_explained <= 1, "min_sweep_explained", min_sweep_explained, "in (0, 1]");
  require(association_angle_deg > 0 && association_angle_deg < 45, "association_angle_deg", association_angle_deg,
          "in (0, 45) deg");
  require(association_offset > 0, "association_offset", association_offset, "> 0 m");
  require(association_sigmas >= 0, "association_sigmas", association_sigmas, ">= 0");
  require(max_outline_gap >= 0, "max_outline_gap", max_outline_gap, ">= 0 m");
  require(max_step_translation > 0, "max_step_translation", max_step_translation, "> 0 m");
  require(max_step_rotation_deg > 0 && max_step_rotation_deg <= 180, "max_step_rotation_deg", max_step_rotation_deg,
          "in (0, 180] deg");
  require(max_step_height > 0, "max_step_height", max_step_height, "> 0 m");
  require(rival_share > 0 && rival_share <= 1, "rival_share", rival_share, "in (0, 1]");
  require(optimize_iterations >= 1, "optimize_iterations", optimize_iterations, ">= 1");
  require(pose_prior_sigma > 0, "pose_prior_sigma", pose_prior_sigma, "> 0");
  require(cylinder_join_angle_deg > 0 && cylinder_join_angle_deg < 90, "cylinder_join_angle_deg",
          cylinder_join_angle_deg, "in (0, 90) deg");
  require(cylinder_join_distance > 0, "cylinder_join_distance", cylinder_join_distance, "> 0 m");
  require(single_view_contradiction >= 0 && std::isfinite(single_view_contradiction), "single_view_contradiction",
          single_view_contradiction, "finite, >= 0 (0 = never)");
  cylinders.validate();
  cuboids.validate();
}

void
PlaneMap::setParams(const PlaneMapParams& params)
{
  params.validate();
  params_ = params;
}

PlaneMapSweepResult
PlaneMap::addSweep(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::optional<Eigen::Isometry3d>& guess)
{
  const auto start = std::chrono::steady_clock::now();
  std::vector<Plane> planes;
  float noise_sigma = std::numeric_limits<float>::quiet_NaN();
  if (!cloud.empty()) {
    GridPlaneSegmentation<pcl::PointXYZ> seg;
    seg.setParams(params_.extraction);
    seg.setInputCloud(std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(cloud));
    seg.extract(planes);
    noise_sigma = seg.getStats().noise_sigma;
  }
  const double extract_ms = msSince(start);
  PlaneMapSweepResult r = add(planes, cloud.size(), guess, &cloud, noise_sigma);
  r.extract_ms = extract_ms;
  return r;
}

PlaneMapSweepResult
PlaneMap::addPlanes(const std::vector<Plane>& planes, std::size_t points, const std::optional<Eigen::Isometry3d>& guess)
{
  return add(planes, points, guess, nullptr, std::numeric_limits<float>::quiet_NaN());
}

std::vector<int>
PlaneMap::fuseObservation(const MapObservation& observation, const std::vector<int>& matches, const Plane& source,
                          const pcl::PointCloud<pcl::PointXYZ>* cloud, const Eigen::Isometry3d& pose,
                          PlaneMapSweepResult& r)
{
  if (matches.empty()) {
    MapPlane m;
    m.id = next_id_++;
    m.observations.push_back(observation);
    planes_.push_back(std::move(m));
    ++r.created;
    return std::vector<int>(source.inliers.size(), planes_.back().id);
  }
  auto find = [&](int id) {
    return std::find_if(planes_.begin(), planes_.end(), [id](const MapPlane& m) { return m.id == id; });
  };
  auto seen_together = [](const std::vector<int>& a, const std::vector<int>& b) {
    return std::any_of(b.begin(), b.end(), [&](int s) { return std::find(a.begin(), a.end(), s) != a.end(); });
  };
  // The closest map plane is joined; the others merge with it unless a sweep saw them apart, side by side (two desks
  // with floor between them): those take their share of the inliers instead, as a viewpoint that hid the floor saw
  // one plane. Two landmarks over one place of a plane are one surface, whatever a sweep's extraction made of it (a
  // wall it left in two overlapping pieces).
  std::vector<int> group{resolve(matches[0])}, apart;
  std::vector<int> sweeps = find(group[0])->sweeps;
  for (std::size_t i = 1; i < matches.size(); ++i) {
    const int id = resolve(matches[i]);
    if (std::find(group.begin(), group.end(), id) != group.end() ||
        std::find(apart.begin(), apart.end(), id) != apart.end())
      continue;
    const MapPlane& other = *find(id);
    if (seen_together(sweeps, other.sweeps) && outlineOverlap(*find(group[0]), other) < kSameSurfaceOverlap) {
      apart.push_back(id);
      continue;
    }
    group.push_back(id);
    sweeps.insert(sweeps.end(), other.sweeps.begin(), other.sweeps.end());
  }
  const int target = *std::min_element(group.begin(), group.end());
  for (int id : group) {
    if (id == target)
      continue;
    auto from = find(id);
    auto into = find(target);
    into->observations.insert(into->observations.end(), from->observations.begin(), from->observations.end());
    merged_[id] = target;
    planes_.erase(from);
    ++r.merged;
  }
  ++r.joined;
  if (apart.empty() || cloud == nullptr) {
    find(target)->observations.push_back(observation);
    return std::vector<int>(source.inliers.size(), target);
  }
  std::vector<int> ids{target};
  ids.insert(ids.end(), apart.begin(), apart.end());
  std::vector<const MapPlane*> candidates;
  for (int id : ids)
    candidates.push_back(&*find(id));
  std::vector<Eigen::Vector3d> inliers;
  for (const auto index : source.inliers)
    inliers.push_back((*cloud)[static_cast<std::size_t>(index)].getVector3fMap().cast<double>());
  std::vector<int> part;
  const std::vector<MapObservation> parts = splitObservation(observation, inliers, pose, candidates, part);
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (parts[k].points >= 3)
      find(ids[k])->observations.push_back(parts[k]);
  std::vector<int> out(part.size());
  for (std::size_t i = 0; i < part.size(); ++i)
    out[i] = ids[static_cast<std::size_t>(part[i])];
  return out;
}

PlaneMapSweepResult
PlaneMap::add(const std::vector<Plane>& planes, std::size_t points, const std::optional<Eigen::Isometry3d>& guess,
              const pcl::PointCloud<pcl::PointXYZ>* cloud, float noise_sigma)
{
  PlaneMapSweepResult r;
  r.sweep = stats_.sweeps++;
  r.labels.assign(points, -1);
  r.planes = static_cast<int>(planes.size());
  std::vector<MapObservation> observations;
  std::vector<const Plane*> sources;
  for (const Plane& p : planes) {
    if (static_cast<int>(p.inliers.size()) < params_.min_plane_points && !p.inliers.empty())
      continue;
    if (auto o = observe(p, r.sweep)) {
      if (params_.shapes && cloud != nullptr && o->area <= params_.cuboids.max_face_area)
        o->face_points = facePoints(*cloud, p);
      observations.push_back(*o);
      sources.push_back(&p);
    }
  }
  if (observations.empty())
    return skipped(r, "no planes in the sweep (empty, all NaN, or every plane too small)", guess, stats_);

  // Registration against the local map (the first sweep defines the frame).
  auto start = std::chrono::steady_clock::now();
  MapPose pose{r.sweep, Eigen::Isometry3d::Identity(), Eigen::Matrix<double, 6, 6>::Zero()};
  if (!poses_.empty()) {
    const PlaneRegistrationResult reg =
      guess ? registerPlanes(planes, toPlanes(), params_.registration, guess) : registerWithoutGuess(planes, r.sweep);
    r.register_ms = msSince(start);
    if (!reg.converged)
      return skipped(r, reg.reason, guess, stats_);
    const double share = sweepExplained(planes, reg, params_.registration);
    const double needed = guess ? params_.min_sweep_explained_with_guess : params_.min_sweep_explained;
    if (share < needed) {
      std::ostringstream s;
      s.precision(2);
      s << "the map explains " << 100 * share << " % of the sweep's plane area, " << 100 * needed
        << " % needed: the sweep may show another place";
      return skipped(r, s.str(), guess, stats_);
    }
    pose.pose = reg.pose;
    pose.covariance = reg.covariance;
  }
  poses_.push_back(pose);
  ++stats_.registered;

  // Association: join, merge (a sweep plane bridging map planes), split, or start a new landmark.
  start = std::chrono::steady_clock::now();
  const Association association = associate(observations, pose.pose, planes_, params_);
  std::vector<std::vector<int>> point_ids(observations.size()); // per observation, per inlier: map id
  for (std::size_t k = 0; k < observations.size(); ++k)
    point_ids[k] = fuseObservation(observations[k], association.matches[k], *sources[k], cloud, pose.pose, r);
  refuse();

  // Global consistency whenever the sweep saw planes older sweeps saw.
  if (params_.optimize && r.joined > 0) {
    const Optimization opt = optimizeMap(planes_, poses_, params_);
    if (opt.ran) {
      for (MapPose& p : poses_)
        p.pose = opt.poses.at(p.sweep);
      refuse();
      ++stats_.optimizations;
      r.optimized = true;
    }
  }
  if (params_.shapes && cloud != nullptr)
    addCylinders(*cloud, planes, poses_.back().pose, noise_sigma, r);
  r.update_ms = msSince(start);
  r.converged = true;
  r.pose = poses_.back().pose;
  r.covariance = poses_.back().covariance;
  for (std::size_t k = 0; k < observations.size(); ++k)
    for (std::size_t i = 0; i < sources[k]->inliers.size(); ++i) {
      const auto index = sources[k]->inliers[i];
      if (index >= 0 && static_cast<std::size_t>(index) < points)
        r.labels[static_cast<std::size_t>(index)] = resolve(point_ids[k][i]);
    }
  if (cloud != nullptr && params_.single_view_contradiction > 0)
    removeContradicted(*cloud, r);
  return r;
}

void
PlaneMap::removeContradicted(const pcl::PointCloud<pcl::PointXYZ>& cloud, PlaneMapSweepResult& r)
{
  for (const int id :
       contradictedPlanes(cloud, r.labels, r.sweep, r.pose, planes_, kBandSigmas, params_.single_view_contradiction)) {
    planes_.erase(std::find_if(planes_.begin(), planes_.end(), [id](const MapPlane& m) { return m.id == id; }));
    merged_[id] = -1;
    ++r.removed;
  }
}

void
PlaneMap::refuse()
{
  const PoseTable poses = poseTable(poses_);
  for (MapPlane& m : planes_)
    fusePlane(m, poses, params_.registration.covariance_inflation);
  for (MapCylinder& c : cylinders_)
    fuseCylinder(c, poses);
}

void
PlaneMap::addCylinders(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes,
                       const Eigen::Isometry3d& pose, float noise_sigma, PlaneMapSweepResult& r)
{
  const PoseTable poses = poseTable(poses_);
  CylinderParams params = params_.cylinders; // (the inlier band widened to the sweep's noise, as extract --shapes)
  if (std::isfinite(noise_sigma))
    params.inlier_distance = std::max(params.inlier_distance, 2.5f * noise_sigma);
  r.cylinder_labels.assign(cloud.size(), -1);
  for (const SweepCylinder& found : observeCylinders(cloud, planes, pose, params, r.sweep)) {
    const MapCylinderObservation& o = found.observation;
    ++r.cylinders;
    const MapCylinderObservation in_map = moved(o, pose);
    auto match = std::find_if(cylinders_.begin(), cylinders_.end(),
                              [&](const MapCylinder& c) { return sameCylinder(c, in_map, params_); });
    if (match == cylinders_.end()) {
      cylinders_.emplace_back();
      cylinders_.back().id = next_cylinder_id_++;
      match = std::prev(cylinders_.end());
    } else {
      ++r.cylinders_joined;
    }
    match->observations.push_back(o);
    fuseCylinder(*match, poses);
    for (const int i : found.inliers)
      r.cylinder_labels[static_cast<std::size_t>(i)] = match->id;
  }
}

std::vector<Plane>
PlaneMap::localMap() const
{
  std::set<int> recent;
  for (auto it = poses_.rbegin(); it != poses_.rend() && static_cast<int>(recent.size()) < params_.local_sweeps; ++it)
    recent.insert(it->sweep);
  std::vector<Plane> out;
  for (const MapPlane& m : planes_)
    if (std::any_of(m.sweeps.begin(), m.sweeps.end(), [&](int s) { return recent.count(s) > 0; }))
      out.push_back(toPlane(m));
  return out;
}

void
PlaneMap::classify(const Eigen::Vector3f& up, bool automatic)
{
  std::vector<Plane> planes = toPlanes();
  if (planes.empty())
    return;
  PlaneClassifier classifier;
  classifier.setUp(up);
  classifier.setAutoUp(automatic);
  classifier.setSensorOrigin(poses_.front().pose.translation().cast<float>());
  classifier.classify(planes);
  for (std::size_t k = 0; k < planes.size(); ++k) {
    planes_[k].label = planes[k].label;
    planes_[k].label_confidence = planes[k].label_confidence;
  }
  cuboids_.clear();
  const PlaneClassifier::UpEstimate& estimate = classifier.getInfo().up_estimate;
  if (params_.shapes && (!automatic || (estimate.axis_known && estimate.sign_known))) {
    CuboidParams cuboid_params = params_.cuboids;
    cuboid_params.up = classifier.getInfo().up; // (boxes stand upright: without a sure up there are none)
    std::vector<Cylinder> cylinders;            // (their facets are no box faces)
    for (const MapCylinder& c : cylinders_) {
      Cylinder as_found;
      as_found.axis_point = c.axis_point.cast<float>();
      as_found.axis = c.axis.cast<float>();
      as_found.radius = static_cast<float>(c.radius);
      as_found.extent = c.extent.cast<float>();
      cylinders.push_back(as_found);
    }
    // A face's extent from its points of all sweeps, as a single sweep's composer takes it: the outlines alone keep
    // every strip of a wall or floor any one sweep's plane took in.
    std::vector<Plane> faces = planes;
    CuboidComposer composer;
    composer.setParams(cuboid_params);
    composer.setCylinders(cylinders);
    composer.setInputCloud(facePointCloud(planes_, poseTable(poses_), faces));
    composer.compose(faces, cuboids_);
  }
}

namespace {

/** Whether r is a pose the planes fix in every direction (what they leave open is the guess's, not a fit). */
bool
fixedByThePlanes(const PlaneRegistrationResult& r)
{
  return r.converged && r.unconstrained_translation.empty() && r.unconstrained_rotation.empty();
}

/** Marks chosen as not converged, with the reason, when a pose or runner-up of one of the searches is another place
  * within reach whose score is close to chosen's. */
void
refuseARival(PlaneRegistrationResult& chosen, const std::vector<const PlaneRegistrationResult*>& searches,
             const std::function<bool(const Eigen::Isometry3d&)>& reachable, const PlaneMapParams& params)
{
  // Another pose the robot could have reached that the planes fit about as well (a corridor's doors repeat every
  // few metres) makes the choice a coin toss: refused rather than guessed.
  for (const PlaneRegistrationResult* r : searches) {
    const std::pair<Eigen::Isometry3d, double> poses[] = {{r->pose, fixedByThePlanes(*r) ? r->score : 0.0},
                                                          {r->rival_pose, r->rival_score}};
    for (const auto& [pose, score] : poses) {
      if (!anotherPlace(pose, chosen.pose, params.registration) || score < params.rival_share * chosen.score ||
          !reachable(pose))
        continue;
      std::ostringstream s;
      s.precision(2);
      s << "the planes fit two poses " << (pose.translation() - chosen.pose.translation()).norm()
        << " m apart within the robot's reach about equally well (" << score / chosen.score
        << " of the matched area; planes that repeat, as a corridor's doors) and there is no "
        << "odometry to choose";
      chosen.converged = false;
      chosen.reason = s.str();
      return;
    }
  }
}

} // namespace

PlaneRegistrationResult
PlaneMap::registerWithoutGuess(const std::vector<Plane>& planes, int sweep) const
{
  // Two searches: a free one, and one from the last pose with a window of the largest step a robot makes (a
  // rectangular room seen in a corner fits every corner, and a corridor's doors repeat along it, so the free search
  // may take the wrong one). The larger matched area wins among those within a step of the last pose. What the
  // planes leave open the last pose cannot fill (it is a whole step off): such results are refused. After skipped
  // sweeps the robot may be several steps away: the windowed search spans them all, so that a rival anywhere within
  // reach refuses the pose, but a pose is taken within one step only (a reach of two let the office's turned copy of
  // itself in).
  const std::vector<Plane> target = localMap();
  const Eigen::Isometry3d last = poses_.back().pose;
  const double steps = static_cast<double>(sweep - poses_.back().sweep);
  PlaneRegistrationParams windowed = params_.registration;
  windowed.window_translation = std::max(windowed.window_translation, steps * params_.max_step_translation);
  windowed.window_rotation_deg = std::max(windowed.window_rotation_deg, params_.max_step_rotation_deg);
  windowed.window_height = params_.max_step_height;
  PlaneRegistrationResult near = registerPlanes(planes, target, windowed, last);
  const PlaneRegistrationResult free = registerPlanes(planes, target, params_.registration);
  auto within = [&](const Eigen::Isometry3d& pose, double translation) {
    const Eigen::Vector3d moved = pose.translation() - last.translation();
    const Eigen::Matrix3d turned = last.linear().transpose() * pose.linear();
    return moved.norm() <= translation && std::abs(moved.dot(params_.registration.up)) <= params_.max_step_height &&
           Eigen::AngleAxisd(turned).angle() <= params_.max_step_rotation_deg * M_PI / 180.0;
  };
  auto usable = [&](const PlaneRegistrationResult& r) {
    return fixedByThePlanes(r) && within(r.pose, params_.max_step_translation);
  };
  auto reachable = [&](const Eigen::Isometry3d& pose) { return within(pose, steps * params_.max_step_translation); };
  PlaneRegistrationResult chosen = usable(free) && (!usable(near) || free.score > near.score) ? free : near;
  if (chosen.converged && !usable(chosen)) {
    chosen.converged = false;
    chosen.reason = "the planes leave a direction of the pose open (or it moved more than a step) and there is no "
                    "odometry to fill it";
  }
  if (chosen.converged)
    refuseARival(chosen, {&near, &free}, reachable, params_);
  return chosen;
}

std::optional<Eigen::Isometry3d>
PlaneMap::getPose(int sweep) const
{
  for (const MapPose& p : poses_)
    if (p.sweep == sweep)
      return p.pose;
  return std::nullopt;
}

int
PlaneMap::resolve(int id) const
{
  if (id < 0 || id >= next_id_)
    return -1;
  for (auto it = merged_.find(id); it != merged_.end(); it = merged_.find(id))
    id = it->second;
  return id;
}

std::vector<int>
PlaneMap::labelUnexplained(const std::vector<Eigen::Vector3f>& points, int sweep) const
{
  const std::optional<Eigen::Isometry3d> pose = getPose(sweep);
  if (!pose)
    return std::vector<int>(points.size(), -1);
  const int min_points = 2 * params_.extraction.min_points_per_cell;
  return plane_map::nearestMapPlane(points, *pose, planes_, kBandSigmas, kUnexplainedOutlineMargin, min_points);
}

std::vector<int>
PlaneMap::finalLabels(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& labels, int sweep) const
{
  if (labels.size() != points.size())
    throw std::invalid_argument("roomscan::PlaneMap::finalLabels: labels has " + std::to_string(labels.size()) +
                                " entries for " + std::to_string(points.size()) + " points");
  std::vector<int> out(labels.size()), without;
  std::vector<Eigen::Vector3f> unexplained;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    out[i] = resolve(labels[i]);
    if (out[i] < 0) {
      without.push_back(static_cast<int>(i));
      unexplained.push_back(points[i]);
    }
  }
  const std::vector<int> ids = labelUnexplained(unexplained, sweep);
  for (std::size_t j = 0; j < ids.size(); ++j)
    out[static_cast<std::size_t>(without[j])] = ids[j];
  return out;
}

std::vector<int>
PlaneMap::finalLabels(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& labels, int sweep) const
{
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud)
    points.push_back(p.getVector3fMap());
  return finalLabels(points, labels, sweep);
}

std::vector<Plane>
PlaneMap::toPlanes() const
{
  std::vector<Plane> out;
  for (const MapPlane& m : planes_)
    out.push_back(toPlane(m));
  return out;
}

nlohmann::json
PlaneMap::toJson() const
{
  nlohmann::json planes = nlohmann::json::array(), poses = nlohmann::json::array(), merged = nlohmann::json::array(),
                 skipped_sweeps = nlohmann::json::array();
  for (const MapPlane& m : planes_)
    planes.push_back(planeToJson(m));
  for (const MapPose& p : poses_)
    poses.push_back(poseToJson(p));
  for (const auto& [from, into] : merged_)
    merged.push_back({from, into});
  for (const auto& [sweep, reason] : stats_.skipped)
    skipped_sweeps.push_back({{"sweep", sweep}, {"reason", reason}});
  nlohmann::json cylinders = nlohmann::json::array();
  for (const MapCylinder& c : cylinders_)
    cylinders.push_back(cylinderToJson(c));
  return {{"format", "roomscan plane map"},
          {"version", 1},
          {"frame", "sensor frame of the first registered sweep"},
          {"next_id", next_id_},
          {"planes", planes},
          {"poses", poses},
          {"merged", merged},
          {"skipped", skipped_sweeps},
          {"next_cylinder_id", next_cylinder_id_},
          {"cylinders", cylinders},
          {"cuboids", cuboidsToJson(cuboids_)},
          {"stats",
           {{"planes", planes_.size()},
            {"sweeps", stats_.sweeps},
            {"registered", stats_.registered},
            {"optimizations", stats_.optimizations}}}};
}

PlaneMap
PlaneMap::fromJson(const nlohmann::json& j, const PlaneMapParams& params)
{
  const std::string where = "roomscan::PlaneMap::fromJson";
  if (!j.is_object() || j.value("format", "") != "roomscan plane map")
    throw DataError(where + ": not a roomscan plane map (no \"format\": \"roomscan plane map\")");
  PlaneMap map(params);
  try {
    map.next_id_ = j.at("next_id").get<int>();
    for (const auto& p : j.at("poses"))
      map.poses_.push_back(poseFromJson(p, where));
    for (const auto& p : j.at("planes"))
      map.planes_.push_back(planeFromJson(p, where));
    for (const auto& m : j.at("merged"))
      map.merged_[m.at(0).get<int>()] = m.at(1).get<int>();
    for (const auto& s : j.at("skipped"))
      map.stats_.skipped.emplace_back(s.at("sweep").get<int>(), s.at("reason").get<std::string>());
    // (maps written before cylinders have none; cuboids are composed again by classify())
    map.next_cylinder_id_ = j.value("next_cylinder_id", 0);
    for (const auto& c : j.value("cylinders", nlohmann::json::array()))
      map.cylinders_.push_back(cylinderFromJson(c, where));
    const auto& stats = j.at("stats");
    map.stats_.sweeps = stats.at("sweeps").get<int>();
    map.stats_.registered = stats.at("registered").get<int>();
    map.stats_.optimizations = stats.at("optimizations").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw DataError(where + ": " + e.what());
  }
  std::set<int> sweeps;
  for (const MapPose& p : map.poses_)
    sweeps.insert(p.sweep);
  for (const MapPlane& m : map.planes_)
    for (const MapObservation& o : m.observations)
      if (!sweeps.count(o.sweep) || m.id >= map.next_id_)
        throw DataError(where + ": plane " + std::to_string(m.id) + " has an observation of sweep " +
                        std::to_string(o.sweep) + ", which has no pose, or an id >= next_id");
  for (const MapCylinder& c : map.cylinders_)
    for (const MapCylinderObservation& o : c.observations)
      if (!sweeps.count(o.sweep) || c.id >= map.next_cylinder_id_)
        throw DataError(where + ": cylinder " + std::to_string(c.id) + " has an observation of sweep " +
                        std::to_string(o.sweep) + ", which has no pose, or an id >= next_cylinder_id");
  const PoseTable poses = poseTable(map.poses_);
  for (MapCylinder& c : map.cylinders_)
    fuseCylinder(c, poses);
  return map;
}

void
PlaneMap::save(const std::string& path) const
{
  const std::string text = toJson().dump(1) + "\n";
  writeOutput(path, [&](std::ostream& os) { os << text; });
}

PlaneMap
PlaneMap::load(const std::string& path, const PlaneMapParams& params)
{
  const std::string text = readFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw DataError("'" + path + "': not JSON: " + e.what());
  }
  return fromJson(j, params);
}

} // namespace roomscan
