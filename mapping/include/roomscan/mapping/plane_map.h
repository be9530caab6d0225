// SPDX-License-Identifier: BSD-3-Clause
// PlaneMap: sweeps registered on their planes and fused into one map of plane landmarks, poses and planes
// optimized together when a sweep sees planes older sweeps saw.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/registration/plane_registration.h>
#include <roomscan/segmentation/cuboid_composer.h>
#include <roomscan/segmentation/cylinder_core.h>
#include <roomscan/segmentation/grid_plane_core.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <nlohmann/json_fwd.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace roomscan {

/** \brief Parameters of PlaneMap. Defaults suit the tilting LMS200 in rooms at 1-3 cm range noise. */
struct PlaneMapParams
{
  /** \brief Plane extraction of every sweep; hull outlines by default (they keep coplanar desks apart). */
  GridPlaneParams extraction = defaultExtraction();
  /** \brief Registration of a sweep against the map planes (see local_sweeps). */
  PlaneRegistrationParams registration = defaultRegistration();
  /** \brief Without a guess the registration target is the map planes seen by this many last registered sweeps
    * (the whole map fits a sweep of a rectangular room in more ways than its last view does); with a guess, the
    * search window keeps to the right one and the target is the whole map. >= 1 */
  int local_sweeps = 1;
  /** \brief A registered sweep must have this share of its plane area (planes taking part in the registration)
    * matched to map planes, in (0, 1]; the map side needs no share (it holds more than one sweep sees). */
  double min_sweep_explained = 0.7;
  /** \brief ... with a guess: the search stays near it, and a robot that turned sees surfaces the map does not know
    * yet (as PlaneRegistrationParams::min_explained_with_guess), in (0, 1]. */
  double min_sweep_explained_with_guess = 0.5;
  /** \brief Sweep planes with fewer inliers are not mapped (their points get -1): the slivers the extractor finds
    * at door and window edges mix faces, and one sweep's sliver is no landmark. >= 0 [points] */
  int min_plane_points = 200;
  /** \brief A map plane that only one sweep observed is removed when a later sweep puts this share of its point count
    * or more on other planes within 3 standard deviations of it and over its outline: a plane across the edge of a
    * door or a window mixes two surfaces from one viewpoint, and the next view sees the two surfaces there. >= 0
    * (0 = never). On the map bench's seed-6 walks it took out 1-2 such slivers per map and no true face. */
  double single_view_contradiction = 0.25;
  /** \brief A sweep plane joins a map plane when their normals (same orientation) are within this angle [deg] ... */
  double association_angle_deg = 3.0;
  /** \brief ... the sweep plane's centroid lies within this distance of the map plane, plus association_sigmas
    * standard deviations of the map plane's offset there [m] ... */
  double association_offset = 0.05;
  double association_sigmas = 3.0; ///< see association_offset [sigma], >= 0
  /** \brief ... and the convex hulls of their outlines overlap or are at most this far apart [m]. */
  double max_outline_gap = 0.2;
  /** \brief Without a guess, a free search and one within this of the last registered pose [m] run, and the result
    * matching more area within this step of the last pose wins (a rectangular room seen in a corner fits every
    * corner), > 0. It is refused when another pose within reach (this step per sweep since the last registered one)
    * fits rival_share of its area or more (a corridor's doors repeat along it) ... */
  double max_step_translation = 1.0;
  double max_step_rotation_deg = 60.0; ///< ... and within this rotation [deg], in (0, 180] ...
  /** \brief ... and within this height along `registration.up` [m], > 0: a robot on a floor keeps its height,
    * while a floor matched to a desk top or a stage moves a pose straight up by a fraction of a metre. Raise it
    * for a ramp, stairs or a hand-held scanner. */
  double max_step_height = 0.1;
  /** \brief ... see max_step_translation, in (0, 1]. At 0.9 a correct sweep of an office walk was refused; the
    * corridor's repeating doors score 0.96-0.97. */
  double rival_share = 0.95;
  bool optimize = true;         ///< optimize poses and planes together when a sweep re-observes older planes
  int optimize_iterations = 30; ///< Levenberg-Marquardt iterations of one optimization, >= 1
  /** \brief sigma of the prior that keeps each pose near its start in every optimization, for the directions no
    * plane fixes [m] and [rad], > 0. A plane's inliers outweigh it by orders of magnitude in the directions they
    * fix; at 1 m it let the planes' rounding move a free direction by 0.25 m in one optimization. */
  double pose_prior_sigma = 0.01;
  /** \brief Cylinders and cuboids too (the seed paper's next primitives): cylinders of each sweep
    * (CylinderSegmentation, `cylinders.up` in the map frame, zero = unknown) fused into cylinder landmarks, and
    * classify() composes cuboids of the map planes (CuboidComposer with `cuboids`, up as classify()'s). */
  bool shapes = false;
  CylinderParams cylinders;
  CuboidParams cuboids;
  /** \brief A sweep's cylinder joins a map cylinder when their axes are within this angle [deg] ... */
  double cylinder_join_angle_deg = 10.0;
  /** \brief ... their axis lines pass within this of each other at the sweep cylinder's middle, their radii
    * differ by less than this, and their extents along the axis overlap or touch [m]. */
  double cylinder_join_distance = 0.1;

