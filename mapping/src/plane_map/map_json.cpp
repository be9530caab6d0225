// SPDX-License-Identifier: BSD-3-Clause
#include "map_json.h"

#include "fusion.h"

#include <roomscan/exceptions.h>

#include <cmath>
#include <sstream>
#include <string>

namespace roomscan {
namespace plane_map {

namespace {

template<typename Derived>
nlohmann::json
matrixToJson(const Eigen::MatrixBase<Derived>& m)
{
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j)
      row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json
vec(const Eigen::Vector3d& v)
{
  return {v.x(), v.y(), v.z()};
}

const nlohmann::json&
field(const nlohmann::json& j, const char* name, const std::string& where)
{
  if (!j.is_object() || !j.contains(name))
    throw DataError(where + ": missing '" + name + "'");
  return j.at(name);
}

const nlohmann::json&
nonEmptyList(const nlohmann::json& j, const char* name, const std::string& where)
{
  const nlohmann::json& x = field(j, name, where);
  if (!x.is_array() || x.empty())
    throw DataError(where + ": '" + name + "' must be a non-empty list");
  return x;
}

double
number(const nlohmann::json& j, const char* name, const std::string& where)
{
  const nlohmann::json& x = field(j, name, where);
  if (!x.is_number())
    throw DataError(where + ": '" + name + "' must be a number");
  return x.get<double>();
}

Eigen::Vector3d
vector3(const nlohmann::json& j, const char* name, const std::string& where)
{
  const nlohmann::json& x = field(j, name, where);
  if (!x.is_array() || x.size() != 3 || !x[0].is_number() || !x[1].is_number() || !x[2].is_number())
    throw DataError(where + ": '" + name + "' must be 3 numbers");
  return {x[0].get<double>(), x[1].get<double>(), x[2].get<double>()};
}

template<int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols>
matrix(const nlohmann::json& j, const char* name, const std::string& where)
{
  const nlohmann::json& x = field(j, name, where);
  Eigen::Matrix<double, Rows, Cols> m;
  const std::string bad =
    where + ": '" + name + "' must be " + std::to_string(Rows) + " rows of " + std::to_string(Cols) + " numbers";
  if (!x.is_array() || x.size() != Rows)
    throw DataError(bad);
  for (int r = 0; r < Rows; ++r) {
    if (!x[r].is_array() || x[r].size() != Cols)
      throw DataError(bad);
    for (int c = 0; c < Cols; ++c) {
      if (!x[r][c].is_number())
        throw DataError(bad);
      m(r, c) = x[r][c].get<double>();
    }
  }
  return m;
}

std::vector<Eigen::Vector3d>
points(const nlohmann::json& j, const char* name, const std::string& where)
{
  const nlohmann::json& x = field(j, name, where);
  if (!x.is_array())
    throw DataError(where + ": '" + name + "' must be a list of points");
  std::vector<Eigen::Vector3d> out;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const nlohmann::json point = {{"p", x[k]}};
    out.push_back(vector3(point, "p", where + " " + name + "[" + std::to_string(k) + "]"));
  }
  return out;
}

nlohmann::json
pointsToJson(const std::vector<Eigen::Vector3d>& pts)
{
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : pts)
    out.push_back(vec(p));
  return out;
}

/** Points in whole millimetres as one string "x y z x y z ...": the face points of a map are tens of thousands,
  * and a JSON array puts every number on a line of its own. */
nlohmann::json
millimetresToJson(const std::vector<Eigen::Vector3d>& pts)
{
  std::string text;
  text.reserve(pts.size() * 18);
  for (const auto& p : pts)
    for (int k = 0; k < 3; ++k) {
      if (!text.empty())
        text += ' ';
      text += std::to_string(static_cast<long long>(std::llround(p[k] * 1000.0)));
    }
  return text;
}

std::vector<Eigen::Vector3d>
millimetresFromJson(const nlohmann::json& j, const std::string& where)
{
  if (!j.is_string())
    throw DataError(where + ": must be a string of whole millimetres, x y z per point");
  std::istringstream in(j.get<std::string>());
  std::vector<Eigen::Vector3d> out;
  long long x = 0, y = 0, z = 0;
  while (in >> x) {
    if (!(in >> y >> z))
      throw DataError(where + ": " + std::to_string(3 * out.size() + 1) +
                      " or more numbers, not a whole number of x y z triples");
    out.emplace_back(x / 1000.0, y / 1000.0, z / 1000.0);
  }
  if (!in.eof())
    throw DataError(where + ": not a whole number of millimetres after point " + std::to_string(out.size()));
  return out;
}

nlohmann::json
observationToJson(const MapObservation& o)
{
  nlohmann::json j = {{"sweep", o.sweep},
                      {"plane", o.plane},
                      {"points", o.points},
                      {"sigma", o.sigma},
                      {"normal", vec(o.normal)},
                      {"d", o.d},
                      {"area", o.area},
                      {"centroid", vec(o.centroid)},
                      {"scatter", matrixToJson(o.scatter)},
                      {"outline", pointsToJson(o.outline)}};
  if (!o.face_points.empty())
    j["face_points_mm"] = millimetresToJson(o.face_points);
  return j;
}

MapObservation
observationFromJson(const nlohmann::json& j, const std::string& where)
{
  MapObservation o;
  o.sweep = static_cast<int>(number(j, "sweep", where));
  o.plane = static_cast<int>(number(j, "plane", where));
  o.points = number(j, "points", where);
  o.sigma = number(j, "sigma", where);
  if (!(o.sigma > 0) || !(o.points > 0))
    throw DataError(where + ": 'sigma' and 'points' must be > 0");
  o.normal = vector3(j, "normal", where);
  o.d = number(j, "d", where);
  o.area = number(j, "area", where);
  o.centroid = vector3(j, "centroid", where);
  o.scatter = matrix<3, 3>(j, "scatter", where);
  o.outline = points(j, "outline", where);
  if (j.contains("face_points_mm")) // (maps without shapes, and those written before, have none)
    o.face_points = millimetresFromJson(j.at("face_points_mm"), where + " face_points_mm");
  return o;
}

} // namespace

