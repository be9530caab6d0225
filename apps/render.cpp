// SPDX-License-Identifier: BSD-3-Clause
// roomscan render: PNG pictures of clouds and their planes, off screen (needs an X display, e.g. xvfb-run -a).
#include "batch.h"
#include "command.h"
#include "output_paths.h"
#include "progress.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/up_direction.h>

#ifdef ROOMSCAN_HAVE_RENDER
#include <roomscan/plane_labels.h>
#include <roomscan/render/offscreen_renderer.h>

#include <pcl/PCLPointField.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <regex>
#endif

#include <stdexcept>
#include <string>
#include <vector>

namespace roomscan::apps {

#ifdef ROOMSCAN_HAVE_RENDER

namespace {

constexpr float kLabelDistance = 0.05f; // [m] --planes without --labels: nearest plane within this
constexpr float kLabelMargin = 0.05f;   // [m] ... whose rectangle grown by this contains the point

struct RenderArgs
{
  std::vector<std::string> inputs;
  std::string planes;
  std::string labels;
  std::string output;
  std::string out_dir;
  std::string view = "iso";
  std::string size;
  std::string color; // empty: label when labels are known, else height
  std::string shape = "rectangle";
  std::string up; // --up: auto or x,y,z
  RenderOptions options;
};

void
parseSize(const std::string& text, RenderOptions& options)
{
  std::smatch m;
  static const std::regex kSize("([0-9]{1,5})[xX]([0-9]{1,5})");
  if (!std::regex_match(text, m, kSize))
    throw std::invalid_argument("--size '" + text + "': expected WIDTHxHEIGHT in pixels, e.g. 1280x960");
  options.width = std::stoi(m[1]);
  options.height = std::stoi(m[2]);
}

/// The intensity field of a blob, or empty when it has none.
std::vector<float>
intensities(const pcl::PCLPointCloud2& blob)
{
  if (pcl::getFieldIndex(blob, "intensity") < 0)
    return {};
  pcl::PointCloud<pcl::Intensity> values;
  pcl::fromPCLPointCloud2(blob, values);
  std::vector<float> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    out[i] = values[i].intensity;
  return out;
}

/** --up: given; or auto: the up `extract --classify` found for the planes (which had the VIEWPOINT's to fall back
  * on), else the VIEWPOINT's, else +z.
  */
Eigen::Vector3f
renderUp(const RenderArgs& a, const std::optional<Eigen::Vector3f>& planes_up, const Eigen::Quaternionf& orientation)
{
  const UpOption up = parseUpOption(a.up);
  if (!up.automatic)
    return up.up;
  if (planes_up)
    return *planes_up;
  if (const auto from_viewpoint = upFromViewpoint(orientation))
    return *from_viewpoint;
  return Eigen::Vector3f::UnitZ();
}

/** One picture; planes_path and labels_path are this input's (empty: none). */
void
renderOne(const RenderArgs& a, const std::string& input, const std::string& planes_path, const std::string& labels_path,
          const std::string& output)
{
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  loadPCD(input, blob, &origin, &orientation);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  blobToXYZ(blob, *cloud); // (0, 0, 0) returns are invalid, as in the DLUT scans
  PlanesFile planes_file;
  if (!planes_path.empty())
    planes_file = loadPlanesFile(planes_path);
  RenderOptions options = a.options;
  options.up = renderUp(a, planes_file.up, orientation);
  OffscreenRenderer renderer;
  renderer.setInputCloud(cloud);

  std::vector<int> labels;
  if (!labels_path.empty()) {
    labels = loadLabels(labels_path);
    if (labels.size() != cloud->size())
      throw DataError("'" + labels_path + "' has " + std::to_string(labels.size()) + " labels but '" + input +
                      "' has " + std::to_string(cloud->size()) + " points");
  }
  if (!planes_path.empty()) {
    if (labels.empty())
      labels = labelByNearestPlane(*cloud, planes_file.planes, kLabelDistance, kLabelMargin);
    renderer.setPlanes(planes_file.planes);
    renderer.setShapes(planes_file.cylinders, planes_file.cuboids); // from `extract --shapes`; none otherwise
  }
  renderer.setLabels(labels);
  if (a.color.empty())
    options.coloring = labels.empty() ? RenderColoring::height : RenderColoring::label;
  if (options.coloring == RenderColoring::intensity) {
    const std::vector<float> values = intensities(blob);
    if (values.empty())
      throw DataError("'" + input + "' has no intensity field; use --color height or --color label");
    renderer.setIntensities(values);
  }
  renderer.setOptions(options);
  renderer.renderToPNG(output);
}

int
run(RenderArgs& a)
{
  parseUpOption(a.up); // a bad --up before anything is read
  a.options.view = renderViewFromString(a.view);
  a.options.plane_shape = planeShapeFromString(a.shape);
  if (!a.color.empty())
    a.options.coloring = renderColoringFromString(a.color);
  if (!a.size.empty())
    parseSize(a.size, a.options);
  a.options.validate();
  const bool several = a.inputs.size() > 1;
  if (!a.output.empty() && !a.out_dir.empty())
    throw std::invalid_argument("give either -o SHOT.png or --out-dir DIR, not both");
  if (a.output.empty() && a.out_dir.empty())
    throw std::invalid_argument("no output: give -o SHOT.png (one input) or --out-dir DIR");
  if (several && !a.output.empty())
    throw std::invalid_argument("-o names one picture but " + std::to_string(a.inputs.size()) +
                                " inputs were given; use --out-dir DIR");
  // Several inputs: --planes and --labels name directories as `extract --out-dir` writes them.
  const bool per_input = several && (!a.planes.empty() || !a.labels.empty());
  for (const std::string* dir : {&a.planes, &a.labels})
    if (per_input && !dir->empty() && !std::filesystem::is_directory(*dir))
      throw std::invalid_argument("with several inputs --planes and --labels name directories (as `extract "
                                  "--out-dir` writes them: DIR/<name>.planes.json, DIR/<name>.labels.txt); '" +
                                  *dir + "' is none");
  const std::vector<std::string> names = several ? batchNames(a.inputs) : std::vector<std::string>{""};
  std::vector<std::string> outputs, planes, labels;
  for (std::size_t i = 0; i < a.inputs.size(); ++i) {
    const auto inDir = [&](const std::string& dir, const char* suffix) {
      return per_input && !dir.empty() ? dir + "/" + names[i] + suffix : dir;
    };
    outputs.push_back(a.output.empty()
                        ? a.out_dir + "/" + (several ? names[i] : std::filesystem::path(a.inputs[i]).stem().string()) +
                            ".png"
                        : a.output);
    planes.push_back(inDir(a.planes, ".planes.json"));
    labels.push_back(inDir(a.labels, ".labels.txt"));
  }
  OffscreenRenderer::checkDisplay(); // before loading anything: fail fast without X
  if (!a.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out_dir, ec);
    if (ec)
      throw IOError("cannot create output directory '" + a.out_dir + "': " + ec.message());
  }
  checkOutputs(outputs, a.inputs, false);
  if (!several) {
    renderOne(a, a.inputs[0], planes[0], labels[0], outputs[0]);
    return 0;
  }
  return runBatch("render", a.inputs,
                  [&](std::size_t i) { renderOne(a, a.inputs[i], planes[i], labels[i], outputs[i]); });
}

} // namespace