  /** \brief The extraction defaults with OutlineType::hull. */
  static GridPlaneParams defaultExtraction();
  /** \brief The registration defaults, but min_explained (and _with_guess) = 0.01: the local map holds planes a sweep may not see;
    * min_sweep_explained checks the sweep's side instead. */
  static PlaneRegistrationParams defaultRegistration();
  /** \throws std::invalid_argument naming roomscan::PlaneMapParams::<field>, its value and what would be valid */
  void validate() const;
};

/** \brief Edge of the voxels MapObservation::face_points keep one inlier of [m]: fine against the 5 cm gaps the
  * cuboid composer looks for (CuboidParams::detached_gap). */
constexpr double kFacePointVoxel = 0.02;

/** \brief One sweep plane as the map keeps it: its inliers' moments and outline in the sweep's sensor frame, so that
  * the map plane can be fused again whenever the sweep's pose changes. */
struct MapObservation
{
  int sweep = -1;                                     ///< index of the sweep (addSweep() call, from 0)
  int plane = -1;                                     ///< Plane::id in that sweep's extraction
  double points = 0.0;                                ///< inliers
  double sigma = 0.0;                                 ///< rms point-to-plane residual, floored at 2 mm [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, towards the sensor (sensor frame)
  double d = 0.0;                                     ///< <normal, x> = d [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(); ///< of the inliers (sensor frame) [m]
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  ///< covariance of the inliers (sensor frame) [m^2]
  std::vector<Eigen::Vector3d> outline;               ///< convex hull of the outline (sensor frame) [m]
  double area = 0.0;                                  ///< Plane::area() [m^2]
  /** \brief With PlaneMapParams::shapes, for planes of at most cuboids.max_face_area (the possible box faces): the
    * inliers, the first of each kFacePointVoxel voxel, rounded to whole millimetres (sensor frame), from which
    * classify() takes a cuboid's extents as a single sweep's composer does; empty otherwise. [m] */
  std::vector<Eigen::Vector3d> face_points;
};

/** \brief A plane landmark of the map (map frame = the first sweep's sensor frame). */
struct MapPlane
{
  int id = -1;                                       ///< stable id; a merged plane keeps the smaller one
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); ///< unit, towards the sensors that saw it
  double d = 0.0;                                    ///< <normal, x> = d [m]
  /** \brief Covariance of (a, b, d) where the normal is perturbed as normal + a u + b v [rad, rad, m]. */
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();    ///< information-weighted mean of the inliers [m]
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();          ///< in-plane major axis
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();          ///< normal x u
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero(); ///< of the fused inliers' covariance, ascending [m^2]
  double points = 0.0;                                   ///< inliers of all observations
  double area = 0.0;                                     ///< of the outline [m^2]
  std::vector<Eigen::Vector3d> outline;                  ///< convex hull of all outlines, on the plane [m]
  std::vector<int> sweeps;                               ///< sweeps that saw it, ascending
  PlaneClass label = PlaneClass::unknown;                ///< set by PlaneMap::classify()
  float label_confidence = 0.0f;                         ///< in [0, 1]
  std::vector<MapObservation> observations;              ///< in the order they were added
};

