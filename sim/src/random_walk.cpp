// SPDX-License-Identifier: BSD-3-Clause
#include "trajectory/seeded_random.h"

#include <roomscan/exceptions.h>
#include <roomscan/sim/random_walk.h>

#include <roomscan/polygon2d.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace roomscan {

namespace {

constexpr double kDeg = M_PI / 180.0;
/** Poses within this of upright count as upright [rad] (the rounding of a quaternion written with 6 decimals). */
constexpr double kUprightTolerance = 1e-6;

/** "desk1/+x" -> "desk1": a box or cylinder is named by its primitive, not by the face that carries its id. */
std::string
primitiveName(const std::string& face)
{
  const auto slash = face.rfind('/');
  return slash == std::string::npos ? face : face.substr(0, slash);
}

[[noreturn]] void
badParam(const std::string& field, double value, const std::string& valid)
{
  std::ostringstream s;
  s << "roomscan::RandomWalkParams::" << field << " = " << value << " is invalid: " << valid;
  throw std::invalid_argument(s.str());
}

/** A stop of the walk: position and heading [rad]. */
struct Stop
{
  Eigen::Vector3d p;
  double yaw;
};

/** One proposed step from `from`: drive then turn, or turn then drive. */
Stop
proposeStep(const Stop& from, const RandomWalkParams& params, trajectory::SeededRandom& random)
{
  const double length = random.uniform(params.step_min, params.step_max);
  const double turn = random.uniform(params.turn_min_deg, params.turn_max_deg) * kDeg * (random.coin() ? 1.0 : -1.0);
  const bool drive_first = random.coin();
  const double drive_yaw = drive_first ? from.yaw : from.yaw + turn;
  Stop to;
  to.p = from.p + length * Eigen::Vector3d(std::cos(drive_yaw), std::sin(drive_yaw), 0.0);
  to.yaw = std::remainder(from.yaw + turn, 2.0 * M_PI);
  return to;
}

/** Whether the walk could circle from stop s for ever: driving step_min and turning turn_max_deg (one way) keeps
  * it on a circle of the given radius, and that circle's disc lies in a room with the margin to spare. A walk whose
  * every stop can circle never ends in a pocket it cannot turn out of.
  */
bool
canCircle(const FreeSpace& space, const Stop& s, double radius, const RandomWalkParams& params)
{
  const double half_turn = params.turn_max_deg * kDeg / 2.0;
  for (const double side : {1.0, -1.0}) {
    // The centre seen from a stop: half a drive ahead, and radius cos(half turn) to the side it turns to.
    const double a = s.yaw + side * (M_PI / 2.0 - half_turn);
    const Eigen::Vector3d centre = s.p + radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    if (space.isFree(centre, radius + params.margin))
      return true;
  }
  return false;
}

std::string
describePoint(const Eigen::Vector3d& p)
{
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

} // namespace

FreeSpace::FreeSpace(const Scene& scene) : scene_(scene)
{
  const auto& faces = scene.faces();
  for (const Shape& s : scene.caster().shapes()) {
    Footprint f;
    const std::string& face = s.face >= 0 && s.face < static_cast<int>(faces.size()) ? faces[s.face].name : "";
    std::vector<Eigen::Vector2d> corners;
    switch (s.type) {
      case Shape::Type::parallelogram: {
        const PlaneClass label = faces[s.face].label;
        const bool horizontal = std::abs(s.e1.cross(s.e2).normalized().z()) > 1.0 - 1e-9;
        if (horizontal && (label == PlaneClass::floor || label == PlaneClass::ceiling))
          continue; // the floor the robot drives on, the ceiling above it
        for (const Eigen::Vector3d& c :
             {s.o, Eigen::Vector3d(s.o + s.e1), Eigen::Vector3d(s.o + s.e1 + s.e2), Eigen::Vector3d(s.o + s.e2)})
          corners.push_back(c.head<2>());
        f.name = face;
        break;
      }
      case Shape::Type::box:
        for (int k = 0; k < 8; ++k) {
          const Eigen::Vector3d c =
            s.o + ((k & 1) ? 1.0 : -1.0) * s.e1 + ((k & 2) ? 1.0 : -1.0) * s.e2 + ((k & 4) ? 1.0 : -1.0) * s.e3;
          corners.push_back(c.head<2>());
        }
        f.name = primitiveName(face);
        break;
      case Shape::Type::cylinder: // seen from above: within r of the projected axis (exact when upright)
        corners = {s.o.head<2>(), Eigen::Vector3d(s.o + s.h * s.e1).head<2>()};
        f.radius = s.r;
        f.name = primitiveName(face);
        break;
      case Shape::Type::disc:
        corners = {s.o.head<2>()};
        f.radius = s.r;
        f.name = primitiveName(face);
        break;
      case Shape::Type::triangle:
        corners = {s.o.head<2>(), Eigen::Vector3d(s.o + s.e1).head<2>(), Eigen::Vector3d(s.o + s.e2).head<2>()};
        f.name = face;
        break;
    }
    f.hull = convexHull2d(corners);
    obstacles_.push_back(std::move(f));
  }
}

double
FreeSpace::clearance(const Eigen::Vector2d& xy, std::string* nearest) const
{
  double best = std::numeric_limits<double>::infinity();
  for (const Footprint& f : obstacles_) {
    const double d = std::max(0.0, convexPolygonDistance(xy, f.hull) - f.radius);
    if (d < best) {
      best = d;
      if (nearest)
        *nearest = f.name;
    }
  }
  return best;
}

bool
FreeSpace::isFree(const Eigen::Vector3d& p, double margin) const
{
  return scene_.insideRoom(p) && clearance(p.head<2>()) >= margin;
}

bool
FreeSpace::segmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin, double spacing) const
{
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  for (int i = n; i >= 1; --i) // the far end first: most refused steps end in an obstacle
    if (!isFree(a + (b - a) * (static_cast<double>(i) / n), margin))
      return false;
  return true;
}