Runner
addRender(CLI::App& sub)
{
  auto a = std::make_shared<RenderArgs>();
  const RenderOptions defaults;
  sub.footer("Points are coloured by label when --labels or --planes is given (with --planes alone each point\n"
             "takes the nearest plane within 5 cm whose rectangle, grown by 5 cm, contains it), else by height.\n"
             "Planes are translucent polygons in their label's colour; floor and ceiling planes also get their\n"
             "bounding box. Cylinders and cuboids of `extract --shapes` in --planes are drawn the same way.\n"
             "VTK here renders through X: without a display run `xvfb-run -a roomscan render ...`.");
  sub.add_option("inputs", a->inputs, "PCD files (several need --out-dir)")->required();
  sub.add_option("--planes", a->planes,
                 "PLANES.json from `roomscan extract`: draw these planes (several inputs: the directory of `extract "
                 "--out-dir`, DIR/<name>.planes.json per input)");
  sub
    .add_option("--up", a->up,
                "Up of the cloud for the views and the height colours: auto (the up in --planes that `extract "
                "--classify` was sure of, else the PCD's VIEWPOINT orientation when it is not the identity, else "
                "+z) or x,y,z")
    ->default_str("auto");
  sub.add_option("--labels", a->labels,
                 "LABELS.txt, one plane label per point, -1 = none (several inputs: a directory of "
                 "<name>.labels.txt)");
  sub.add_option("-o,--output", a->output, "PNG to write (one input)");
  sub.add_option("--out-dir", a->out_dir, "directory for <input stem>.png of every input");
  sub.add_option("--view", a->view, "camera preset, fitted to the cloud")
    ->check(CLI::IsMember({"iso", "top", "front", "side"}))
    ->capture_default_str();
  sub.add_option("--size", a->size, "picture size WIDTHxHEIGHT [px]")
    ->default_str(std::to_string(defaults.width) + "x" + std::to_string(defaults.height));
  sub
    .add_option("--color", a->color,
                "point colours: label, height, intensity (needs an intensity field) or class (points and planes by "
                "the class `extract --classify` gave their plane)")
    ->check(CLI::IsMember({"label", "height", "intensity", "class"}))
    ->default_str("label with --labels/--planes, else height");
  sub.add_option("--shape", a->shape, "plane polygon: its bounding rectangle or its outline")
    ->check(CLI::IsMember({"rectangle", "outline"}))
    ->capture_default_str();
  sub.add_option("--point-size", a->options.point_size, "point size [px]")->capture_default_str();
  sub.add_option("--opacity", a->options.plane_opacity, "plane polygon opacity [0, 1]")->capture_default_str();
  sub
    .add_option("--fit-fraction", a->options.fit_fraction,
                "fraction of points the camera is fitted to (trims stray far returns)")
    ->capture_default_str();
  return [a] { return run(*a); };
}

#else // built without the renderer (ROOMSCAN_BUILD_RENDER=OFF)

Runner
addRender(CLI::App& sub)
{
  auto inputs = std::make_shared<std::vector<std::string>>();
  sub.allow_extras();
  sub.add_option("inputs", *inputs, "PCD files");
  return []() -> int {
    throw IOError("this roomscan was built without the renderer; configure with -DROOMSCAN_BUILD_RENDER=ON");
  };
}

#endif

} // namespace roomscan::apps
