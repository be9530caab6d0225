// SPDX-License-Identifier: BSD-3-Clause
// Grid plane extraction for the tool: its command-line options (the planes document they fill is the library's,
// roomscan/segmentation/planes_document.h, included here for the commands that write it).
#pragma once

#include <roomscan/segmentation/cuboid_composer.h>
#include <roomscan/segmentation/cylinder_core.h>
#include <roomscan/segmentation/grid_plane_core.h>
#include <roomscan/segmentation/planes_document.h>

#include <CLI/CLI.hpp>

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

/** \brief The options of `extract --shapes`: cylinders (CylinderParams) and cuboids (CuboidParams). */
struct ShapeOptions
{
  CylinderParams cylinders;
  CuboidParams cuboids;
};

/** \brief --cylinder-* and --cuboid-* options over options' fields, defaults shown from them. */
void addShapeOptions(CLI::App& app, ShapeOptions& options);

} // namespace roomscan::apps
