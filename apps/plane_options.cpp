// SPDX-License-Identifier: BSD-3-Clause
// Grid plane extraction options and the planes JSON document, shared by extract, replay and grab.
#include "plane_options.h"

#include <roomscan/cloud_io.h>

#include <stdexcept>

namespace roomscan::apps {

namespace {

nlohmann::json
paramsJson(const GridPlaneParams& p)
{
  return {{"cell_size", p.cell_size},
          {"min_points_per_cell", p.min_points_per_cell},
          {"ransac_iterations", p.ransac_iterations},
          {"inlier_distance", p.inlier_distance},
          {"merge_angle_deg", p.merge_angle_deg},
          {"merge_distance", p.merge_distance},
          {"min_cells", p.min_cells},
          {"score", toString(p.score)},
          {"ransac_confidence", p.ransac_confidence},
          {"adaptive_noise_factor", p.adaptive_noise_factor},
          {"fit_noise_factor", p.fit_noise_factor},
          {"refine_passes", p.refine_passes},
          {"min_plane_gain", p.min_plane_gain},
          {"ray_noise_factor", p.ray_noise_factor},
          {"ray_noise_floor", p.ray_noise_floor},
          {"recess_depth", p.recess_depth},
          {"max_merge_gap", p.max_merge_gap},
          {"see_through_ratio", p.see_through_ratio},
          {"refine", p.refine},
          {"visibility_merge", p.visibility_merge},
          {"fit_narrow_cells", p.fit_narrow_cells},
          {"outline", toString(p.outline)},
          {"seed", p.seed},
          {"threads", p.threads}};
}

} // namespace

GridPlaneParams
PlaneOptions::resolved() const
{
  GridPlaneParams p = params;
  p.refine = !no_refine;
  p.visibility_merge = !no_visibility;
  p.fit_narrow_cells = !no_narrow_fit;
  p.outline = outlineTypeFromString(outline);
  if (score == "msac")
    p.score = RansacScore::msac;
  else if (score == "distance_sum")
    p.score = RansacScore::distance_sum;
  else
    throw std::invalid_argument("--score must be msac or distance_sum, got '" + score + "'");
  p.validate();
  return p;
}

void
addPlaneOptions(CLI::App& app, PlaneOptions& o)
{
  auto& p = o.params;
  app.add_option("--cell-size", p.cell_size, "Grid cell edge [m]")->capture_default_str();
  app.add_option("--min-points", p.min_points_per_cell, "Points a cell needs for a plane")->capture_default_str();
  app.add_option("--iterations", p.ransac_iterations, "RANSAC hypotheses per cell (at most)")->capture_default_str();
  app.add_option("--inlier-distance", p.inlier_distance, "RANSAC and refinement inlier distance [m]")
    ->capture_default_str();
  app.add_option("--merge-angle", p.merge_angle_deg, "Region growing: max angle between normals [deg]")
    ->capture_default_str();
  app.add_option("--merge-distance", p.merge_distance, "Region growing: max centroid-to-plane distance [m]")
    ->capture_default_str();
  app.add_option("--min-cells", p.min_cells, "Regions with fewer cells are removed")->capture_default_str();
  app.add_option("--score", o.score, "RANSAC score: msac or distance_sum (the paper's)")->capture_default_str();
  app
    .add_option("--adaptive-noise", p.adaptive_noise_factor,
                "Widen the inlier distance to this many times the measured range noise sigma (0 = off)")
    ->capture_default_str();
  app
    .add_option("--fit-noise", p.fit_noise_factor,
                "Refit cell planes from the points within this many measured noise sigmas of them (0 = off)")
    ->capture_default_str();
  app
    .add_option("--refine-passes", p.refine_passes,
                "Refinement passes (region planes refitted from their unambiguous points in between)")
    ->capture_default_str();
  app
    .add_option("--min-plane-gain", p.min_plane_gain,
                "Remove regions whose plane brings its points less than this many noise variances closer (0 = off)")
    ->capture_default_str();
  app
    .add_option("--ray-noise", p.ray_noise_factor,
                "A plane keeps only points within this many noise sigmas along the ray, projected on its normal "
                "(plus --ray-noise-floor; 0 = off)")
    ->capture_default_str();
  app.add_option("--ray-noise-floor", p.ray_noise_floor, "Incidence-independent part of that bound [m]")
    ->capture_default_str();
  app
    .add_option("--recess-depth", p.recess_depth,
                "Visibility merge: a gap seen into less deep than this is a recess of the surface [m]")
    ->capture_default_str();
  app.add_option("--confidence", p.ransac_confidence, "Adaptive RANSAC stop confidence (0 = run all iterations)")
    ->capture_default_str();
  app.add_option("--seed", p.seed, "Random seed")->capture_default_str();
  app.add_option("--threads", p.threads, "Worker threads (0 = all cores)")->capture_default_str();
  app.add_option("--outline", o.outline, "Outline polygon: bbox, cells or hull")->capture_default_str();
  app.add_flag("--no-refine", o.no_refine, "Skip the refinement of border points");
  app.add_flag("--no-visibility-merge", o.no_visibility, "Do not merge coplanar regions across hidden gaps");
  app.add_flag("--no-narrow-fit", o.no_narrow_fit, "Do not fit too narrow cells with their neighbours' points");
}

nlohmann::json
planesDocument(const std::string& input, std::size_t points, const GridPlaneParams& params, const GridPlaneTiming& t,
               const GridPlaneStats& s, const std::vector<Plane>& planes)
{
  nlohmann::json doc;
  doc["input"] = input;
  doc["points"] = points;
  doc["parameters"] = paramsJson(params);
  doc["timing_ms"] = {{"grid", t.grid},   {"ransac", t.ransac}, {"grow", t.grow},  {"refine", t.refine},
                      {"merge", t.merge}, {"planes", t.planes}, {"total", t.total}};
  doc["stats"] = {{"finite_points", s.points},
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
