// SPDX-License-Identifier: BSD-3-Clause
// ScannerModel: beam geometry and firing times of the 2D scanners on the tilt unit, and their presets.
#include <roomscan/io/scanner_model.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace roomscan {

int
ScannerModel::beams() const
{
  return static_cast<int>(std::lround(fov_deg / resolution_deg)) + 1;
}

double
ScannerModel::beamTime(int j) const
{
  const double a = beamAngleDeg(j);
  if (rotations <= 1) // sequential: the beams fire in order as the mirror turns
    return (a - first_angle_deg) / 360.0 * period;
  // Interlaced (LMS2xx): rotation k measures the angles whose offset from the 1-deg grid is k / rotations.
  const int k = j % rotations;
  return k * period + a / 360.0 * period;
}

ScannerModel
ScannerModel::lms200()
{
  return ScannerModel{};
}

ScannerModel
ScannerModel::lms200Variant(double fov_deg, double resolution_deg)
{
  if (fov_deg != 180.0 && fov_deg != 100.0)
    throw std::invalid_argument("roomscan::ScannerModel::lms200Variant: fov " + std::to_string(fov_deg) +
                                " deg is not an LMS200 variant (valid: 100, 180)");
  if (resolution_deg != 1.0 && resolution_deg != 0.5 && !(resolution_deg == 0.25 && fov_deg == 100.0))
    throw std::invalid_argument("roomscan::ScannerModel::lms200Variant: resolution " + std::to_string(resolution_deg) +
                                " deg is not supported (valid: 1, 0.5; 0.25 in the 100 deg field)");
  ScannerModel m;
  m.name = "lms200";
  m.fov_deg = fov_deg;
  m.first_angle_deg = (180.0 - fov_deg) / 2;
  m.resolution_deg = resolution_deg;
  m.rotations = static_cast<int>(std::lround(1.0 / resolution_deg));
  return m;
}

std::optional<ScannerModel>
ScannerModel::lms200ForValueCount(int n)
{
  const std::pair<double, double> variants[] = {{180, 0.5}, {180, 1.0}, {100, 0.5}, {100, 1.0}, {100, 0.25}};
  for (const auto& [fov, resolution] : variants) {
    const ScannerModel m = lms200Variant(fov, resolution);
    if (m.beams() == n)
      return m;
  }
  return std::nullopt;
}

ScannerModel
ScannerModel::urg04lx()
{
  ScannerModel m;
  m.name = "urg04lx";
  m.resolution_deg = 360.0 / 1024.0;
  m.fov_deg = 682 * m.resolution_deg; // 683 steps, ~240 deg
  m.first_angle_deg = 90.0 - m.fov_deg / 2;
  m.max_range = 4.0;
  m.min_range = 0.02;
  m.period = 0.1;
  m.rotations = 1;
  return m;
}

ScannerModel
ScannerModel::s300()
{
  ScannerModel m;
  m.name = "s300";
  m.first_angle_deg = -45.0;
  m.fov_deg = 270.0;
  m.resolution_deg = 0.5;
  m.max_range = 30.0;
  m.min_range = 0.1;
  m.period = 0.08;
  m.rotations = 1;
  return m;
}

ScannerModel
ScannerModel::preset(const std::string& name)
{
  if (name == "lms200")
    return lms200();
  if (name == "urg04lx")
    return urg04lx();
  if (name == "s300")
    return s300();
  throw std::invalid_argument("roomscan::ScannerModel::preset: unknown scanner '" + name +
                              "' (valid: lms200, urg04lx, s300)");
}

} // namespace roomscan
