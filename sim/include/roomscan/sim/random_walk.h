// SPDX-License-Identifier: BSD-3-Clause
// A seeded random walk of a ground robot through the free space of a scene: the stops of a simulated survey.
#pragma once

#include <roomscan/sim/scene.h>
#include <roomscan/sim/trajectory.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace roomscan {

/** \brief The scene seen from above: the footprint of everything a robot could bump into.
  *
  * Every shape of the scene is an obstacle, projected onto the x-y plane whatever its height: room walls and
  * rectangles (their holes ignored: a door in a wall does not let the robot through), boxes (the convex hull of
  * their corners), cylinders and discs (a circle around the projected axis), mesh triangles. Only horizontal
  * parallelograms of class floor or ceiling are no obstacle.
  */
class FreeSpace
{
public:
  /** \param[in] scene kept by reference: it must outlive this object. */
  explicit FreeSpace(const Scene& scene);

  /** \brief Horizontal distance from (x, y) to the nearest obstacle footprint [m] (0 inside one, infinity when
    * there is none). \param[out] nearest when not null: the name of that obstacle ("desk1", "room/wall+x").
    */
  double clearance(const Eigen::Vector2d& xy, std::string* nearest = nullptr) const;

  /** \brief p lies inside a room (Scene::insideRoom) and at least margin [m] from every obstacle footprint. */
  bool isFree(const Eigen::Vector3d& p, double margin) const;

  /** \brief isFree() at b and at points along a -> b spaced at most spacing [m] apart (a itself is not tested). */
  bool segmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin, double spacing) const;

private:
  /** \brief A convex polygon (counter-clockwise; 1 or 2 points when degenerate) grown by radius. */
  struct Footprint
  {
    std::vector<Eigen::Vector2d> hull;
    double radius = 0.0; ///< [m]
    std::string name;
  };
  const Scene& scene_;
  std::vector<Footprint> obstacles_;
};

/** \brief How randomWalk() moves. */
struct RandomWalkParams
{
  double step_min = 0.4;      ///< shortest drive of a step [m]
  double step_max = 1.0;      ///< longest drive of a step [m]
  double turn_min_deg = 5.0;  ///< smallest turn of a step [deg]
  double turn_max_deg = 35.0; ///< largest turn of a step [deg]
  double margin = 0.5;        ///< least horizontal distance of every stop and drive from walls and furniture [m]
  double spacing = 0.05;      ///< the drive between two stops is tested at points this far apart [m], <= margin
  int tries_per_stop = 100;   ///< proposals from a stop before the walk takes a fallback or goes back
  int max_attempts = 200000;  ///< proposals in all before randomWalk() gives up

  /** \throws std::invalid_argument naming roomscan::RandomWalkParams::<field> */
  void validate() const;
};

/** \brief A random walk of `stops` stops (start included, stamps 0 .. stops-1, poses in the scene frame).
  *
  * A step drives straight ahead and then turns in place, or turns and then drives (each half of the time);
  * drives are uniform in [step_min, step_max], turns uniform in [turn_min_deg, turn_max_deg] with a random sign.
  * A step is kept when its stop and its drive are free (FreeSpace::segmentFree with margin and spacing) and the
  * walk keeps the start's height. Of the free steps the first whose stop has room to circle is taken: from there,
  * driving step_min and turning turn_max_deg one way for ever stays on a circle whose disc is free with the margin
  * to spare (so the walk does not drive into a pocket it cannot turn out of). When none of tries_per_stop proposals
  * has that room (a corridor narrower than the circle), the first free one is taken; when none is free at all, the
  * walk goes back one stop, and twice as far at each further dead end until it is longer than it ever was.
  * Deterministic: one generator seeded by seed, the same walk on any platform.
  * \param[in] start the first stop: an upright pose (isUpright) in the scene frame.
  * \throws std::invalid_argument for bad params, stops < 1 or a start that is not upright; DataError when the
  * start is not free or no walk of that many stops was found in max_attempts proposals.
  */
Trajectory randomWalk(const Scene& scene, const Eigen::Isometry3d& start, int stops, std::uint64_t seed,
                      const RandomWalkParams& params = RandomWalkParams());

} // namespace roomscan