/** \brief One sweep's cylinder as the map keeps it (sensor frame), so that the map cylinder can be fused again when
  * the sweep's pose changes. */
struct MapCylinderObservation
{
  int sweep = -1;                                       ///< index of the sweep
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero(); ///< Cylinder::axis_point [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();      ///< unit
  double radius = 0.0;                                  ///< [m]
  Eigen::Vector2d extent = Eigen::Vector2d::Zero();     ///< along axis from axis_point [m]
  int points = 0;                                       ///< inliers
  double rms = 0.0;                                     ///< [m]
};

/** \brief A cylinder landmark of the map (map frame): the inlier-weighted fusion of its observations. */
struct MapCylinder
{
  int id = -1;                                          ///< stable id (counted apart from the planes')
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero(); ///< on the axis, at extent 0 [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();      ///< unit, oriented as the first observation's
  double radius = 0.0;                                  ///< [m]
  Eigen::Vector2d extent = Eigen::Vector2d::Zero();     ///< the union of the observations' along axis [m]
  int points = 0;                                       ///< inliers of all observations
  std::vector<int> sweeps;                              ///< sweeps that saw it, ascending
  std::vector<MapCylinderObservation> observations;     ///< in the order they were added
};

/** \brief The pose of a registered sweep. */
struct MapPose
{
  int sweep = -1;                                         ///< index of the sweep (addSweep() call, from 0)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); ///< maps the sweep's points into the map frame
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero(); ///< of the registration (see
                                                                                ///< PlaneRegistrationResult)
};

/** \brief What addSweep() did with one sweep. */
struct PlaneMapSweepResult
{
  int sweep = -1;         ///< index of the sweep
  bool converged = false; ///< registered and fused; false: skipped, the map is unchanged
  std::string reason;     ///< why it was skipped ("" when converged)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); ///< in the map frame (after optimization); the guess
                                                          ///< (identity without one) when skipped
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero(); ///< of the registration
  /** \brief per point of the cloud: map plane id at the time of the call, -1 none (finalLabels() gives them as the
    * map has them later, as `roomscan map` writes them) */
  std::vector<int> labels;
  /** \brief With PlaneMapParams::shapes, per point of the cloud: the id of the map cylinder it lies on, -1 none
    * (empty without shapes; cylinder ids are stable) */
  std::vector<int> cylinder_labels;
  int planes = 0;    ///< planes extracted from the sweep
  int joined = 0;    ///< of them, joined to map planes
  int created = 0;   ///< of them, new map planes
  int merged = 0;    ///< map planes merged into others because a sweep plane bridged them
  int removed = 0;   ///< single-view map planes this sweep saw other surfaces through (single_view_contradiction)
  int cylinders = 0; ///< cylinders found in the sweep (PlaneMapParams::shapes)
  int cylinders_joined = 0; ///< of them, joined to map cylinders
  bool optimized = false;   ///< poses and planes were optimized after this sweep
  double extract_ms = 0.0;  ///< plane extraction [ms]
  double register_ms = 0.0; ///< registration against the map [ms]
  double update_ms = 0.0;   ///< association, fusion and optimization [ms]
};

/** \brief Counters of a map's history. */
struct PlaneMapStats
{
  int sweeps = 0;                                   ///< addSweep() calls
  int registered = 0;                               ///< sweeps in the map
  int optimizations = 0;                            ///< global optimizations run
  std::vector<std::pair<int, std::string>> skipped; ///< (sweep, reason)
};