nlohmann::json
planeToJson(const MapPlane& p)
{
  nlohmann::json observations = nlohmann::json::array();
  for (const auto& o : p.observations)
    observations.push_back(observationToJson(o));
  // The fields of roomscan::toJson(Plane) the map has no own form for, so that the planes files readers
  // (loadPlanesFile: roomscan render --planes, eval) read map.json too; derived, never read back here.
  const Plane plane = toPlane(p);
  const nlohmann::json rect_min = {plane.rect_min.x(), plane.rect_min.y()};
  const nlohmann::json rect_max = {plane.rect_max.x(), plane.rect_max.y()};
  const nlohmann::json box = {{"min", vec(plane.box_min.cast<double>())}, {"max", vec(plane.box_max.cast<double>())}};
  return {{"id", p.id},
          {"rms", plane.rms},
          {"rect_min", rect_min},
          {"rect_max", rect_max},
          {"box", box},
          {"normal", vec(p.normal)},
          {"d", p.d},
          {"covariance", matrixToJson(p.covariance)},
          {"centroid", vec(p.centroid)},
          {"u", vec(p.u)},
          {"v", vec(p.v)},
          {"eigenvalues", vec(p.eigenvalues)},
          {"area", p.area},
          {"points", p.points},
          {"outline", pointsToJson(p.outline)},
          {"sweeps", p.sweeps},
          {"class", toString(p.label)},
          {"class_confidence", p.label_confidence},
          {"observations", observations}};
}

