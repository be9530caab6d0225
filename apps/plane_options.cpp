// SPDX-License-Identifier: BSD-3-Clause
// Grid plane extraction options and the planes JSON document, shared by extract, replay and grab.
#include "plane_options.h"

#include <roomscan/cloud_io.h>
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

nlohmann::json
planesDocument(const std::string& input, std::size_t points, const GridPlaneParams& params, const GridPlaneTiming& t,
               const GridPlaneStats& s, const std::vector<Plane>& planes)
{
  nlohmann::json doc;
  doc["input"] = input;
  doc["points"] = points;
  doc["parameters"] = toJson(params);
  doc["timing_ms"] = {{"grid", t.grid},   {"ransac", t.ransac}, {"grow", t.grow},  {"refine", t.refine},
                      {"merge", t.merge}, {"planes", t.planes}, {"total", t.total}};
  doc["stats"] = {{"finite_points", s.points},
                  {"out_of_range_points", s.out_of_range_points},
                  {"cells", s.cells},
                  {"planar_cells", s.planar_cells},
                  {"regions", s.regions},
                  {"visibility_merges", s.visibility_merges},
                  {"kept_apart", s.kept_apart},
                  {"weak_regions", s.weak_regions},
                  {"noise_sigma", s.noise_sigma},
                  {"inlier_distance_used", s.inlier_distance},
                  {"merge_distance_used", s.merge_distance},
                  {"merge_angle_deg_used", s.merge_angle_deg}};
  nlohmann::json list = nlohmann::json::array();
  for (const auto& pl : planes)
    list.push_back(toJson(pl));
  doc["planes"] = list;
  return doc;
}

} // namespace roomscan::apps