void
RandomWalkParams::validate() const
{
  if (!(step_min > 0.0 && std::isfinite(step_min)))
    badParam("step_min", step_min, "must be > 0 m");
  if (!(step_max >= step_min && std::isfinite(step_max)))
    badParam("step_max", step_max, "must be >= step_min");
  if (!(turn_min_deg >= 0.0 && turn_min_deg <= 180.0))
    badParam("turn_min_deg", turn_min_deg, "must lie in [0, 180] deg");
  if (!(turn_max_deg >= turn_min_deg && turn_max_deg <= 180.0))
    badParam("turn_max_deg", turn_max_deg, "must lie in [turn_min_deg, 180] deg");
  if (!(margin >= 0.0 && std::isfinite(margin)))
    badParam("margin", margin, "must be >= 0 m");
  if (!(spacing > 0.0 && (spacing <= margin || spacing <= 0.05)))
    badParam("spacing", spacing, "must be > 0 m and at most the margin (or 0.05 m)");
  if (tries_per_stop < 1)
    badParam("tries_per_stop", tries_per_stop, "must be >= 1");
  if (max_attempts < 1)
    badParam("max_attempts", max_attempts, "must be >= 1");
}

Trajectory
randomWalk(const Scene& scene, const Eigen::Isometry3d& start, int stops, std::uint64_t seed,
           const RandomWalkParams& params)
{
  params.validate();
  if (stops < 1)
    throw std::invalid_argument("roomscan::randomWalk: stops = " + std::to_string(stops) + " must be >= 1");
  if (!isUpright(start, kUprightTolerance))
    throw std::invalid_argument("roomscan::randomWalk: the start pose is not upright (turned about z only)");
  const FreeSpace space(scene);
  const Stop first{start.translation(), headingOf(start)};
  if (!scene.insideRoom(first.p))
    throw DataError("roomscan::randomWalk: scene '" + scene.name() + "': the start " + describePoint(first.p) +
                    " is outside every room");
  std::string nearest;
  if (const double c = space.clearance(first.p.head<2>(), &nearest); c < params.margin) {
    std::ostringstream s;
    s << "roomscan::randomWalk: scene '" << scene.name() << "': the start " << describePoint(first.p) << " is " << c
      << " m from '" << nearest << "', closer than the margin " << params.margin << " m";
    throw DataError(s.str());
  }
  trajectory::SeededRandom random(seed, 0x3A1C);
  // The circle the walk drives around when it turns the most after the shortest drives, step after step.
  const double radius = params.step_min / (2.0 * std::sin(params.turn_max_deg * kDeg / 2.0));
  std::vector<Stop> walk{first};
  std::size_t longest = 1, back = 1; // stops to go back at the next dead end
  int tried = 0, attempts = 0;       // proposals from the last stop, all proposals
  bool have_fallback = false;
  Stop fallback{};
  auto accept = [&](const Stop& stop) {
    walk.push_back(stop);
    tried = 0;
    have_fallback = false;
    if (walk.size() > longest)
      longest = walk.size(), back = 1;
  };
  while (static_cast<int>(walk.size()) < stops) {
    if (attempts++ == params.max_attempts) {
      std::ostringstream s;
      s << "roomscan::randomWalk: scene '" << scene.name() << "': no walk of " << stops << " stops fits "
        << "(margin " << params.margin << " m from walls and furniture, steps " << params.step_min << "-"
        << params.step_max << " m, turns " << params.turn_min_deg << "-" << params.turn_max_deg << " deg); the "
        << "longest had " << longest << " stops after " << params.max_attempts << " proposals: ask for fewer stops or "
        << "a smaller margin";
      throw DataError(s.str());
    }
    const Stop next = proposeStep(walk.back(), params, random);
    ++tried;
    const bool free = space.segmentFree(walk.back().p, next.p, params.margin, params.spacing);
    if (free && canCircle(space, next, radius, params)) {
      accept(next);
      continue;
    }
    if (free && !have_fallback)
      fallback = next, have_fallback = true;
    if (tried < params.tries_per_stop)
      continue;
    if (have_fallback) {
      accept(fallback); // no stop with room to circle in reach (a narrow corridor): a free one will do
      continue;
    }
    // A dead end is mostly decided some stops earlier (a drive into a pocket too narrow to turn in): go back one
    // stop, and twice as far at each further dead end before the walk gets longer than it was.
    walk.resize(walk.size() - std::min(back, walk.size() - 1));
    back = std::min(2 * back, static_cast<std::size_t>(stops));
    tried = 0;
  }
  Trajectory out(walk.size());
  for (std::size_t k = 0; k < walk.size(); ++k) {
    out[k].stamp = static_cast<double>(k);
    out[k].pose = Eigen::Translation3d(walk[k].p) * Eigen::AngleAxisd(walk[k].yaw, Eigen::Vector3d::UnitZ());
  }
  out[0].pose = start; // exactly, not through its heading
  return out;
}

} // namespace roomscan
