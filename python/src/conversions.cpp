// SPDX-License-Identifier: BSD-3-Clause
// Numpy arrays to PCL clouds and back, JSON to Python and back.
#include "bindings.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace roomscan::python {

namespace {

std::string
rowText(const float* p)
{
  char text[96];
  std::snprintf(text, sizeof(text), "(%g, %g, %g)", static_cast<double>(p[0]), static_cast<double>(p[1]),
                static_cast<double>(p[2]));
  return text;
}

/** Refuses row i unless it is all NaN (a missing return). \throws std::invalid_argument naming the row */
void
requireMissing(const float* p, std::size_t i, const char* name)
{
  const int nan = std::isnan(p[0]) + std::isnan(p[1]) + std::isnan(p[2]);
  if (nan == 3)
    return;
  throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) + "] = " + rowText(p) +
                              (nan == 0 ? " holds an infinity" : " is partly NaN") +
                              ": a point must be finite, or all NaN for a missing return");
}

/** Copies n rows of x y z (float or double, rounded to float) into cloud; \return how many are finite.
  * \throws std::invalid_argument for a bad row */
template<typename T>
std::size_t
copyRows(const T* xyz, std::size_t n, pcl::PointCloud<pcl::PointXYZ>& cloud, const char* name)
{
  std::size_t finite = 0;
  pcl::PointXYZ* out = cloud.points.data();
  for (std::size_t i = 0; i < n; ++i) {
    const T* p = xyz + 3 * i;
    out[i].x = static_cast<float>(p[0]);
    out[i].y = static_cast<float>(p[1]);
    out[i].z = static_cast<float>(p[2]);
    // x * 0 is 0 for a finite x and NaN for NaN and the infinities: one test for the common row.
    if (out[i].x * 0.0f + out[i].y * 0.0f + out[i].z * 0.0f == 0.0f)
      ++finite;
    else
      requireMissing(out[i].data, i, name);
  }
  return finite;
}

} // namespace

std::vector<int>
toLabels(const py::handle& labels, const char* name)
{
  const auto array = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(labels);
  if (!array || array.ndim() != 1)
    throw std::invalid_argument(std::string(name) + " must be a 1-D array of integer labels (-1 = none)");
  return std::vector<int>(array.data(), array.data() + array.size());
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
toPclCloud(const FloatArray& points, const char* name)
{
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  toPclCloud(points, *cloud, name);
  return cloud;
}

void
toPclCloud(const FloatArray& points, pcl::PointCloud<pcl::PointXYZ>& cloud, const char* name)
{
  toPclCloud(static_cast<const py::array&>(points), cloud, name);
}

void
toPclCloud(const py::array& points, pcl::PointCloud<pcl::PointXYZ>& cloud, const char* name)
{
  if (!points)
    throw std::invalid_argument(std::string(name) + " must be an (N, 3) array of numbers");
  const py::ssize_t ndim = points.ndim();
  if (!((ndim == 2 || ndim == 3) && points.shape(ndim - 1) == 3)) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < ndim; ++k)
      shape += (k ? ", " : "") + std::to_string(points.shape(k));
    throw std::invalid_argument(std::string(name) + " must have shape (N, 3) or (height, width, 3), got " + shape +
                                (ndim == 1 ? ",)" : ")"));
  }
  const auto n = static_cast<std::size_t>(points.size() / 3);
  if (n == 0)
    throw std::invalid_argument(std::string(name) + " is empty: give at least one point");
  const bool is_double = points.dtype().is(py::dtype::of<double>());
  if (!(is_double || points.dtype().is(py::dtype::of<float>())) || !(points.flags() & py::array::c_style))
    throw std::invalid_argument(std::string(name) + " must be float32 or float64 in C order here");
  if (ndim == 3)
    cloud.resize(static_cast<pcl::uindex_t>(points.shape(1)), static_cast<pcl::uindex_t>(points.shape(0)));
  else
    cloud.resize(n);
  cloud.sensor_origin_ = Eigen::Vector4f::Zero();
  cloud.sensor_orientation_ = Eigen::Quaternionf::Identity();
  std::size_t finite = 0;
  {
    py::gil_scoped_release unlocked; // (the array stays alive: the caller holds it)
    if (is_double)
      finite = copyRows(static_cast<const double*>(points.data()), n, cloud, name);
    else
      finite = copyRows(static_cast<const float*>(points.data()), n, cloud, name);
  }
  if (finite == 0)
    throw std::invalid_argument(std::string(name) + " has no finite point: all " + std::to_string(n) + " rows are NaN");
  cloud.is_dense = finite == n;
}

