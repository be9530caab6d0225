// SPDX-License-Identifier: BSD-3-Clause
// Grid plane extraction for the tool: its command-line options and the planes JSON of `extract --planes`.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/cuboid_composer.h>
#include <roomscan/segmentation/cylinder_core.h>
#include <roomscan/segmentation/grid_plane_core.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace roomscan::apps {

/** \brief GridPlaneParams as the command line fills them. */
struct PlaneOptions
{
  GridPlaneParams params;

  /** \brief params, validated. \throws std::invalid_argument */
  GridPlaneParams resolved() const;
};

/** \brief One option per row of gridPlaneParamTable() (grid_plane_params.h), with its help, unit and default:
  * --<option> VALUE for numbers and enums (by name), the pair --<option> / --no-<option> for switches. The
  * defaults shown are those of options.params. `roomscan extract --params-doc` lists them all.
  */
void addPlaneOptions(CLI::App& app, PlaneOptions& options);

/** \brief --params-doc: prints the parameter table as Markdown (gridPlaneParamsMarkdown()) and exits 0. */
void addParamsDocFlag(CLI::App& app);

/** \brief The planes document of `roomscan extract --planes`: input, points, parameters, timing_ms, stats and
  * planes (callers add the classification).
  * \param[in] input name of the cloud the planes are from
  * \param[in] points number of points of that cloud (NaN included)
  */
nlohmann::json planesDocument(const std::string& input, std::size_t points, const GridPlaneParams& params,
                              const GridPlaneTiming& timing, const GridPlaneStats& stats,
                              const std::vector<Plane>& planes);

/** \brief The options of `extract --shapes`: cylinders (CylinderParams) and cuboids (CuboidParams). */
struct ShapeOptions
{
  CylinderParams cylinders;
  CuboidParams cuboids;
};

/** \brief --cylinder-* and --cuboid-* options over options' fields, defaults shown from them. */
void addShapeOptions(CLI::App& app, ShapeOptions& options);

/** \brief The `cylinders` array of the planes document: id, axis_point, axis, radius, extent, points, rms. */
nlohmann::json cylindersToJson(const std::vector<Cylinder>& cylinders);

/** \brief The `cuboids` array of the planes document: id, center, size, axes (rows), planes, class. */
nlohmann::json cuboidsToJson(const std::vector<Cuboid>& cuboids);

} // namespace roomscan::apps
