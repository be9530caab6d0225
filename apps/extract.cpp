// SPDX-License-Identifier: BSD-3-Clause
// roomscan extract: grid-based plane extraction of PCD files.
#include "batch.h"
#include "command.h"
#include "output_paths.h"
#include "plane_options.h"
#include "progress.h"
#include "viewpoint_option.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/segmentation/auto_up.h>
#include <roomscan/segmentation/cuboid_composer.h>
#include <roomscan/segmentation/cylinder_segmentation.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>
#include <roomscan/up_direction.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace roomscan::apps {

namespace {

struct ExtractOptions
{
  std::vector<std::string> inputs;
  std::string out, planes, labels, out_dir;
  std::string shape_labels; ///< --shape-labels FILE
  bool quiet = false, keep_zero = false, force = false;
  bool classify = false, estimate_up = false;
  bool shapes = false; ///< --shapes: cylinders and cuboids too
  std::string up, viewpoint;
  PlaneOptions plane_options;
  ShapeOptions shape_options;
  GridPlaneParams params; ///< plane_options resolved
};

/** Classifies the planes with the up --up says: given; or auto (chooseAutoUp(): the planes' own reading when they
  * are sure of it, else the VIEWPOINT orientation's, with its warnings unless --quiet); or with --estimate-up the
  * dominant orthogonal planes (the older estimate, kept for comparison). \return where up came from
  */
std::string
classifyWithUp(const ExtractOptions& o, const std::string& in, const Eigen::Quaternionf& orientation,
               PlaneClassifier& classifier, std::vector<Plane>& planes)
{
  const UpOption up = parseUpOption(o.up);
  if (!up.automatic || o.estimate_up) {
    classifier.setUp(up.up);
    classifier.setEstimateUp(o.estimate_up);
    classifier.classify(planes);
    return o.estimate_up ? "orthogonal" : "given";
  }
  const AutoUpChoice choice = chooseAutoUp(classifier, planes, orientation);
  classifier.classify(planes);
  if (!o.quiet)
    for (const std::string& warning : autoUpWarnings(choice, classifier.getInfo(), "--up x,y,z"))
      std::fprintf(stderr, "roomscan: warning: '%s': %s\n", in.c_str(), warning.c_str());
  return choice.source;
}

/** What --shapes adds to the planes: cylinders, cuboids, and the time they took. */
struct ShapeResult
{
  std::vector<Cylinder> cylinders;
  std::vector<Cuboid> cuboids;
  double ms = 0.0;
  bool up_known = false;
};

/** Cylinders among the points the planes leave (vertical axes first when up is known), and the cuboids the planes
  * compose. Cuboids need the planes' classes: without --classify they are classified here on a copy, so that the
  * planes' own output stays as it is. The cylinders' inlier distance is widened to 2.5 sigma of the noise the plane
  * extraction measured (a wider normal neighbourhood lost cylinders at 3 cm in the bench). */
ShapeResult
findShapes(const ExtractOptions& o, const std::string& in, const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
           const std::vector<Plane>& planes, const PlaneClassifier* classified, const std::string& up_source,
           const Eigen::Quaternionf& orientation, float noise_sigma)
{
  const auto t0 = std::chrono::steady_clock::now();
  ShapeResult r;
  std::vector<Plane> labelled;
  PlaneClassifier own;
  std::string source = up_source;
  if (classified == nullptr) {
    labelled = planes;
    own.setSensorOrigin(cloud->sensor_origin_.head<3>());
    source = classifyWithUp(o, in, orientation, own, labelled);
    classified = &own;
  }
  const std::vector<Plane>& faces = labelled.empty() ? planes : labelled;
  r.up_known = !autoUpUnsure(source, classified->getInfo());
  const Eigen::Vector3f up = classified->getInfo().up;
  CylinderParams cp = o.shape_options.cylinders;
  if (std::isfinite(noise_sigma))
    cp.inlier_distance = std::max(cp.inlier_distance, 2.5f * noise_sigma);
  cp.up = r.up_known ? up : Eigen::Vector3f::Zero();
  CylinderSegmentation<pcl::PointXYZ> cyl;
  cyl.setParams(cp);
  cyl.setInputCloud(cloud);
  cyl.setPlanes(planes);
  cyl.segment(r.cylinders);
  if (r.up_known) {
    CuboidParams bp = o.shape_options.cuboids;
    bp.up = up;
    CuboidComposer composer;
    composer.setParams(bp);
    composer.setInputCloud(cloud);
    composer.setCylinders(r.cylinders);
    composer.compose(faces, r.cuboids);
  }
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void
extractOne(const ExtractOptions& o, GridPlaneSegmentation<pcl::PointXYZ>& seg, const std::string& in,
           const std::string& out, const std::string& planes_path, const std::string& labels_path,
           const std::string& shape_labels_path)
{
  const SensorCloud loaded = loadSensorCloud(in, o.viewpoint, o.keep_zero, o.quiet);
  const pcl::PCLPointCloud2& blob = loaded.blob;
  const Eigen::Vector4f& origin = loaded.origin;
  const Eigen::Quaternionf& orientation = loaded.orientation;
  const SensorPosition& sensor = loaded.sensor;
  const auto& cloud = loaded.cloud;
  seg.setInputCloud(cloud);
  std::vector<Plane> planes;
  seg.extract(planes);
  if (!o.quiet && seg.getStats().out_of_range_points > 0)
    std::fprintf(stderr,
                 "roomscan: warning: '%s': %zu points farther than %.0f m from the cloud's centre were ignored\n",
                 in.c_str(), seg.getStats().out_of_range_points, static_cast<double>(gridReach(o.params.cell_size)));
  std::vector<int> labels(cloud->size(), -1);
  for (const auto& pl : planes)
    for (auto i : pl.inliers)
      labels[i] = pl.id;
  PlaneClassifier classifier;
  std::string up_source;
  if (o.classify) {
    classifier.setSensorOrigin(cloud->sensor_origin_.head<3>());
    classifier.setTiltAxis(tiltAxisOf(sensor.axis));
    up_source = classifyWithUp(o, in, orientation, classifier, planes);
  }
  ShapeResult shapes;
  if (o.shapes)
    shapes = findShapes(o, in, cloud, planes, o.classify ? &classifier : nullptr, up_source, orientation,
                        seg.getStats().noise_sigma);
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
  if (!shape_labels_path.empty()) {
    std::vector<int> shape_labels = labels;
    for (const auto& c : shapes.cylinders)
      for (const int i : c.inliers)
        shape_labels[i] = 1000 + c.id;
    saveLabels(shape_labels_path, shape_labels);
  }
  if (!planes_path.empty()) {
    nlohmann::json doc = planesDocument(in, cloud->size(), o.params, seg.getTiming(), seg.getStats(), planes);
    doc["viewpoint"] = {sensor.origin.x(), sensor.origin.y(), sensor.origin.z()};
    doc["viewpoint_source"] = sensor.source;
    if (o.classify) {
      addUpFields(up_source, classifier.getInfo(), doc);
      doc["landmarks"] = landmarksToJson(planes, classifier.getInfo().up);
    }
    if (o.shapes) {
      doc["cylinders"] = cylindersToJson(shapes.cylinders);
      doc["cuboids"] = cuboidsToJson(shapes.cuboids);
      doc["timing_ms"]["shapes"] = shapes.ms;
      if (!shapes.up_known)
        doc["shapes_note"] = "up unknown: cylinders of any axis, no cuboids (give --up x,y,z)";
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
                  pl.normal.z(), pl.d, pl.inliers.size(), pl.area(),
                  o.classify && pl.label == PlaneClass::unknown ? "unknown" : toString(pl.label).c_str());
    if (o.shapes) {
      std::printf("%zu cylinders, %zu cuboids in %.1f ms\n", shapes.cylinders.size(), shapes.cuboids.size(), shapes.ms);
      for (const auto& c : shapes.cylinders)
        std::printf("  cylinder %d: axis point (%.3f %.3f %.3f), axis (%.3f %.3f %.3f), radius %.3f m, length %.2f m, "
                    "%zu points\n",
                    c.id, c.axis_point.x(), c.axis_point.y(), c.axis_point.z(), c.axis.x(), c.axis.y(), c.axis.z(),
                    c.radius, c.extent.y() - c.extent.x(), c.inliers.size());
      for (const auto& c : shapes.cuboids)
        std::printf("  cuboid %d: centre (%.3f %.3f %.3f), size %.2f x %.2f x %.2f m, %zu planes, %s\n", c.id,
                    c.center.x(), c.center.y(), c.center.z(), c.size.x(), c.size.y(), c.size.z(), c.planes.size(),
                    toString(c.label).c_str());
    }
  }
}

/** The outputs of every input: -o/--planes/--labels for one input, DIR/<name>.{pcd,planes.json,labels.txt} with
  * --out-dir (names from batchNames(), so two inputs never write one file).
  */
struct ExtractOutputs
{
  std::string cloud, planes, labels, shape_labels;
};

std::vector<ExtractOutputs>
extractOutputs(const ExtractOptions& o)
{
  if (o.out_dir.empty())
    return {{o.out, o.planes, o.labels, o.shape_labels}};
  std::vector<ExtractOutputs> outputs;
  for (const std::string& name : batchNames(o.inputs)) {
    const std::string base = o.out_dir + "/" + name;
    outputs.push_back(
      {base + ".pcd", base + ".planes.json", base + ".labels.txt", o.shapes ? base + ".shape_labels.txt" : ""});
  }
  return outputs;
}

int
runExtract(ExtractOptions& o)
{
  parseUpOption(o.up); // refuse a bad --up or --viewpoint before any file is read
  parseViewpointOption(o.viewpoint);
  o.quiet = o.quiet || quiet();
  o.params = o.plane_options.resolved();
  if (o.inputs.size() > 1 && o.out_dir.empty())
    throw std::invalid_argument("several inputs need --out-dir DIR (outputs are named after the inputs)");
  if (!o.out_dir.empty() && !(o.out.empty() && o.planes.empty() && o.labels.empty() && o.shape_labels.empty()))
    throw std::invalid_argument("give either --out-dir DIR or -o/--planes/--labels/--shape-labels, not both");
  if (!o.shape_labels.empty() && !o.shapes)
    throw std::invalid_argument("--shape-labels needs --shapes (the labels are those of the shapes it finds)");
  o.shape_options.cylinders.validate(); // refuse bad --cylinder-*/--cuboid-* before any file is read
  o.shape_options.cuboids.validate();
  bool created = false;
  std::error_code ec;
  if (!o.out_dir.empty()) {
    created = std::filesystem::create_directories(o.out_dir, ec);
    if (ec)
      throw IOError("cannot create directory '" + o.out_dir + "': " + ec.message());
  }
  std::vector<ExtractOutputs> outputs;
  try {
    outputs = extractOutputs(o);
    std::vector<std::string> all;
    for (const auto& out : outputs)
      all.insert(all.end(), {out.cloud, out.planes, out.labels, out.shape_labels});
    checkOutputs(all, o.inputs, o.force);
    for (const auto& path : all)
      o.quiet = o.quiet || path == "-"; // the summary would mix with the output on stdout
  } catch (...) {
    if (created)
      std::filesystem::remove(o.out_dir, ec); // nothing was written: leave nothing behind
    throw;
  }
  // One segmenter for all the files: its buffers, sized by the first, are reused by the next (fresh memory costs a
  // page fault per 4 KiB when first touched).
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setParams(o.params);
  if (o.inputs.size() == 1) {
    extractOne(o, seg, o.inputs[0], outputs[0].cloud, outputs[0].planes, outputs[0].labels, outputs[0].shape_labels);
    return 0;
  }
  return runBatch("extract", o.inputs, [&](std::size_t i) {
    extractOne(o, seg, o.inputs[i], outputs[i].cloud, outputs[i].planes, outputs[i].labels, outputs[i].shape_labels);
  });
}

} // namespace

Runner
addExtract(CLI::App& sub)
{
  auto o = std::make_shared<ExtractOptions>();
  sub.add_option("inputs", o->inputs, "PCD files (x, y, z; any encoding; organized or not)")->required();
  sub.add_option("-o,--output", o->out, "Write the cloud with a label and an rgb field per point (- = stdout)");
  sub.add_option("--planes", o->planes, "Write the planes, parameters and timing as JSON (- = stdout)");
  sub.add_option("--labels", o->labels, "Write one plane id per input point, -1: none (- = stdout)");
  sub.add_option("--out-dir", o->out_dir,
                 "Write DIR/<name>.{pcd,planes.json,labels.txt} per input (inputs of one name get their directories' "
                 "names in front: a_scan, b_scan); a bad input is reported and the others go on");
  sub.add_flag("--force", o->force, "Allow an output to replace an input");
  addPlaneOptions(sub, o->plane_options);
  addParamsDocFlag(sub);
  sub.add_flag("--classify", o->classify, "Label the planes as floor, ceiling, wall, door, table, cupboard, window");
  sub
    .add_option("--up", o->up,
                "Up of the cloud for --classify: auto (the direction under which the planes read best as a room when "
                "they tell it, else the PCD's VIEWPOINT orientation times +z when it is not the identity, else "
                "unknown) or x,y,z")
    ->default_str("auto");
  sub.add_flag("--estimate-up", o->estimate_up,
               "Take up from the dominant orthogonal planes instead (the older estimate; --classify)");
  sub
    .add_option("--viewpoint", o->viewpoint,
                "Where the sensor was, towards which normals point: auto (the PCD's VIEWPOINT, unless the rows of an "
                "organized scan meet in a tilt axis at least 5 cm from it: then the axis point closest to it), file "
                "(the VIEWPOINT as it is) or x,y,z [m]")
    ->default_str("auto");
  sub.add_flag("--shapes", o->shapes,
               "Also find cylinders (bins, pillars) among the points the planes leave and cuboids (desks, cupboards) "
               "the planes compose: 'cylinders' and 'cuboids' arrays in --planes (with up unknown: cylinders only)");
  sub.add_option("--shape-labels", o->shape_labels,
                 "--shapes: write one label per input point: its plane id, 1000 + its cylinder id, or -1 (- = stdout)");
  addShapeOptions(sub, o->shape_options);
  sub.add_flag("--keep-zero", o->keep_zero, "Keep points at exactly (0, 0, 0) (by default they are invalid returns)");
  sub.add_flag("-q,--quiet", o->quiet, "Print nothing");
  return [o] { return runExtract(*o); };
}

} // namespace roomscan::apps