MapPlane
planeFromJson(const nlohmann::json& j, const std::string& where)
{
  MapPlane p;
  p.id = static_cast<int>(number(j, "id", where));
  const std::string at = where + " (plane " + std::to_string(p.id) + ")";
  p.normal = vector3(j, "normal", at);
  p.d = number(j, "d", at);
  p.covariance = matrix<3, 3>(j, "covariance", at);
  p.centroid = vector3(j, "centroid", at);
  p.u = vector3(j, "u", at);
  p.v = vector3(j, "v", at);
  p.eigenvalues = vector3(j, "eigenvalues", at);
  p.area = number(j, "area", at);
  p.points = number(j, "points", at);
  p.outline = points(j, "outline", at);
  const nlohmann::json& sweeps = field(j, "sweeps", at);
  if (!sweeps.is_array())
    throw DataError(at + ": 'sweeps' must be a list of sweep indices");
  for (const auto& s : sweeps)
    p.sweeps.push_back(s.get<int>());
  const nlohmann::json& label = field(j, "class", at);
  try {
    p.label = planeClassFromString(label.get<std::string>());
  } catch (const std::exception& e) {
    throw DataError(at + ": 'class': " + e.what());
  }
  p.label_confidence = static_cast<float>(number(j, "class_confidence", at));
  const nlohmann::json& observations = nonEmptyList(j, "observations", at);
  for (std::size_t k = 0; k < observations.size(); ++k)
    p.observations.push_back(observationFromJson(observations[k], at + " observation " + std::to_string(k)));
  return p;
}

nlohmann::json
cylinderToJson(const MapCylinder& c)
{
  nlohmann::json observations = nlohmann::json::array();
  for (const auto& o : c.observations)
    observations.push_back({{"sweep", o.sweep},
                            {"axis_point", vec(o.axis_point)},
                            {"axis", vec(o.axis)},
                            {"radius", o.radius},
                            {"extent", {o.extent.x(), o.extent.y()}},
                            {"points", o.points},
                            {"rms", o.rms}});
  return {{"id", c.id},
          {"axis_point", vec(c.axis_point)},
          {"axis", vec(c.axis)},
          {"radius", c.radius},
          {"extent", {c.extent.x(), c.extent.y()}},
          {"points", c.points},
          {"sweeps", c.sweeps},
          {"observations", observations}};
}

MapCylinder
cylinderFromJson(const nlohmann::json& j, const std::string& where)
{
  MapCylinder c;
  c.id = static_cast<int>(number(j, "id", where));
  const std::string at = where + " (cylinder " + std::to_string(c.id) + ")";
  const nlohmann::json& observations = nonEmptyList(j, "observations", at);
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const nlohmann::json& o = observations[k];
    const std::string in = at + " observation " + std::to_string(k);
    MapCylinderObservation m;
    m.sweep = static_cast<int>(number(o, "sweep", in));
    m.axis_point = vector3(o, "axis_point", in);
    m.axis = vector3(o, "axis", in);
    m.radius = number(o, "radius", in);
    const nlohmann::json& extent = field(o, "extent", in);
    if (!extent.is_array() || extent.size() != 2 || !extent[0].is_number() || !extent[1].is_number())
      throw DataError(in + ": 'extent' must be 2 numbers");
    m.extent = {extent[0].get<double>(), extent[1].get<double>()};
    m.points = static_cast<int>(number(o, "points", in));
    m.rms = number(o, "rms", in);
    if (!(m.radius > 0) || !(m.axis.norm() > 0.5))
      throw DataError(in + ": 'radius' must be > 0 and 'axis' a unit vector");
    c.observations.push_back(m);
  }
  return c;
}

nlohmann::json
poseToJson(const MapPose& pose)
{
  const Eigen::Quaterniond q(pose.pose.linear());
  const Eigen::Vector3d t = pose.pose.translation();
  return {{"sweep", pose.sweep},
          {"matrix", matrixToJson(pose.pose.matrix().topRows<3>())},
          {"tum", {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}},
          {"covariance", matrixToJson(pose.covariance)}};
}

MapPose
poseFromJson(const nlohmann::json& j, const std::string& where)
{
  MapPose p;
  p.sweep = static_cast<int>(number(j, "sweep", where));
  const std::string at = where + " (sweep " + std::to_string(p.sweep) + ")";
  p.pose.matrix().topRows<3>() = matrix<3, 4>(j, "matrix", at);
  p.covariance = matrix<6, 6>(j, "covariance", at);
  return p;
}

} // namespace plane_map
} // namespace roomscan
