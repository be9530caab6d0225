// SPDX-License-Identifier: BSD-3-Clause
// PlaneMap: plane landmarks fused sweep after sweep, poses and planes optimized together on revisits.
#include "bindings.h"

#include <roomscan/mapping/plane_map.h>
#include <roomscan/segmentation/grid_plane_params.h>

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace roomscan::python {

namespace {

/** A 4 x 4 rigid motion, or none. \throws std::invalid_argument */
std::optional<Eigen::Isometry3d>
toGuess(const py::handle& value)
{
  if (value.is_none())
    return std::nullopt;
  return toIsometry(value, "guess (the sweep's pose in the map frame)");
}

py::dict
sweepResultDict(PlaneMapSweepResult&& r)
{
  py::dict d;
  d["sweep"] = r.sweep;
  d["converged"] = r.converged;
  d["reason"] = r.reason;
  d["pose"] = poseArray(r.pose);
  d["labels"] = toArray(std::move(r.labels));
  if (!r.cylinder_labels.empty()) // (shapes=True)
    d["cylinder_labels"] = toArray(std::move(r.cylinder_labels));
  d["planes"] = r.planes;
  d["joined"] = r.joined;
  d["created"] = r.created;
  d["merged"] = r.merged;
  d["optimized"] = r.optimized;
  d["timing_ms"] =
    py::dict(py::arg("extract") = r.extract_ms, py::arg("register") = r.register_ms, py::arg("update") = r.update_ms);
  return d;
}

/** A sweep as the tool's `map` takes a file: its points, the sensor at its VIEWPOINT (arrays: at viewpoint). */
py::dict
addSweep(PlaneMap& map, const py::handle& points, const py::handle& viewpoint, const py::handle& guess)
{
  const std::optional<Eigen::Isometry3d> prior = toGuess(guess);
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud;
  if (py::isinstance<CloudData>(points) && viewpoint.is_none()) {
    cloud = points.cast<const CloudData&>().points;
  } else {
    pcl::PointCloud<pcl::PointXYZ>::Ptr converted;
    if (py::isinstance<CloudData>(points))
      converted = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(*points.cast<const CloudData&>().points);
    else
      converted = toPclCloud(FloatArray::ensure(points));
    if (!viewpoint.is_none())
      converted->sensor_origin_.head<3>() = toVector3(viewpoint, "viewpoint");
    cloud = converted;
  }
  PlaneMapSweepResult r;
  {
    py::gil_scoped_release unlocked;
    r = map.addSweep(*cloud, prior);
  }
  return sweepResultDict(std::move(r));
}

/** PlaneMap::finalLabels of a sweep's points (a Cloud or an array, its sensor frame) and add_sweep()'s labels. */
py::array_t<int>
finalLabels(const PlaneMap& map, const py::handle& points, const py::handle& labels, int sweep)
{
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud =
    py::isinstance<CloudData>(points) ? points.cast<const CloudData&>().points : toPclCloud(FloatArray::ensure(points));
  const std::vector<int> ids = toLabels(labels, "labels");
  std::vector<int> out;
  {
    py::gil_scoped_release unlocked;
    out = map.finalLabels(*cloud, ids, sweep);
  }
  return toArray(std::move(out));
}

py::list
posesList(const PlaneMap& map)
{
  py::list poses;
  for (const MapPose& p : map.getPoses())
    poses.append(py::dict(py::arg("sweep") = p.sweep, py::arg("pose") = poseArray(p.pose)));
  return poses;
}

/** The map's parameters with the extraction keywords of extract_planes over its defaults (hull outlines); the
  * rest as `roomscan map` runs it. \throws std::invalid_argument naming a bad field */
PlaneMapParams
mapParams(const py::dict& extraction, bool shapes, const py::handle& up)
{
  PlaneMapParams params;
  params.extraction = gridPlaneParamsFromJson(toJsonValue(extraction), PlaneMapParams::defaultExtraction());
  params.shapes = shapes;
  if (!up.is_none())
    params.cylinders.up = toVector3(up, "up");
  params.validate();
  return params;
}

} // namespace

void
bindMapping(py::module_& m)
{
  py::class_<PlaneMap, std::shared_ptr<PlaneMap>>(m, "_PlaneMap")
    .def(py::init([](const py::dict& extraction, bool shapes, const py::handle& up) {
           return std::make_shared<PlaneMap>(mapParams(extraction, shapes, up));
         }),
         py::arg("extraction"), py::arg("shapes"), py::arg("up"))
    .def("add_sweep", &addSweep, py::arg("points"), py::arg("viewpoint"), py::arg("guess"))
    .def(
      "classify",
      [](PlaneMap& map, const py::handle& up) {
        if (py::isinstance<py::str>(up)) {
          if (up.cast<std::string>() != "auto")
            throw std::invalid_argument("up must be \"auto\" or x, y, z, got \"" + up.cast<std::string>() + "\"");
          map.classify(Eigen::Vector3f::UnitZ(), true);
        } else {
          map.classify(toVector3(up, "up"), false);
        }
      },
      py::arg("up"))
    .def_property_readonly("poses", &posesList)
    .def("document", [](const PlaneMap& map) { return toPython(map.toJson()); })
    .def("resolve", &PlaneMap::resolve, py::arg("id"))
    .def("final_labels", &finalLabels, py::arg("points"), py::arg("labels"), py::arg("sweep"))
    .def("save", &PlaneMap::save, py::arg("path"))
    .def_static(
      "load",
      [](const std::string& path, const py::dict& extraction, bool shapes, const py::handle& up) {
        return std::make_shared<PlaneMap>(PlaneMap::load(path, mapParams(extraction, shapes, up)));
      },
      py::arg("path"), py::arg("extraction"), py::arg("shapes"), py::arg("up"));
}

} // namespace roomscan::python
