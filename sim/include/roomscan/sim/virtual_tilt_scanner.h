// SPDX-License-Identifier: BSD-3-Clause
// A virtual tilting 2D laser scanner in a 3D scene, after the seed paper's SimVis3D set-up.
#pragma once

#include <roomscan/io/scanner_model.h>
#include <roomscan/sim/scene.h>
#include <roomscan/plane.h>
#include <roomscan/point_types.h>

#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace roomscan {

/** \brief Ground truth of one planar scene face as seen in a sweep (in the sweep's frame). */
struct GroundTruthPlane
{
  int id = -1;                          ///< scene face id (the value in the labels)
  std::string name;                     ///< scene face name
  PlaneClass label = PlaneClass::other; ///< semantic class
  Eigen::Vector3f normal;               ///< unit, oriented towards the sensor
  float d = 0.0f;                       ///< <normal, x> = d [m]
  std::size_t points = 0;               ///< points of the sweep on this face
  std::size_t cells = 0;                ///< grid cells with >= min points of this face
  bool significant = false;             ///< cells >= the significance threshold
};

/** \brief One simulated sweep (one tilt direction between two turning points). */
struct SimulatedSweep
{
  pcl::PointCloud<PointScan> cloud;    ///< organized: rows = measurements, columns = beams; NaN for no return
  std::vector<int> faces;              ///< scene face id of every point, -1 for no return
  std::vector<std::uint32_t> telegram; ///< per row: running measurement number (telegram index = this mod 256)
  std::vector<double> start_time;      ///< per row: start time of the measurement [s]
  bool partial = false;                ///< true for the lead-in before the first turning point
};

/** \brief Simulates the tilting scanner: continuous tilt motion with turning points, every beam cast at its
  * own firing time, Gaussian range noise, ranges quantized like the device.
  *
  * The tilt unit is modelled as the DSP-driven stepper it is: it moves a whole number of encoder ticks
  * (0.09 deg) per measurement, at constant speed within a measurement, and reverses at the first measurement
  * boundary at or beyond a sweep limit; so the angle at the start of every measurement is exactly what the
  * DSP reports in ANGLE_TAG, and a sweep always consists of whole measurements.
  * The requested speed is rounded to whole ticks per measurement (at least 1).
  *
  * Determinism: the noise of beam j of measurement m is drawn from a stream seeded by (seed, m, j), so the
  * same seed gives the same output whatever the thread count.
  */
class VirtualTiltScanner
{
public:
  struct Params
  {
    ScannerModel scanner = ScannerModel::lms200(); ///< the 2D scanner
    double noise_sigma = 0.01;                     ///< Gaussian range noise sigma [m]
    double tilt_min_deg = -40.0;                   ///< lower sweep limit [deg], within the unit's +-45
    double tilt_max_deg = 40.0;                    ///< upper sweep limit [deg], within the unit's +-45
    double tilt_speed_deg_s = 10.135;              ///< tilt speed [deg/s]; 3 ticks per LMS200 measurement
    double lead_in_deg = 3.0;                      ///< start this far above tilt_min, moving down [deg]
    double mirror_offset = 0.0;                    ///< mirror centre above the tilt axis [m]
    Eigen::Vector3d position = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    ///< tilt axis centre in the scene [m]; NaN = the scene's default
    double yaw_deg = std::numeric_limits<double>::quiet_NaN(); ///< scanner heading [deg]; NaN = scene default
    std::uint64_t seed = 1;                                    ///< noise seed
    int threads = 1;                                           ///< ray-casting threads (0 = all cores)
    double gt_cell_size = 0.2;                                 ///< ground truth: significance grid cell [m]
    int gt_min_points_per_cell = 10;                           ///< ground truth: points for a cell to count
    int gt_min_cells = 10;                                     ///< ground truth: cells for a face to be significant

    /** \throws std::invalid_argument naming the field */
    void validate() const;

    /** \brief Stands the scanner at pose (upright): position, and its heading (headingOf) in degrees. */
    void placeAt(const Eigen::Isometry3d& pose);
    /** \brief The pose the scanner stands at: position, turned yaw_deg about z. For a pose given to placeAt(), the
      * same pose with its heading rounded through degrees, which is where the simulated sweep comes from. */
    Eigen::Isometry3d standingPose() const;
  };

  static constexpr double kTickDeg = 0.09;      ///< encoder tick [deg]
  static constexpr double kUnitLimitDeg = 45.0; ///< mechanical range of the tilt unit [deg]

  /** \throws std::invalid_argument for bad params, DataError when the pose is outside every room. */
  VirtualTiltScanner(const Scene& scene, const Params& params);

  /** \brief Simulates `sweeps` full sweeps (and the partial lead-in first when keep_partial). */
  std::vector<SimulatedSweep> simulate(int sweeps, bool keep_partial = false) const;

  /** \brief Ground truth of a sweep: per point the face id of a significant planar face or -1, and the
    * planes (all planar faces hit, with their significance).
    */
  void groundTruth(const SimulatedSweep& sweep, std::vector<int>& labels, std::vector<GroundTruthPlane>& planes) const;

  // --- timeline (used by the device-stream writer) ------------------------------------------------------
  /** \brief Encoder ticks at the start of measurement m (m = 0 is the first of the run). */
  std::int32_t ticksAtMeasurement(std::int64_t m) const;
  /** \brief Tilt direction during measurement m: +1 increasing, -1 decreasing. */
  int directionOfMeasurement(std::int64_t m) const;
  /** \brief Index of the first measurement after the k-th turning point (k >= 0). */
  std::int64_t turnMeasurement(int k) const;
  /** \brief Ticks moved per measurement. */
  int ticksPerMeasurement() const { return step_; }
  /** \brief Simulates the measurements [first, first + count) as rows of one cloud. */
  SimulatedSweep simulateRange(std::int64_t first, std::int64_t count) const;

  const Params& params() const { return params_; }

  /** \brief Tilt [rad] at time t [s] since the start of the run. */
  double tiltAt(double t) const;

private:
  const Scene& scene_;
  Params params_;
  Eigen::Isometry3d pose_;                   ///< scanner (tilt axis) frame to scene
  int step_ = 3;                             ///< ticks per measurement
  std::int32_t lo_ = 0, hi_ = 0, start_ = 0; ///< sweep limits and start position [ticks]
};

} // namespace roomscan

namespace roomscan {

/** \brief Moves a sweep and its ground-truth planes by T (e.g. into a random orientation for evaluation);
  * the cloud's sensor_origin_/orientation follow, so visibility reasoning keeps working.
  */
void transformSweep(const Eigen::Isometry3f& T, SimulatedSweep& sweep, std::vector<GroundTruthPlane>& planes);

} // namespace roomscan
