// SPDX-License-Identifier: BSD-3-Clause
// Grid plane extraction options, shared by extract, replay and grab.
#include "plane_options.h"

#include <roomscan/segmentation/grid_plane_params.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>

namespace roomscan::apps {

namespace {

/** The option's help: the table's line, its unit, what a special value means, the enum's names. */
std::string
optionHelp(const GridPlaneParamInfo& f)
{
  std::string help = f.help;
  if (*f.unit)
    help += std::string(" [") + f.unit + "]";
  std::string extra = f.note;
  for (const auto& name : f.choices)
    extra += (extra.empty() ? "" : ", ") + name;
  return extra.empty() ? help : help + " (" + extra + ")";
}

} // namespace

GridPlaneParams
PlaneOptions::resolved() const
{
  params.validate();
  return params;
}

void
addPlaneOptions(CLI::App& app, PlaneOptions& o)
{
  GridPlaneParams& p = o.params;
  for (const GridPlaneParamInfo& f : gridPlaneParamTable()) {
    const std::string name = std::string("--") + f.option;
    std::visit(
      [&](auto member) {
        using T = std::remove_reference_t<decltype(p.*member)>;
        if constexpr (std::is_same_v<T, bool>) {
          app.add_flag(name + ",!--no-" + f.option, p.*member,
                       optionHelp(f) + (p.*member ? " (default: on)" : " (default: off)"));
        } else if constexpr (std::is_enum_v<T>) {
          // By name; a bad name fails the parse (exit 2) with the message of the enum's fromString.
          app
            .add_option_function<std::string>(
              name,
              [&p, &f, name](const std::string& text) {
                try {
                  setFromText(p, f, text);
                } catch (const std::invalid_argument& e) {
                  throw CLI::ValidationError(name, e.what());
                }
              },
              optionHelp(f))
            ->type_name("TEXT")
            ->default_str(valueText(p, f));
        } else {
          app.add_option(name, p.*member, optionHelp(f))->capture_default_str();
        }
      },
      f.member);
  }
}

void
addParamsDocFlag(CLI::App& app)
{
  app.add_flag_callback(
    "--params-doc",
    [] {
      std::fputs(gridPlaneParamsMarkdown().c_str(), stdout);
      throw CLI::Success();
    },
    "Print the plane extraction parameters (option, default, unit, valid values) as a Markdown table and exit");
}

void
addShapeOptions(CLI::App& app, ShapeOptions& o)
{
  CylinderParams& c = o.cylinders;
  app.add_option("--cylinder-min-radius", c.min_radius, "--shapes: smallest cylinder radius [m]")
    ->capture_default_str();
  app.add_option("--cylinder-max-radius", c.max_radius, "--shapes: largest cylinder radius [m]")->capture_default_str();
  app
    .add_option("--cylinder-inlier-distance", c.inlier_distance,
                "--shapes: largest distance of a cylinder's inlier from its surface [m] (at least 2.5 x the noise "
                "sigma the plane extraction measured is used)")
    ->capture_default_str();
  app.add_option("--cylinder-min-points", c.min_points, "--shapes: fewest inliers of a cylinder")
    ->capture_default_str();
  app.add_option("--cylinder-min-arc", c.min_arc_deg, "--shapes: least arc a cylinder's inliers cover [deg]")
    ->capture_default_str();
  app
    .add_option("--cylinder-max-tilt", c.max_axis_tilt_deg,
                "--shapes: with up known, largest angle of a cylinder's axis from up [deg] (90 = any axis)")
    ->capture_default_str();
  app
    .add_option("--cylinder-max-inside", c.max_inside_ratio,
                "--shapes: most points seen inside a cylinder's surface per inlier (foliage has many)")
    ->capture_default_str();
  app.add_option("--cylinder-iterations", c.iterations, "--shapes: RANSAC hypotheses per cluster and axis mode")
    ->capture_default_str();
  app.add_option("--cylinder-seed", c.seed, "--shapes: seed of the cylinder RANSAC")->capture_default_str();
  app.add_option("--shape-threads", c.threads, "--shapes: threads over clusters (0 = all cores; same output)")
    ->capture_default_str();
  CuboidParams& b = o.cuboids;
  app
    .add_option("--cuboid-perpendicular-tolerance", b.perpendicular_tolerance_deg,
                "--shapes: normals this close to 90 deg apart make faces of one cuboid [deg]")
    ->capture_default_str();
  app
    .add_option("--cuboid-edge-distance", b.edge_distance,
                "--shapes: two faces' rectangles must end this close to the line they meet in [m]")
    ->capture_default_str();
  app
    .add_option("--cuboid-support-gap", b.support_gap,
                "--shapes: a hidden face this close to the floor or a wall reaches it [m]")
    ->capture_default_str();
}

} // namespace roomscan::apps
