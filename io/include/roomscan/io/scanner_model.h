// SPDX-License-Identifier: BSD-3-Clause
// The 2D scanners that ride on the tilt unit: beam angles and firing times (TILT_UNIT.md).
#pragma once

#include <optional>
#include <string>

namespace roomscan {

/** \brief A 2D scanner on the tilt unit. Angles follow TILT_UNIT.md: 0 deg = right (-y), 90 = forward. */
struct ScannerModel
{
  std::string name = "lms200";
  double first_angle_deg = 0.0;    ///< angle of beam 0 [deg]
  double fov_deg = 180.0;          ///< field of view [deg]
  double resolution_deg = 0.5;     ///< angular step [deg]
  double max_range = 8.183;        ///< farther returns are "no return" (LMS 8 m mode: code 0x1FF7) [m]
  double min_range = 0.0;          ///< closer returns are "no return" [m]
  double period = 0.01332;         ///< mirror rotation period [s]
  int rotations = 2;               ///< mirror rotations per measurement (LMS200: 1 / resolution; interlaced)
  double range_resolution = 0.001; ///< ranges are quantized to this step [m] (LMS mm mode)

  /** \brief Beams per measurement. */
  int beams() const;
  /** \brief Duration of one measurement [s]. */
  double measurementDuration() const { return rotations * period; }
  /** \brief Angle of beam j [deg]. */
  double beamAngleDeg(int j) const { return first_angle_deg + j * resolution_deg; }
  /** \brief Firing time of beam j after the start of its measurement [s] (TILT_UNIT.md beam timing). */
  double beamTime(int j) const;

  /** \brief SICK LMS200: 180 deg at 0.5 deg (361 beams, 2 mirror rotations), 8.183 m. */
  static ScannerModel lms200();
  /** \brief LMS200 variants: fov 180 or 100 deg, resolution 1 or 0.5 deg (0.25 deg in the 100 deg field only).
    * \throws std::invalid_argument
    */
  static ScannerModel lms200Variant(double fov_deg, double resolution_deg);
  /** \brief The LMS200 variant whose measurement holds n values (361, 181, 201, 101, 401), none otherwise. */
  static std::optional<ScannerModel> lms200ForValueCount(int n);
  /** \brief Hokuyo URG-04LX: 240 deg at 360/1024 deg, 4 m, 100 ms scan. */
  static ScannerModel urg04lx();
  /** \brief SICK S300: 270 deg at 0.5 deg, 30 m, 80 ms scan. */
  static ScannerModel s300();
  /** \brief Preset by name: lms200, urg04lx, s300. \throws std::invalid_argument */
  static ScannerModel preset(const std::string& name);
};

} // namespace roomscan
