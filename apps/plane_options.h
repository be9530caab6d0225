// SPDX-License-Identifier: BSD-3-Clause
// Grid plane extraction for the tool: its command-line options and the planes JSON of `extract --planes`.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/grid_plane_core.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace roomscan::apps {

/** \brief GridPlaneParams as the command line holds them: enums as text, switches negated. */
struct PlaneOptions
{
  GridPlaneParams params;
  std::string outline = "bbox"; ///< bbox, cells or hull
  std::string score = "msac";   ///< msac or distance_sum
  bool no_refine = false;
  bool no_visibility = false;
  bool no_narrow_fit = false;

  /** \brief params with outline, score and the switches applied, validated. \throws std::invalid_argument */
  GridPlaneParams resolved() const;
};

/** \brief --cell-size, --min-points, --iterations, --inlier-distance, --merge-angle, --merge-distance,
  * --min-cells, --score, --adaptive-noise, --confidence, --seed, --threads, --outline, --no-refine,
  * --no-visibility-merge (defaults from GridPlaneParams).
  */
void addPlaneOptions(CLI::App& app, PlaneOptions& options);

/** \brief The planes document of `roomscan extract --planes`: input, points, parameters, timing_ms, stats and
  * planes (callers add the classification).
  * \param[in] input name of the cloud the planes are from
  * \param[in] points number of points of that cloud (NaN included)
  */
nlohmann::json planesDocument(const std::string& input, std::size_t points, const GridPlaneParams& params,
                              const GridPlaneTiming& timing, const GridPlaneStats& stats,
                              const std::vector<Plane>& planes);

} // namespace roomscan::apps