py::array_t<float>
xyzArray(const pcl::PointCloud<pcl::PointXYZ>& cloud, bool organized)
{
  std::vector<float> xyz(3 * cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    Eigen::Map<Eigen::Vector3f>(xyz.data() + 3 * i) = cloud.points[i].getVector3fMap();
  if (organized && cloud.height > 1)
    return toArray(std::move(xyz), {static_cast<py::ssize_t>(cloud.height), static_cast<py::ssize_t>(cloud.width), 3});
  return toArray(std::move(xyz), {static_cast<py::ssize_t>(cloud.size()), 3});
}

py::object
toPython(const nlohmann::json& j)
{
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [key, value] : j.items())
        d[py::str(key)] = toPython(value);
      return std::move(d);
    }
    case nlohmann::json::value_t::array: {
      py::list l(j.size());
      for (std::size_t k = 0; k < j.size(); ++k)
        l[k] = toPython(j[k]);
      return std::move(l);
    }
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    default:
      return py::none();
  }
}

nlohmann::json
toJsonValue(const py::handle& value)
{
  if (value.is_none())
    return nullptr;
  if (py::isinstance<py::bool_>(value))
    return value.cast<bool>();
  if (py::isinstance<py::int_>(value))
    return value.cast<std::int64_t>();
  if (py::isinstance<py::float_>(value))
    return value.cast<double>();
  if (py::isinstance<py::str>(value))
    return value.cast<std::string>();
  if (py::hasattr(value, "item") && py::hasattr(value, "dtype") && py::len(value.attr("shape")) == 0)
    return toJsonValue(value.attr("item")()); // a numpy scalar
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [key, item] : value.cast<py::dict>())
      j[py::str(key).cast<std::string>()] = toJsonValue(item);
    return j;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& item : value)
      j.push_back(toJsonValue(item));
    return j;
  }
  throw std::invalid_argument("cannot take a value of type " +
                              py::str(value.get_type().attr("__name__")).cast<std::string>() +
                              " (give numbers, bools or names)");
}

Eigen::Vector3f
toVector3(const py::handle& value, const char* what)
{
  const FloatArray a = FloatArray::ensure(value); // (null, with the error cleared, when it is no array of numbers)
  if (!a || a.size() != 3 || a.ndim() != 1)
    throw std::invalid_argument(std::string(what) + " must be three numbers (x, y, z), got " +
                                py::repr(value).cast<std::string>());
  const Eigen::Vector3f v(a.at(0), a.at(1), a.at(2));
  if (!v.allFinite())
    throw std::invalid_argument(std::string(what) + " must be finite, got " + py::repr(value).cast<std::string>());
  return v;
}

Eigen::Isometry3d
toIsometry(const py::handle& value, const char* what)
{
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw std::invalid_argument(std::string(what) + " must be a 4 x 4 matrix");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      m(r, c) = a.at(r, c);
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  if (!m.allFinite() || !(rotation.transpose() * rotation).isApprox(Eigen::Matrix3d::Identity(), 1e-4) ||
      rotation.determinant() < 0 || !m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
    throw std::invalid_argument(std::string(what) +
                                " must be a rigid motion: an orthonormal rotation, a translation, last row 0 0 0 1");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation;
  pose.translation() = m.topRightCorner<3, 1>();
  return pose;
}

py::array_t<double>
poseArray(const Eigen::Isometry3d& pose)
{
  std::vector<double> values;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      values.push_back(pose.matrix()(r, c));
  return toArray(std::move(values), {4, 4});
}

} // namespace roomscan::python
