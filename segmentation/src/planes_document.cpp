// SPDX-License-Identifier: BSD-3-Clause
// The planes document: one extraction's parameters, timing, stats and planes, its up fields and shapes as JSON.
#include <roomscan/cloud_io.h>
#include <roomscan/segmentation/grid_plane_params.h>
#include <roomscan/segmentation/planes_document.h>

namespace roomscan {

namespace {

nlohmann::json
vec3Json(const Eigen::Vector3f& v)
{
  return {v.x(), v.y(), v.z()};
}

} // namespace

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

void
addUpFields(const std::string& up_source, const PlaneClassifier::Info& info, nlohmann::json& doc)
{
  const auto& est = info.up_estimate;
  doc["up"] = vec3Json(info.up);
  doc["up_source"] = up_source == "planes" && !est.axis_known ? "none" : up_source;
  doc["up_estimated"] = info.up_estimated;
  if (up_source == "planes") {
    doc["up_confidence"] = est.confidence;
    doc["up_axis_known"] = est.axis_known;
    doc["up_sign_known"] = est.sign_known;
    if (!(est.axis_known && est.sign_known))
      doc["up_reason"] = est.reason;
  }
}

nlohmann::json
cylindersToJson(const std::vector<Cylinder>& cylinders)
{
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : cylinders)
    list.push_back({{"id", c.id},
                    {"axis_point", vec3Json(c.axis_point)},
                    {"axis", vec3Json(c.axis)},
                    {"radius", c.radius},
                    {"extent", {c.extent.x(), c.extent.y()}},
                    {"points", c.inliers.size()},
                    {"rms", c.rms},
                    {"arc_deg", c.arc_deg}});
  return list;
}

nlohmann::json
cuboidsToJson(const std::vector<Cuboid>& cuboids)
{
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : cuboids)
    list.push_back({{"id", c.id},
                    {"center", vec3Json(c.center)},
                    {"size", vec3Json(c.size)},
                    {"axes",
                     {vec3Json(c.axes.row(0).transpose()), vec3Json(c.axes.row(1).transpose()),
                      vec3Json(c.axes.row(2).transpose())}},
                    {"planes", c.planes},
                    {"class", toString(c.label)}});
  return list;
}

} // namespace roomscan
