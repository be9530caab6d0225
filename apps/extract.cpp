// SPDX-License-Identifier: BSD-3-Clause
// roomscan extract: grid-based plane extraction of PCD files.
#include "command.h"
#include "progress.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <sstream>
#include <sys/stat.h>

namespace roomscan::apps {

namespace {

struct ExtractOptions
{
  std::vector<std::string> inputs;
  std::string out, planes, labels, out_dir, outline = "bbox", score = "msac";
  bool no_refine = false, no_visibility = false, quiet = false, keep_zero = false;
  bool classify = false, estimate_up = false;
  std::string up;
  GridPlaneParams params;
};

std::string
stem(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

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
          {"recess_depth", p.recess_depth},
          {"refine", p.refine},
          {"visibility_merge", p.visibility_merge},
          {"outline", toString(p.outline)},
          {"seed", p.seed},
          {"threads", p.threads}};
}

Eigen::Vector3f
parseUp(const std::string& text)
{
  if (text.empty())
    return Eigen::Vector3f::UnitZ();
  std::stringstream ss(text);
  float v[3];
  char comma = ',';
  for (int k = 0; k < 3; ++k)
    if (!(ss >> v[k]) || (k < 2 && (!(ss >> comma) || comma != ',')))
      throw std::invalid_argument("--up must be x,y,z, got '" + text + "'");
  const Eigen::Vector3f up(v[0], v[1], v[2]);
  if (!up.allFinite() || up.norm() < 1e-6f)
    throw std::invalid_argument("--up must be a non-zero vector, got '" + text + "'");
  return up.normalized();
}

void
extractOne(const ExtractOptions& o, const std::string& in, const std::string& out, const std::string& planes_path,
           const std::string& labels_path)
{
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  loadPCD(in, blob, &origin, &orientation);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  try {
    blobToXYZ(blob, *cloud, !o.keep_zero);
  } catch (const DataError& e) {
    throw DataError("'" + in + "': " + describe(e));
  }
  cloud->sensor_origin_ = origin;
  cloud->sensor_orientation_ = orientation;
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setParams(o.params);
  seg.setInputCloud(cloud);
  std::vector<Plane> planes;
  seg.extract(planes);
  std::vector<int> labels(cloud->size(), -1);
  for (const auto& pl : planes)
    for (auto i : pl.inliers)
      labels[i] = pl.id;
  PlaneClassifier classifier;
  if (o.classify) {
    classifier.setUp(parseUp(o.up));
    classifier.setEstimateUp(o.estimate_up);
    classifier.setSensorOrigin(cloud->sensor_origin_.head<3>());
    classifier.classify(planes);
  }
  // Everything is computed: now write (each file atomically).
  if (!out.empty()) {
    pcl::PCLPointCloud2 labelled;
    std::vector<std::uint32_t> colors;
    for (const auto& pl : planes)
      colors.push_back(o.classify ? classColor(pl.label) : labelColor(pl.id));
    withLabelFields(blob, labels, labelled, &colors);
    savePCD(out, labelled, origin, orientation);
  }
  if (!labels_path.empty())
    saveLabels(labels_path, labels);
  if (!planes_path.empty()) {
    nlohmann::json doc;
    doc["input"] = in;
    doc["points"] = cloud->size();
    doc["parameters"] = paramsJson(o.params);
    const auto& t = seg.getTiming();
    doc["timing_ms"] = {{"grid", t.grid},   {"ransac", t.ransac}, {"grow", t.grow},  {"refine", t.refine},
                        {"merge", t.merge}, {"planes", t.planes}, {"total", t.total}};
    const auto& s = seg.getStats();
    doc["stats"] = {{"finite_points", s.points},
                    {"cells", s.cells},
                    {"planar_cells", s.planar_cells},
                    {"regions", s.regions},
                    {"visibility_merges", s.visibility_merges},
                    {"kept_apart", s.kept_apart},
                    {"noise_sigma", s.noise_sigma},
                    {"inlier_distance_used", s.inlier_distance},
                    {"merge_distance_used", s.merge_distance},
                    {"merge_angle_deg_used", s.merge_angle_deg}};
    nlohmann::json list = nlohmann::json::array();
    for (const auto& pl : planes)
      list.push_back(toJson(pl));
    doc["planes"] = list;
    if (o.classify) {
      const auto& info = classifier.getInfo();
      doc["up"] = {info.up.x(), info.up.y(), info.up.z()};
      doc["up_estimated"] = info.up_estimated;
      doc["landmarks"] = landmarksToJson(planes, info.up);
    }
    writeFileAtomic(planes_path, doc.dump(1) + "\n");
  }
  if (!o.quiet) {
    std::printf("%s: %zu planes from %zu points in %.1f ms\n", in.c_str(), planes.size(), seg.getStats().points,
                seg.getTiming().total);
    std::printf("  %3s  %-26s %8s %8s %8s  %s\n", "id", "normal", "d [m]", "points", "area m2",
                o.classify ? "class" : "");
    for (const auto& pl : planes)
      std::printf("  %3d  (%7.4f %7.4f %7.4f) %8.3f %8zu %8.2f  %s\n", pl.id, pl.normal.x(), pl.normal.y(),
                  pl.normal.z(), pl.d, pl.inliers.size(), pl.area(), toString(pl.label).c_str());
  }
}

int
runExtract(ExtractOptions& o)
{
  parseUp(o.up); // refuse a bad --up before any file is read
  o.params.refine = !o.no_refine;
  o.params.visibility_merge = !o.no_visibility;
  o.params.outline = outlineTypeFromString(o.outline);
  if (o.score == "msac")
    o.params.score = RansacScore::msac;
  else if (o.score == "distance_sum")
    o.params.score = RansacScore::distance_sum;
  else
    throw std::invalid_argument("--score must be msac or distance_sum, got '" + o.score + "'");
  o.params.validate();
  if (o.inputs.size() > 1 && o.out_dir.empty())
    throw std::invalid_argument("several inputs need --out-dir DIR (outputs are named after the inputs)");
  if (!o.out_dir.empty()) {
    struct stat st
    {};
    if (::stat(o.out_dir.c_str(), &st) != 0 && ::mkdir(o.out_dir.c_str(), 0755) != 0)
      throw IOError("cannot create directory '" + o.out_dir + "'");
    ProgressBar progress("extract", o.inputs.size());
    for (const auto& in : o.inputs) {
      const std::string base = o.out_dir + "/" + stem(in);
      extractOne(o, in, base + ".pcd", base + ".planes.json", base + ".labels.txt");
      progress.step(in);
    }
    return 0;
  }
  extractOne(o, o.inputs[0], o.out, o.planes, o.labels);
  return 0;
}

} // namespace

