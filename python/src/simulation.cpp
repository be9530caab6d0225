// SPDX-License-Identifier: BSD-3-Clause
// simulate: one sweep of the virtual tilting scanner in a built-in or given scene, with its ground truth.
#include "bindings.h"

#include <roomscan/cloud_io.h>
#include <roomscan/sim/scene.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <pcl/conversions.h>

#include <stdexcept>

namespace roomscan::python {

namespace {

py::dict
truthPlaneDict(const GroundTruthPlane& g)
{
  py::dict d;
  d["id"] = g.id;
  d["name"] = g.name;
  d["class"] = toString(g.label);
  d["normal"] = toArray(std::vector<float>{g.normal.x(), g.normal.y(), g.normal.z()});
  d["d"] = g.d;
  d["points"] = g.points;
  d["cells"] = g.cells;
  d["significant"] = g.significant;
  return d;
}

/** The sweep as read_pcd() would read the PCD `roomscan simulate -o` writes: every PointScan field, x, y, z with
  * the VIEWPOINT; and its ground truth (face id per point, -1 none; the planar faces hit). */
py::tuple
simulate(const std::string& scene_name, std::uint64_t seed, double noise, const py::handle& pose,
         const std::string& scanner, double tilt_min_deg, double tilt_max_deg, int threads)
{
  VirtualTiltScanner::Params params;
  params.scanner = ScannerModel::preset(scanner);
  params.seed = seed;
  params.noise_sigma = noise;
  params.tilt_min_deg = tilt_min_deg;
  params.tilt_max_deg = tilt_max_deg;
  params.threads = threads;
  if (!pose.is_none()) {
    const FloatArray p = FloatArray::ensure(pose);
    if (!p || p.ndim() != 1 || p.size() != 4)
      throw std::invalid_argument("pose must be (x, y, z, yaw) [m, m, m, deg], got " +
                                  py::repr(pose).cast<std::string>());
    params.position = Eigen::Vector3d(p.at(0), p.at(1), p.at(2));
    params.yaw_deg = p.at(3);
  }
  params.validate();
  auto c = std::make_shared<CloudData>();
  c->points = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::vector<int> labels;
  std::vector<GroundTruthPlane> planes;
  {
    py::gil_scoped_release unlocked;
    const Scene scene = Scene::load(scene_name);
    const VirtualTiltScanner sim(scene, params);
    const std::vector<SimulatedSweep> sweeps = sim.simulate(1);
    const SimulatedSweep& s = sweeps.at(0);
    sim.groundTruth(s, labels, planes);
    pcl::toPCLPointCloud2(s.cloud, c->blob);
    c->origin = s.cloud.sensor_origin_;
    c->orientation = s.cloud.sensor_orientation_;
    blobToXYZ(c->blob, *c->points); // (as read_pcd() reads the saved sweep)
    c->points->sensor_origin_ = c->origin;
    c->points->sensor_orientation_ = c->orientation;
  }
  py::list truth_planes;
  for (const auto& g : planes)
    truth_planes.append(truthPlaneDict(g));
  return py::make_tuple(c, toArray(std::move(labels)), truth_planes);
}

} // namespace

void
bindSimulation(py::module_& m)
{
  m.def("_simulate", &simulate, py::arg("scene"), py::arg("seed"), py::arg("noise"), py::arg("pose"),
        py::arg("scanner"), py::arg("tilt_min_deg"), py::arg("tilt_max_deg"), py::arg("threads"));
}

} // namespace roomscan::python
