// SPDX-License-Identifier: BSD-3-Clause
// segcomp: Hoover et al.'s SegComp scores of predicted plane labels against ground-truth labels.
#include "bindings.h"

#include <roomscan/segmentation/segcomp.h>

#include <pybind11/stl.h>

#include <stdexcept>

namespace roomscan::python {

namespace {

py::dict
resultDict(const SegComp::Result& r)
{
  py::dict d;
  d["tolerance"] = r.tolerance;
  d["ground_truth_regions"] = r.ground_truth_regions;
  d["detected_regions"] = r.detected_regions;
  py::list correct;
  for (const auto& c : r.correct)
    correct.append(py::dict(py::arg("ground_truth") = c.ground_truth, py::arg("detected") = c.detected,
                            py::arg("overlap") = c.overlap, py::arg("angle_deg") = c.angle_deg));
  d["correct"] = correct;
  py::list over, under;
  for (const auto& o : r.over)
    over.append(py::dict(py::arg("ground_truth") = o.ground_truth, py::arg("detected") = o.detected));
  for (const auto& u : r.under)
    under.append(py::dict(py::arg("ground_truth") = u.ground_truth, py::arg("detected") = u.detected));
  d["over_segmented"] = over;
  d["under_segmented"] = under;
  d["missed"] = r.missed;
  d["noise"] = r.noise;
  d["dont_care"] = r.dont_care;
  d["precision"] = r.precision;
  d["recall"] = r.recall;
  d["f1"] = r.f1;
  d["mean_angle_deg"] = r.mean_angle_deg;
  d["angle_pairs"] = r.angle_pairs;
  return d;
}

/** Scores labels against truth; with points, also the mean angle between the PCA normals of correct pairs. */
py::dict
segcomp(const py::handle& labels, const py::handle& truth, double tolerance, const py::handle& points)
{
  SegComp::Params params;
  params.tolerance = tolerance;
  const SegComp scorer(params);
  const std::vector<int> predicted = toLabels(labels, "labels"), ground_truth = toLabels(truth, "truth");
  if (predicted.size() != ground_truth.size())
    throw std::invalid_argument("labels and truth differ in length: " + std::to_string(predicted.size()) + " and " +
                                std::to_string(ground_truth.size()));
  if (points.is_none()) {
    py::gil_scoped_release unlocked;
    const SegComp::Result r = scorer.compare(predicted, ground_truth);
    py::gil_scoped_acquire locked;
    return resultDict(r);
  }
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud;
  if (py::isinstance<CloudData>(points))
    cloud = points.cast<const CloudData&>().points;
  else
    cloud = toPclCloud(FloatArray::ensure(points), "points");
  py::gil_scoped_release unlocked;
  const SegComp::Result r = scorer.compare(*cloud, predicted, ground_truth);
  py::gil_scoped_acquire locked;
  return resultDict(r);
}

} // namespace

void
bindSegcomp(py::module_& m)
{
  m.def("_segcomp", &segcomp, py::arg("labels"), py::arg("truth"), py::arg("tolerance"), py::arg("points"));
}

} // namespace roomscan::python