/** \brief A map of plane landmarks built sweep after sweep.
  *
  * addSweep() extracts the sweep's planes (GridPlaneSegmentation, oriented towards the cloud's sensor_origin_),
  * registers them with registerPlanes() against the map planes (fused, in the map frame): with a guess (the previous
  * pose composed with the odometry step) against all of them, without one against those the last
  * PlaneMapParams::local_sweeps sweeps saw, searched freely and within a step of the last pose; then it associates
  * every sweep plane with the map planes it is coplanar with and whose outline it overlaps or touches (joining
  * several merges them: a wall seen in pieces becomes one), and fuses: each map plane is the information-weighted
  * fit to the moments of all its observations (1 / sigma^2 per point), its outline the convex hull of theirs.
  * When a sweep re-observes a plane an older sweep saw, poses and planes are optimized together (Ceres; planes as
  * infinite-plane landmarks after Kaess, ICRA 2015, normals on the sphere; the cost of an observation is the exact
  * point-to-plane sum of its inliers, from their moments); the first pose stays fixed. Last, a map plane that one
  * earlier sweep alone observed is removed when this sweep puts enough points of other planes where it lies
  * (PlaneMapParams::single_view_contradiction): a sliver across an edge, seen from one viewpoint, is no landmark.
  *
  * The first sweep defines the map frame. A sweep that cannot be registered is skipped and reported; the map is
  * unchanged. Deterministic: extraction's result does not depend on its threads, Ceres runs on one thread.
  * With PlaneMapParams::shapes each registered sweep's cylinders become cylinder landmarks (getCylinders(), fused
  * like the planes from observations kept in the sweeps' frames), and classify() composes cuboids of the map planes
  * (getCuboids()).
  * Limits of this first version: outlines are convex (a wall's hull covers its door), classification runs on demand
  * (classify()) on the fused planes.
  *
  * Threading: one object must not be used from two threads at once.
  */
class PlaneMap
{
public:
  PlaneMap() = default;
  /** \throws std::invalid_argument (PlaneMapParams::validate) */
  explicit PlaneMap(const PlaneMapParams& params) { setParams(params); }

  /** \throws std::invalid_argument (PlaneMapParams::validate) */
  void setParams(const PlaneMapParams& params);
  const PlaneMapParams& getParams() const { return params_; }

  /** \brief Registers, associates and fuses one sweep (see the class).
    * \param[in] cloud the sweep in its sensor frame (NaN points allowed, organized or not)
    * \param[in] guess its pose in the map frame, or none (every hypothesis is searched)
    */
  PlaneMapSweepResult addSweep(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                               const std::optional<Eigen::Isometry3d>& guess = {});

  /** \brief As addSweep() with the planes already extracted (oriented towards the sensor); labels are sized
    * `points`, from the planes' inliers. */
  PlaneMapSweepResult addPlanes(const std::vector<Plane>& planes, std::size_t points,
                                const std::optional<Eigen::Isometry3d>& guess = {});

  /** \brief Classifies the map planes (PlaneClassifier on all of them at once, in the map frame, the first sensor
    * position as the sensor origin). \param[in] up the up direction in the map frame \param[in] automatic estimate
    * up from the planes instead (PlaneClassifier::setAutoUp) */
  void classify(const Eigen::Vector3f& up = Eigen::Vector3f::UnitZ(), bool automatic = false);

  const std::vector<MapPlane>& getPlanes() const { return planes_; }
  /** \brief The cylinder landmarks (PlaneMapParams::shapes), ascending id. */
  const std::vector<MapCylinder>& getCylinders() const { return cylinders_; }
  /** \brief The cuboids of the map planes as the last classify() composed them (PlaneMapParams::shapes). */
  const std::vector<Cuboid>& getCuboids() const { return cuboids_; }
  const std::vector<MapPose>& getPoses() const { return poses_; }
  const PlaneMapStats& getStats() const { return stats_; }
  /** \brief The pose of sweep `sweep`, none when it was skipped or never added. */
  std::optional<Eigen::Isometry3d> getPose(int sweep) const;
  /** \brief The id a plane id given out earlier has now (planes merge); -1 for -1, unknown and removed ids (see
    * PlaneMapParams::single_view_contradiction). */
  int resolve(int id) const;
  /** \brief Map planes, as the map is now, for points that addSweep() left without one (label -1): a door jamb or a
    * cupboard's side that only later sweeps saw well enough to map, or the edge of a surface whose cells the sweep's
    * extraction left out. A point goes to the nearest map plane within 3 standard deviations of that plane's points
    * and 5 cm of its outline; -1 when none, or when that plane would take fewer than two grid cells' worth of them
    * (2 x min_points_per_cell of the extraction).
    * \param[in] points in the sensor frame of registered sweep `sweep` \return one id per point; all -1 when the
    * sweep is not registered */
  std::vector<int> labelUnexplained(const std::vector<Eigen::Vector3f>& points, int sweep) const;
  /** \brief The labels addSweep() gave points of registered sweep `sweep` as the map has them now: resolved, and
    * those then without a plane (none at the time, or a landmark since removed) from labelUnexplained(). This is what
    * `roomscan map` writes. \param[in] points in the sweep's sensor frame \param[in] labels addSweep()'s, one per
    * point \return one id per point \throws std::invalid_argument when labels and points differ in number */
  std::vector<int> finalLabels(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& labels,
                               int sweep) const;
  /** \brief finalLabels() of the sweep as addSweep() took it. */
  std::vector<int> finalLabels(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& labels,
                               int sweep) const;
  /** \brief The map planes as roomscan::Plane in the map frame (id = map id, inliers sized to the point count). */
  std::vector<Plane> toPlanes() const;

