// SPDX-License-Identifier: BSD-3-Clause
// GridPlaneParams: validation and the names of its enums.
#include <roomscan/segmentation/grid_plane_core.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace roomscan {

namespace {

[[noreturn]] void
invalid(const char* field, double value, const char* valid)
{
  std::ostringstream s;
  s << "roomscan::GridPlaneSegmentation::Params::" << field << " = " << value << " is invalid: " << valid;
  throw std::invalid_argument(s.str());
}

} // namespace

void
GridPlaneParams::validate() const
{
  if (!(cell_size > 0) || !std::isfinite(cell_size))
    invalid("cell_size", cell_size, "must be > 0 m");
  if (min_points_per_cell < 3)
    invalid("min_points_per_cell", min_points_per_cell, "must be >= 3");
  if (ransac_iterations < 1)
    invalid("ransac_iterations", ransac_iterations, "must be >= 1");
  if (!(inlier_distance > 0) || !std::isfinite(inlier_distance))
    invalid("inlier_distance", inlier_distance, "must be > 0 m");
  if (!(merge_angle_deg > 0 && merge_angle_deg < 90))
    invalid("merge_angle_deg", merge_angle_deg, "must lie in (0, 90) deg");
  if (!(merge_distance > 0) || !std::isfinite(merge_distance))
    invalid("merge_distance", merge_distance, "must be > 0 m");
  if (min_cells < 1)
    invalid("min_cells", min_cells, "must be >= 1");
  if (!(ransac_confidence >= 0 && ransac_confidence < 1))
    invalid("ransac_confidence", ransac_confidence, "must lie in [0, 1)");
  if (!(max_merge_gap >= 0) || !std::isfinite(max_merge_gap))
    invalid("max_merge_gap", max_merge_gap, "must be >= 0 m");
  if (!(recess_depth >= 0) || !std::isfinite(recess_depth))
    invalid("recess_depth", recess_depth, "must be >= 0 m");
  if (!(see_through_ratio > 0 && see_through_ratio <= 1))
    invalid("see_through_ratio", see_through_ratio, "must lie in (0, 1]");
  if (!(adaptive_noise_factor >= 0) || !std::isfinite(adaptive_noise_factor))
    invalid("adaptive_noise_factor", adaptive_noise_factor, "must be >= 0 (0 = off)");
  if (!(fit_noise_factor >= 0) || !std::isfinite(fit_noise_factor))
    invalid("fit_noise_factor", fit_noise_factor, "must be >= 0 (0 = off)");
  if (!(min_plane_gain >= 0) || !std::isfinite(min_plane_gain))
    invalid("min_plane_gain", min_plane_gain, "must be >= 0 (0 = off)");
  if (!(ray_noise_factor >= 0) || !std::isfinite(ray_noise_factor))
    invalid("ray_noise_factor", ray_noise_factor, "must be >= 0 (0 = off)");
  if (!(ray_noise_floor >= 0) || !std::isfinite(ray_noise_floor))
    invalid("ray_noise_floor", ray_noise_floor, "must be >= 0 m");
  if (refine_passes < 1 || refine_passes > 8)
    invalid("refine_passes", refine_passes, "must lie in [1, 8]");
  if (threads < 0)
    invalid("threads", threads, "must be >= 0 (0 = all cores)");
}

std::string
toString(RansacScore s)
{
  return s == RansacScore::msac ? "msac" : "distance_sum";
}

std::string
toString(OutlineType o)
{
  return o == OutlineType::bbox ? "bbox" : o == OutlineType::cells ? "cells" : "hull";
}

OutlineType
outlineTypeFromString(const std::string& s)
{
  if (s == "bbox")
    return OutlineType::bbox;
  if (s == "cells")
    return OutlineType::cells;
  if (s == "hull")
    return OutlineType::hull;
  throw std::invalid_argument("outline '" + s + "' is unknown (valid: bbox, cells, hull)");
}

} // namespace roomscan
