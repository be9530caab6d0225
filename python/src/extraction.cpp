// SPDX-License-Identifier: BSD-3-Clause
// extract_planes: GridPlaneSegmentation and PlaneClassifier as the tool runs them, on an array or a read Cloud; the
// result with its labels, planes, timing, stats and the document of `roomscan extract --planes`.
#include "bindings.h"
#include "extraction_result.h"

#include <roomscan/cloud_io.h>
#include <roomscan/scan_origin.h>
#include <roomscan/segmentation/auto_up.h>
#include <roomscan/segmentation/grid_plane_params.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>
#include <roomscan/segmentation/planes_document.h>
#include <roomscan/sensor_position.h>
#include <roomscan/up_direction.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>

namespace roomscan::python {

namespace {

using XyzCloud = pcl::PointCloud<pcl::PointXYZ>;

/** What extract_planes was asked for, checked before any work. */
struct ExtractionRequest
{
  GridPlaneParams params;
  bool classify = true;
  bool auto_up = false;                          ///< up as the tool's --up auto finds it
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ(); ///< when !auto_up
};

/** A cloud ready for extraction: its points in a PCL cloud, and where the sensor is to be found. */
struct PreparedCloud
{
  XyzCloud::ConstPtr source; ///< the points, sensor_origin_ as stored (the VIEWPOINT, or the given viewpoint)
  std::optional<Eigen::Vector3f> given;                            ///< a viewpoint given as x, y, z [m]
  std::string viewpoint_text = "auto";                             ///< else "auto" or "file", as --viewpoint
  std::string input;                                               ///< the file name, or "" for an array
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity(); ///< the VIEWPOINT orientation of a file
  const void* input_data = nullptr; ///< where the points were read from (the array's buffer for an array)
  // Set by locateSensor():
  XyzCloud::ConstPtr cloud; ///< source, or a copy of it with sensor_origin_ moved to the sensor
  SensorPosition sensor;
};

/** Runs the extraction (and classification) of prepared on this thread's segmenter, whose buffers a next call on
  * the same thread reuses (as the tool's one segmenter for all its files). Called without the GIL. */
void
extractInto(const PreparedCloud& prepared, const ExtractionRequest& r, ExtractionResult& out)
{
  thread_local GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setParams(r.params);
  seg.setInputCloud(prepared.cloud);
  seg.extract(out.planes);
  seg.setInputCloud(XyzCloud::ConstPtr(new XyzCloud)); // (the cloud is not kept alive by the thread)
  out.timing = seg.getTiming();
  out.stats = seg.getStats();
  out.labels.assign(prepared.cloud->size(), -1);
  for (const auto& pl : out.planes)
    for (const auto i : pl.inliers)
      out.labels[i] = pl.id;
  out.classified = r.classify;
  if (!r.classify)
    return;
  PlaneClassifier classifier;
  classifier.setSensorOrigin(prepared.cloud->sensor_origin_.head<3>());
  classifier.setTiltAxis(tiltAxisOf(prepared.sensor.axis));
  if (!r.auto_up) {
    classifier.setUp(r.up);
    classifier.classify(out.planes);
    out.up_source = "given";
  } else {
    const AutoUpChoice choice = chooseAutoUp(classifier, out.planes, prepared.orientation);
    classifier.classify(out.planes);
    out.up_source = choice.source;
    out.warnings = autoUpWarnings(choice, classifier.getInfo(), "up=(x, y, z)");
  }
  out.info = classifier.getInfo();
}

/** The planes document of `roomscan extract --planes` for r: with the viewpoint, and when classified the up fields
  * and the landmarks, as the tool adds them. */
nlohmann::json
resultDocument(const ExtractionResult& r)
{
  nlohmann::json doc = planesDocument(r.input, r.points, r.params, r.timing, r.stats, r.planes);
  doc["viewpoint"] = {r.sensor.origin.x(), r.sensor.origin.y(), r.sensor.origin.z()};
  doc["viewpoint_source"] = r.sensor.source;
  if (r.classified) {
    addUpFields(r.up_source, r.info, doc);
    doc["landmarks"] = landmarksToJson(r.planes, r.info.up);
  }
  return doc;
}

/** The sensor position as `roomscan extract --viewpoint` resolves it (the scan axis from the rows when organized, for
  * the classifier), and the cloud to extract: the source itself when the sensor is where its origin says, else a copy
  * with the resolved origin. The C++ work of a call before the extraction; runs without the GIL. */
void
locateSensor(PreparedCloud& p)
{
  const Eigen::Vector3f stored = p.source->sensor_origin_.head<3>();
  if (p.given) // (as resolveViewpoint() takes x,y,z text, without the detour through text)
    p.sensor = {*p.given, "given", findScanAxis(*p.source, stored)};
  else
    p.sensor = resolveViewpoint(p.viewpoint_text, *p.source, stored);
  if (p.sensor.origin == stored) {
    p.cloud = p.source;
    return;
  }
  auto moved = std::make_shared<XyzCloud>(*p.source);
  moved->sensor_origin_.head<3>() = p.sensor.origin;
  moved->sensor_origin_[3] = 0.0f;
  p.cloud = moved;
}

/** points itself when it is a float64 array in C order (copied into the PCL cloud with rounding), else as a float32
  * C-order array (itself when it is one). \throws std::invalid_argument for what is no array of numbers */
py::array
inPlaceOrFloat32(const py::handle& points)
{
  if (py::isinstance<py::array>(points)) {
    const auto given = py::reinterpret_borrow<py::array>(points);
    if (given.dtype().is(py::dtype::of<double>()) && (given.flags() & py::array::c_style))
      return given;
  }
  FloatArray converted = FloatArray::ensure(points);
  if (!converted)
    throw std::invalid_argument("points must be an (N, 3) array of numbers, got " +
                                py::str(points.get_type().attr("__name__")).cast<std::string>());
  return std::move(converted);
}

/** An array: points converted (float32 and float64 ones in C order read in place), the sensor at viewpoint (default the
  * origin). */
PreparedCloud
prepareArray(const py::handle& points, const py::handle& viewpoint)
{
  // float32 and float64 arrays in C order are read where they lie; anything else becomes a float32 array first.
  const py::array array = inPlaceOrFloat32(points);
  if (py::isinstance<py::str>(viewpoint))
    throw std::invalid_argument("viewpoint \"" + viewpoint.cast<std::string>() +
                                "\" needs a Cloud from read_pcd (an array has no VIEWPOINT): give x, y, z");
  // This thread's conversion buffer, unless an earlier call still holds it (results keep no cloud).
  thread_local XyzCloud::Ptr buffer;
  if (!buffer || buffer.use_count() > 1)
    buffer = std::make_shared<XyzCloud>();
  const XyzCloud::Ptr cloud = buffer;
  toPclCloud(array, *cloud);
  PreparedCloud p;
  p.input_data = array.data();
  p.given = viewpoint.is_none() ? Eigen::Vector3f::Zero() : toVector3(viewpoint, "viewpoint");
  cloud->sensor_origin_.head<3>() = *p.given;
  p.source = cloud;
  return p;
}

/** A read Cloud, used where it lies; the viewpoint "auto" (default), "file" or x, y, z. */
PreparedCloud
prepareCloud(const CloudData& c, const py::handle& viewpoint)
{
  PreparedCloud p;
  if (py::isinstance<py::str>(viewpoint)) {
    p.viewpoint_text = viewpoint.cast<std::string>();
    if (p.viewpoint_text != "auto" && p.viewpoint_text != "file")
      throw std::invalid_argument("viewpoint must be \"auto\", \"file\" or x, y, z, got \"" + p.viewpoint_text + "\"");
  } else if (!viewpoint.is_none()) {
    p.given = toVector3(viewpoint, "viewpoint");
  }
  p.source = c.points;
  p.input = c.path;
  p.orientation = c.orientation;
  p.input_data = c.points->points.data();
  return p;
}

PreparedCloud
prepare(const py::handle& points, const py::handle& viewpoint)
{
  if (py::isinstance<CloudData>(points))
    return prepareCloud(points.cast<const CloudData&>(), viewpoint);
  return prepareArray(points, viewpoint);
}

ExtractionRequest
makeRequest(const py::dict& params, bool classify, const py::handle& up)
{
  ExtractionRequest r;
  r.params = gridPlaneParamsFromJson(toJsonValue(params)); // (validated: the messages name the field)
  r.classify = classify;
  if (py::isinstance<py::str>(up)) {
    if (up.cast<std::string>() != "auto")
      throw std::invalid_argument("up must be \"auto\" or x, y, z, got \"" + up.cast<std::string>() + "\"");
    r.auto_up = true;
  } else {
    r.up = toVector3(up, "up");
    if (r.up.norm() == 0.0f)
      throw std::invalid_argument("up must not be the zero vector");
  }
  return r;
}

std::shared_ptr<ExtractionResult>
extractPlanes(const py::handle& points, const py::handle& viewpoint, const py::dict& params, bool classify,
              const py::handle& up)
{
  const ExtractionRequest request = makeRequest(params, classify, up);
  PreparedCloud prepared = prepare(points, viewpoint);
  auto r = std::make_shared<ExtractionResult>();
  r->input = prepared.input;
  r->points = prepared.source->size();
  r->params = request.params;
  r->input_address = reinterpret_cast<std::uintptr_t>(prepared.input_data);
  py::gil_scoped_release unlocked;
  locateSensor(prepared);
  r->sensor = prepared.sensor;
  extractInto(prepared, request, *r);
  return r;
}

/** CPU time of the calling thread [ms] (what Python's time.thread_time() reads). */
double
threadCpuMs()
{
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

/** The C++ side of the overhead bench: what extract_planes runs in C++ after converting its input (the sensor's
  * position, the extraction, the classification), runs times, never returning to Python in between.
  * \return (runs, 2): the wall time and the thread's CPU time of each run [ms] */
py::array_t<double>
extractRepeatedly(const py::handle& points, const py::handle& viewpoint, const py::dict& params, bool classify,
                  const py::handle& up, int runs)
{
  const ExtractionRequest request = makeRequest(params, classify, up);
  PreparedCloud prepared = prepare(points, viewpoint);
  std::vector<double> ms; // per run: wall, this thread's CPU time
  {
    py::gil_scoped_release unlocked;
    for (int k = 0; k < runs; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const double cpu0 = threadCpuMs();
      locateSensor(prepared);
      ExtractionResult r;
      extractInto(prepared, request, r);
      const double cpu = threadCpuMs() - cpu0;
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      ms.push_back(cpu);
    }
  }
  return toArray(std::move(ms), {static_cast<py::ssize_t>(runs), 2});
}

/** Plane as a dict: toJson()'s keys (the planes of the tool's document) and its inlier indices. */
py::dict
planeDict(const Plane& pl)
{
  py::dict d = toPython(toJson(pl));
  std::vector<std::int32_t> indices(pl.inliers.begin(), pl.inliers.end());
  d["indices"] = toArray(std::move(indices));
  return d;
}

/** The default of field f as Python shows it: valueText()'s shortest form ("0.2", not the float's 0.200000003), as
  * the tool's --help shows it; the float a caller passes for it becomes the same float again. */
py::object
defaultValue(const GridPlaneParamInfo& f)
{
  const std::string text = valueText(GridPlaneParams{}, f);
  return std::visit(
    [&](auto member) -> py::object {
      using T = std::remove_reference_t<decltype(GridPlaneParams{}.*member)>;
      if constexpr (std::is_same_v<T, bool>)
        return py::bool_(text == "true");
      else if constexpr (std::is_enum_v<T>)
        return py::str(text);
      else if constexpr (std::is_floating_point_v<T>)
        return py::float_(std::stod(text));
      else
        return py::int_(GridPlaneParams{}.*member);
    },
    f.member);
}

/** Every row of the parameter table with its default, for the Python signature and docstring. */
py::list
paramTable()
{
  py::list rows;
  for (const GridPlaneParamInfo& f : gridPlaneParamTable()) {
    py::dict row;
    row["name"] = f.name;
    row["default"] = defaultValue(f);
    row["unit"] = f.unit;
    row["valid"] = f.validText();
    row["help"] = f.help;
    rows.append(row);
  }
  return rows;
}

} // namespace

void
bindExtraction(py::module_& m)
{
  py::class_<ExtractionResult, std::shared_ptr<ExtractionResult>>(m, "_ExtractionResult")
    .def_property_readonly("labels",
                           [](py::object self) {
                             const auto& r = self.cast<const ExtractionResult&>();
                             return py::array_t<int>(static_cast<py::ssize_t>(r.labels.size()), r.labels.data(), self);
                           })
    .def_property_readonly("plane_dicts",
                           [](const ExtractionResult& r) {
                             py::list planes;
                             for (const auto& pl : r.planes)
                               planes.append(planeDict(pl));
                             return planes;
                           })
    .def_property_readonly("plane_count", [](const ExtractionResult& r) { return r.planes.size(); })
    .def("document", [](const ExtractionResult& r) { return toPython(resultDocument(r)); })
    .def("document_text", [](const ExtractionResult& r) { return resultDocument(r).dump(1) + "\n"; })
    .def("summary",
         [](const ExtractionResult& r) {
           // timing, stats and parameters, without the planes' lists
           nlohmann::json doc = planesDocument(r.input, r.points, r.params, r.timing, r.stats, {});
           return toPython(doc);
         })
    .def_readonly("input", &ExtractionResult::input)
    .def_property_readonly("viewpoint",
                           [](const ExtractionResult& r) {
                             const auto& o = r.sensor.origin;
                             return toArray(std::vector<float>{o.x(), o.y(), o.z()});
                           })
    .def_property_readonly("viewpoint_source", [](const ExtractionResult& r) { return r.sensor.source; })
    .def_property_readonly("up",
                           [](const ExtractionResult& r) -> py::object {
                             if (!r.classified)
                               return py::none();
                             const auto& u = r.info.up;
                             return toArray(std::vector<float>{u.x(), u.y(), u.z()});
                           })
    .def_property_readonly("warnings",
                           [](const ExtractionResult& r) {
                             py::list texts;
                             for (const auto& w : r.warnings)
                               texts.append(w);
                             return texts;
                           })
    .def_readonly("_input_address", &ExtractionResult::input_address);
  m.def("_extract_planes", &extractPlanes, py::arg("points"), py::arg("viewpoint"), py::arg("params"),
        py::arg("classify"), py::arg("up"));
  m.def("_extract_repeatedly", &extractRepeatedly, py::arg("points"), py::arg("viewpoint"), py::arg("params"),
        py::arg("classify"), py::arg("up"), py::arg("runs"));
  m.def("_param_table", &paramTable);
}

} // namespace roomscan::python