  /** \brief The whole map as JSON: planes (with observations), poses, merges, stats. */
  nlohmann::json toJson() const;
  /** \brief A map from toJson()'s form (parameters are not stored: they stay the defaults or given ones).
    * \throws DataError naming what is missing or wrong */
  static PlaneMap fromJson(const nlohmann::json& j, const PlaneMapParams& params = PlaneMapParams());
  /** \brief Writes toJson() to path (no partial file on failure). \throws IOError */
  void save(const std::string& path) const;
  /** \throws IOError (unreadable), DataError (not a map) */
  static PlaneMap load(const std::string& path, const PlaneMapParams& params = PlaneMapParams());

private:
  /** \brief The map planes the last local_sweeps registered sweeps saw, as registration targets. */
  std::vector<Plane> localMap() const;
  /** \brief addSweep() and addPlanes(); with the cloud a sweep plane spanning map planes seen apart is split. */
  PlaneMapSweepResult add(const std::vector<Plane>& planes, std::size_t points,
                          const std::optional<Eigen::Isometry3d>& guess, const pcl::PointCloud<pcl::PointXYZ>* cloud,
                          float noise_sigma);
  /** \brief Joins the observation to its matches (merging those no sweep saw apart, splitting it among those seen
    * apart) or starts a new plane. \return per inlier of source its map id */
  std::vector<int> fuseObservation(const MapObservation& observation, const std::vector<int>& matches,
                                   const Plane& source, const pcl::PointCloud<pcl::PointXYZ>* cloud,
                                   const Eigen::Isometry3d& pose, PlaneMapSweepResult& r);
  /** \brief Registration of a sweep against the local map without odometry (see max_step_translation). */
  PlaneRegistrationResult registerWithoutGuess(const std::vector<Plane>& planes, int sweep) const;
  /** \brief Removes the map planes that the sweep of r contradicts (PlaneMapParams::single_view_contradiction). */
  void removeContradicted(const pcl::PointCloud<pcl::PointXYZ>& cloud, PlaneMapSweepResult& r);
  /** \brief Refits every map plane and cylinder from its observations and the current poses. */
  void refuse();
  /** \brief The sweep's cylinders joined to the map's or started as new ones (PlaneMapParams::shapes); the inlier
    * distance is widened to 2.5 noise_sigma (the extraction's measured noise, NaN: unknown) as `extract --shapes`. */
  void addCylinders(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<Plane>& planes,
                    const Eigen::Isometry3d& pose, float noise_sigma, PlaneMapSweepResult& r);

  PlaneMapParams params_;
  std::vector<MapPlane> planes_; ///< ascending id
  std::vector<MapPose> poses_;   ///< ascending sweep
  std::map<int, int> merged_;    ///< merged id -> the id it went into; -1 for a removed plane
  int next_id_ = 0;
  std::vector<MapCylinder> cylinders_; ///< ascending id
  std::vector<Cuboid> cuboids_;        ///< of the last classify()
  int next_cylinder_id_ = 0;
  PlaneMapStats stats_;
};

} // namespace roomscan
