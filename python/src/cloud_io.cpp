// SPDX-License-Identifier: BSD-3-Clause
// read_pcd, write_pcd and the Cloud they read: points as a view into the PCL cloud, fields by name.
#include "bindings.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>

#include <pcl/PCLPointField.h>

#include <cstring>
#include <stdexcept>

namespace roomscan::python {

namespace {

using CloudPtr = std::shared_ptr<CloudData>;

/** numpy's name of a PCL field type ("<f4", "u1", ...). */
const char*
dtypeOf(std::uint8_t datatype)
{
  switch (datatype) {
    case pcl::PCLPointField::INT8:
      return "i1";
    case pcl::PCLPointField::UINT8:
      return "u1";
    case pcl::PCLPointField::INT16:
      return "<i2";
    case pcl::PCLPointField::UINT16:
      return "<u2";
    case pcl::PCLPointField::INT32:
      return "<i4";
    case pcl::PCLPointField::UINT32:
      return "<u4";
    case pcl::PCLPointField::FLOAT32:
      return "<f4";
    case pcl::PCLPointField::FLOAT64:
      return "<f8";
    default:
      throw std::invalid_argument("unknown PCL field type " + std::to_string(datatype));
  }
}

/** The PCL field type of a numpy dtype. \throws std::invalid_argument for one PCD cannot hold */
std::uint8_t
datatypeOf(const py::dtype& dtype, const std::string& field)
{
  const char kind = dtype.kind();
  const auto size = dtype.itemsize();
  if (kind == 'f' && size == 4)
    return pcl::PCLPointField::FLOAT32;
  if (kind == 'f' && size == 8)
    return pcl::PCLPointField::FLOAT64;
  if (kind == 'i' || kind == 'u' || kind == 'b') {
    const bool is_signed = kind == 'i';
    switch (size) {
      case 1:
        return is_signed ? pcl::PCLPointField::INT8 : pcl::PCLPointField::UINT8;
      case 2:
        return is_signed ? pcl::PCLPointField::INT16 : pcl::PCLPointField::UINT16;
      case 4:
        return is_signed ? pcl::PCLPointField::INT32 : pcl::PCLPointField::UINT32;
      default:
        break;
    }
  }
  throw std::invalid_argument("field '" + field + "' has dtype " +
                              py::str(static_cast<const py::handle&>(dtype)).cast<std::string>() +
                              ", which PCD cannot store (use float32, float64 or an integer of 1, 2 or 4 bytes)");
}

const pcl::PCLPointField*
findField(const pcl::PCLPointCloud2& blob, const std::string& name)
{
  for (const auto& f : blob.fields)
    if (f.name == name)
      return &f;
  return nullptr;
}

py::list
fieldNames(const CloudData& c)
{
  py::list names;
  for (const auto& f : c.blob.fields)
    if (f.name != "_")
      names.append(f.name);
  return names;
}

/** Field name of c as a new array: (N,) or (N, count). */
py::array
fieldValues(const CloudData& c, const std::string& name)
{
  const pcl::PCLPointField* f = findField(c.blob, name);
  if (!f || name == "_") {
    std::string known;
    for (const auto& g : c.blob.fields)
      known += g.name == "_" ? "" : (known.empty() ? "" : ", ") + g.name;
    throw py::key_error("'" + name + "' is no field of this cloud (it has " + known + ")");
  }
  const py::dtype dtype(dtypeOf(f->datatype));
  const std::size_t n = static_cast<std::size_t>(c.blob.width) * c.blob.height;
  const std::size_t count = std::max<std::uint32_t>(1, f->count);
  const std::size_t size = dtype.itemsize() * count;
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n)};
  if (count > 1)
    shape.push_back(static_cast<py::ssize_t>(count));
  py::array out(dtype, shape);
  auto* to = static_cast<std::uint8_t*>(out.mutable_data());
  for (std::size_t i = 0; i < n; ++i)
    std::memcpy(to + i * size, c.blob.data.data() + i * c.blob.point_step + f->offset, size);
  return out;
}

/** The points as a read-only (N, 3) float32 view into the PCL cloud (rows 16 bytes apart), kept alive by self. */
py::array
pointsView(const py::object& self)
{
  const auto& c = self.cast<const CloudData&>();
  const auto& pts = c.points->points;
  py::array_t<float> view({static_cast<py::ssize_t>(pts.size()), py::ssize_t(3)},
                          {static_cast<py::ssize_t>(sizeof(pcl::PointXYZ)), static_cast<py::ssize_t>(sizeof(float))},
                          pts.empty() ? nullptr : pts.data()->data, self);
  view.attr("setflags")(py::arg("write") = false);
  return std::move(view);
}

CloudPtr
readCloud(const std::string& path, bool keep_zero)
{
  auto c = std::make_shared<CloudData>();
  c->path = path;
  c->points = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  py::gil_scoped_release unlocked;
  loadCloud(path, c->blob, &c->origin, &c->orientation);
  try {
    blobToXYZ(c->blob, *c->points, !keep_zero);
  } catch (const DataError& e) {
    throw DataError("'" + path + "': " + describe(e)); // (the tool's message)
  }
  c->points->sensor_origin_ = c->origin;
  c->points->sensor_orientation_ = c->orientation;
  return c;
}