Runner
addExtract(CLI::App& sub)
{
  auto o = std::make_shared<ExtractOptions>();
  auto& p = o->params;
  sub.add_option("inputs", o->inputs, "PCD files (x, y, z; any encoding; organized or not)")->required();
  sub.add_option("-o,--output", o->out, "Write the cloud with a label and an rgb field per point");
  sub.add_option("--planes", o->planes, "Write the planes, parameters and timing as JSON");
  sub.add_option("--labels", o->labels, "Write one plane id per input point (-1: none)");
  sub.add_option("--out-dir", o->out_dir, "With several inputs: write DIR/<name>.{pcd,planes.json,labels.txt}");
  sub.add_option("--cell-size", p.cell_size, "Grid cell edge [m]")->capture_default_str();
  sub.add_option("--min-points", p.min_points_per_cell, "Points a cell needs for a plane")->capture_default_str();
  sub.add_option("--iterations", p.ransac_iterations, "RANSAC hypotheses per cell (at most)")->capture_default_str();
  sub.add_option("--inlier-distance", p.inlier_distance, "RANSAC and refinement inlier distance [m]")
    ->capture_default_str();
  sub.add_option("--merge-angle", p.merge_angle_deg, "Region growing: max angle between normals [deg]")
    ->capture_default_str();
  sub.add_option("--merge-distance", p.merge_distance, "Region growing: max centroid-to-plane distance [m]")
    ->capture_default_str();
  sub.add_option("--min-cells", p.min_cells, "Regions with fewer cells are removed")->capture_default_str();
  sub.add_option("--score", o->score, "RANSAC score: msac or distance_sum (the paper's)")->capture_default_str();
  sub
    .add_option("--adaptive-noise", p.adaptive_noise_factor,
                "Widen the distance thresholds to this many times the measured noise sigma (0 = off)")
    ->capture_default_str();
  sub
    .add_option("--recess-depth", p.recess_depth,
                "Visibility merge: a gap seen into less deep than this is a recess of the surface [m]")
    ->capture_default_str();
  sub.add_option("--confidence", p.ransac_confidence, "Adaptive RANSAC stop confidence (0 = run all iterations)")
    ->capture_default_str();
  sub.add_option("--seed", p.seed, "Random seed")->capture_default_str();
  sub.add_option("--threads", p.threads, "Worker threads (0 = all cores)")->capture_default_str();
  sub.add_option("--outline", o->outline, "Outline polygon: bbox, cells or hull")->capture_default_str();
  sub.add_flag("--classify", o->classify, "Label the planes as floor, ceiling, wall, door, table, cupboard, window");
  sub.add_option("--up", o->up, "Up direction x,y,z of the cloud for --classify (default 0,0,1)");
  sub.add_flag("--estimate-up", o->estimate_up, "Estimate up from the dominant orthogonal planes (--classify)");
  sub.add_flag("--no-refine", o->no_refine, "Skip the refinement of border points");
  sub.add_flag("--no-visibility-merge", o->no_visibility, "Do not merge coplanar regions across hidden gaps");
  sub.add_flag("--keep-zero", o->keep_zero, "Keep points at exactly (0, 0, 0) (by default they are invalid returns)");
  sub.add_flag("-q,--quiet", o->quiet, "Print nothing");
  return [o] { return runExtract(*o); };
}

} // namespace roomscan::apps
