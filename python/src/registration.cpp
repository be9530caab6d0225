// SPDX-License-Identifier: BSD-3-Clause
// register: registerPlanes() on the planes of two extractions, as `roomscan register` runs it.
#include "bindings.h"
#include "extraction_result.h"

#include <roomscan/registration/plane_registration.h>

#include <optional>
#include <stdexcept>

namespace roomscan::python {

namespace {

template<int Rows, int Cols>
py::array_t<double>
matrixArray(const Eigen::Matrix<double, Rows, Cols>& m)
{
  std::vector<double> values(static_cast<std::size_t>(Rows * Cols));
  for (int r = 0; r < Rows; ++r)
    for (int c = 0; c < Cols; ++c)
      values[static_cast<std::size_t>(r * Cols + c)] = m(r, c);
  return toArray(std::move(values), {Rows, Cols});
}

py::array_t<double>
directionsArray(const std::vector<Eigen::Vector3d>& directions)
{
  std::vector<double> values;
  for (const auto& d : directions)
    values.insert(values.end(), {d.x(), d.y(), d.z()});
  return toArray(std::move(values), {static_cast<py::ssize_t>(directions.size()), 3});
}

py::dict
resultDict(const PlaneRegistrationResult& r)
{
  py::dict d;
  d["pose"] = poseArray(r.pose);
  d["covariance"] = matrixArray<6, 6>(r.covariance);
  py::list matched;
  for (const auto& [source, target] : r.matched)
    matched.append(py::make_tuple(source, target));
  d["matched"] = matched;
  d["unconstrained_translation"] = directionsArray(r.unconstrained_translation);
  d["unconstrained_rotation"] = directionsArray(r.unconstrained_rotation);
  d["converged"] = r.converged;
  d["reason"] = r.reason;
  d["hypotheses"] = r.hypotheses;
  d["rotations"] = r.rotations;
  d["score"] = r.score;
  d["explained"] = r.explained;
  d["rms"] = r.rms;
  return d;
}

/** The source sweep's pose in the target's frame from their planes; up and max_tilt_deg as `roomscan register`'s. */
py::dict
registerSweeps(const ExtractionResult& source, const ExtractionResult& target, const py::handle& guess,
               const py::handle& up, double max_tilt_deg)
{
  PlaneRegistrationParams params;
  const Eigen::Vector3f up_vector = toVector3(up, "up");
  if (up_vector.norm() == 0.0f)
    throw std::invalid_argument("up must not be the zero vector");
  params.up = up_vector.cast<double>().normalized();
  params.max_tilt_deg = max_tilt_deg;
  params.validate();
  std::optional<Eigen::Isometry3d> prior;
  if (!guess.is_none())
    prior = toIsometry(guess, "guess (the source pose in the target frame)");
  PlaneRegistrationResult r;
  {
    py::gil_scoped_release unlocked;
    r = registerPlanes(source.planes, target.planes, params, prior);
  }
  return resultDict(r);
}

} // namespace

void
bindRegistration(py::module_& m)
{
  m.def("_register", &registerSweeps, py::arg("source"), py::arg("target"), py::arg("guess"), py::arg("up"),
        py::arg("max_tilt_deg"));
}

} // namespace roomscan::python