/** x, y, z and the extra fields, interleaved as PCD stores them. */
void
writeCloud(const std::string& path, const FloatArray& points, const py::handle& viewpoint, const py::dict& fields)
{
  const py::ssize_t ndim = points.ndim();
  if (!((ndim == 2 || ndim == 3) && points.shape(ndim - 1) == 3))
    throw std::invalid_argument("points must have shape (N, 3) or (height, width, 3)");
  const auto n = static_cast<std::size_t>(points.size() / 3);
  pcl::PCLPointCloud2 blob;
  blob.height = ndim == 3 ? static_cast<std::uint32_t>(points.shape(0)) : 1;
  blob.width = static_cast<std::uint32_t>(n / std::max<std::uint32_t>(1, blob.height));
  std::vector<py::array> columns;
  std::uint32_t offset = 0;
  for (const char* axis : {"x", "y", "z"}) {
    blob.fields.push_back({axis, offset, pcl::PCLPointField::FLOAT32, 1});
    offset += 4;
  }
  for (const auto& [key, value] : fields) {
    const std::string name = py::str(key).cast<std::string>();
    if (name == "x" || name == "y" || name == "z")
      throw std::invalid_argument("field '" + name + "' is given by points");
    py::array column = py::array::ensure(value, py::array::c_style);
    if (!column || column.ndim() < 1 || column.ndim() > 2 || static_cast<std::size_t>(column.shape(0)) != n)
      throw std::invalid_argument("field '" + name +
                                  "' must have one value (or one row) per point: " + std::to_string(n) + " rows");
    const std::uint32_t count = column.ndim() == 2 ? static_cast<std::uint32_t>(column.shape(1)) : 1;
    blob.fields.push_back({name, offset, datatypeOf(column.dtype(), name), count});
    offset += static_cast<std::uint32_t>(column.itemsize()) * count;
    columns.push_back(column);
  }
  blob.point_step = offset;
  blob.row_step = offset * blob.width;
  blob.is_dense = false;
  blob.data.resize(static_cast<std::size_t>(offset) * n);
  for (std::size_t i = 0; i < n; ++i)
    std::memcpy(blob.data.data() + i * offset, points.data() + 3 * i, 12);
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const auto& f = blob.fields[3 + k];
    const std::size_t size = static_cast<std::size_t>(columns[k].itemsize()) * f.count;
    const auto* from = static_cast<const std::uint8_t*>(columns[k].data());
    for (std::size_t i = 0; i < n; ++i)
      std::memcpy(blob.data.data() + i * offset + f.offset, from + i * size, size);
  }
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  origin.head<3>() = toVector3(viewpoint, "viewpoint");
  py::gil_scoped_release unlocked;
  savePCD(path, blob, origin);
}

} // namespace

void
bindCloudIo(py::module_& m)
{
  py::class_<CloudData, CloudPtr>(m, "Cloud", "A point cloud read from a file (see roomscan.read_pcd).")
    .def_readonly("path", &CloudData::path, "The file it was read from.")
    .def_property_readonly("points", &pointsView,
                           "(N, 3) float32, read-only view into the cloud (no copy); missing returns are NaN rows.")
    .def_property_readonly(
      "shape", [](const CloudData& c) { return py::make_tuple(c.points->height, c.points->width); },
      "(height, width): (scan lines, beams) of an organized sweep, (1, N) otherwise.")
    .def_property_readonly(
      "organized", [](const CloudData& c) { return c.points->isOrganized(); }, "True when height > 1.")
    .def_property_readonly(
      "viewpoint",
      [](const CloudData& c) {
        return toArray(std::vector<float>{c.origin.x(), c.origin.y(), c.origin.z()});
      },
      "(3,) float32: the sensor origin of the PCD's VIEWPOINT [m].")
    .def_property_readonly(
      "orientation",
      [](const CloudData& c) {
        const auto& q = c.orientation;
        return toArray(std::vector<float>{q.w(), q.x(), q.y(), q.z()});
      },
      "(4,) float32: the VIEWPOINT orientation as a quaternion (w, x, y, z).")
    .def_property_readonly("fields", &fieldNames, "Names of every field of the file (x, y, z included).")
    .def("__getitem__", &fieldValues, py::arg("name"),
         "A field's values as a new array: (N,) or (N, count), in the field's own type.")
    .def("__len__", [](const CloudData& c) { return c.points->size(); })
    .def("__repr__", [](const CloudData& c) {
      return "<roomscan.Cloud '" + c.path + "': " + std::to_string(c.points->height) + " x " +
             std::to_string(c.points->width) + " points>";
    });
  m.def("_read_pcd", &readCloud, py::arg("path"), py::arg("keep_zero") = false);
  m.def("_write_pcd", &writeCloud, py::arg("path"), py::arg("points"), py::arg("viewpoint"), py::arg("fields"));
}

} // namespace roomscan::python
