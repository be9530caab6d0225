// SPDX-License-Identifier: BSD-3-Clause
#include "cloud_io_detail.h"

#include <roomscan/cloud_io.h>
#include <roomscan/output_file.h>
#include <roomscan/exceptions.h>

#include <nlohmann/json.hpp>
#include <pcl/console/print.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <sys/stat.h>
#include <vector>
#include <unistd.h>

namespace roomscan {

namespace {

bool
fileReadable(const std::string& path)
{
  struct stat st
  {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), R_OK) == 0;
}

nlohmann::json
vec(const Eigen::Vector3f& v)
{
  return {v.x(), v.y(), v.z()};
}

nlohmann::json
vec(const Eigen::Vector2f& v)
{
  return {v.x(), v.y()};
}

Eigen::Vector3f
vec3(const nlohmann::json& j, const char* key)
{
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != 3)
    throw DataError(std::string("field '") + key + "' is not an array of 3 numbers");
  return {a[0].get<float>(), a[1].get<float>(), a[2].get<float>()};
}

Eigen::Vector2f
vec2(const nlohmann::json& j, const char* key)
{
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != 2)
    throw DataError(std::string("field '") + key + "' is not an array of 2 numbers");
  return {a[0].get<float>(), a[1].get<float>()};
}

/** The rows of an ASCII PCD's data, from in's position: each a number per value the header declares
  * (values_per_row), and as many rows as points. \throws DataError naming the line (1-based, in the file) */
void
validateAsciiRows(std::istream& in, const std::string& path, int first_line, long long values_per_row, long long points)
{
  std::string line;
  long long rows = 0;
  for (int number = first_line; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos)
      continue; // (blank lines are no rows)
    ++rows;
    const std::string where = "'" + path + "' line " + std::to_string(number) + ": ";
    if (rows > points)
      throw DataError(where + "more data rows than the " + std::to_string(points) + " points the header declares");
    std::istringstream ls(line);
    long long values = 0;
    for (std::string token; ls >> token; ++values) {
      char* end = nullptr;
      std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0')
        throw DataError(where + "'" + token.substr(0, 20) + "' is not a number");
    }
    if (values != values_per_row)
      throw DataError(where + std::to_string(values) + " values, the header declares " +
                      std::to_string(values_per_row) + " per point");
  }
  if (rows < points)
    throw DataError("'" + path + "' is truncated: " + std::to_string(rows) + " data rows of the " +
                    std::to_string(points) + " points the header declares");
}

/// The error for a malformed PCD header: every one names the file and then why.
DataError
notValidPCD(const std::string& path, const std::string& why)
{
  return DataError("'" + path + "' is not a valid PCD file: " + why);
}

/** The header lines of a PCD file, read from in up to its DATA line (in is left after it), as they are: only unknown
  * lines and a missing DATA line are refused. \throws DataError */
detail::PcdHeader
readPCDHeaderLines(std::istream& in, const std::string& path)
{
  detail::PcdHeader h;
  std::string line;
  while (h.data.empty() && std::getline(in, line)) {
    if (++h.lines > 64)
      throw notValidPCD(path, "no DATA line in the header");
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "FIELDS") {
      for (std::string f; ls >> f;)
        h.fields.push_back(f);
    } else if (key == "SIZE") {
      for (int v; ls >> v;)
        h.sizes.push_back(v);
    } else if (key == "TYPE") {
      for (std::string t; ls >> t;)
        h.types.push_back(t.size() == 1 ? t[0] : '?');
    } else if (key == "COUNT") {
      for (int v; ls >> v;)
        h.counts.push_back(v);
    } else if (key == "WIDTH") {
      ls >> h.width;
    } else if (key == "HEIGHT") {
      ls >> h.height;
    } else if (key == "POINTS") {
      ls >> h.points;
    } else if (key == "DATA") {
      ls >> h.data;
    } else if (key != "VERSION" && key != "VIEWPOINT") {
      throw notValidPCD(path, "unknown header line '" + line.substr(0, 40) + "'");
    }
  }
  if (h.data.empty())
    throw notValidPCD(path, "no DATA line in the header");
  return h;
}

/** Checks a PCD header and the size of its data before PCL parses it: PCL 1.13's reader crashes on some malformed
  * headers, reads past the end of truncated binary files, and reads ASCII rows that are no numbers as zeros.
  * \return the header, checked (counts filled in where there is no COUNT line, points where there is no POINTS)
  * \throws DataError */
detail::PcdHeader
validatePCD(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  detail::PcdHeader h = readPCDHeaderLines(in, path);
  auto bad = [&](const std::string& why) { return notValidPCD(path, why); };
  if (h.fields.empty() || h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size())
    throw bad("FIELDS, SIZE and TYPE do not match");
  if (h.counts.empty())
    h.counts.assign(h.fields.size(), 1);
  if (h.counts.size() != h.fields.size())
    throw bad("FIELDS and COUNT do not match");
  long long step = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    if ((h.sizes[i] != 1 && h.sizes[i] != 2 && h.sizes[i] != 4 && h.sizes[i] != 8) ||
        (h.types[i] != 'F' && h.types[i] != 'I' && h.types[i] != 'U') || h.counts[i] < 1)
      throw bad("bad SIZE/TYPE/COUNT for field '" + h.fields[i] + "'");
    step += static_cast<long long>(h.sizes[i]) * h.counts[i];
  }
  if (h.width < 0 || h.height < 0 || (h.height == 0 && h.width > 0))
    throw bad("bad WIDTH/HEIGHT");
  if (h.points < 0)
    h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    throw bad("POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT");
  const std::streamoff offset = in.tellg();
  in.seekg(0, std::ios::end);
  const long long available = static_cast<long long>(in.tellg()) - offset;
  if (h.data == "binary") {
    if (available < h.points * step)
      throw DataError("'" + path + "' is truncated: " + std::to_string(available) + " of " +
                      std::to_string(h.points * step) + " data bytes");
  } else if (h.data == "binary_compressed") {
    std::uint32_t sz[2] = {0, 0};
    in.seekg(offset);
    in.read(reinterpret_cast<char*>(sz), sizeof(sz));
    if (!in || available - 8 < static_cast<long long>(sz[0]))
      throw DataError("'" + path + "' is truncated (compressed data shorter than its header says)");
    if (static_cast<long long>(sz[1]) != h.points * step)
      throw bad("compressed size does not match the point count");
  } else if (h.data == "ascii") {
    long long values = 0;
    for (int c : h.counts)
      values += c;
    in.clear();
    in.seekg(offset);
    validateAsciiRows(in, path, h.lines + 1, values, h.points);
  } else {
    throw bad("unknown DATA encoding '" + h.data + "'");
  }
  return h;
}

} // namespace

void
detail::readPCDHeader(const std::string& path, pcl::PCLPointCloud2& blob)
{
  blob = detail::pcdHeaderBlob(validatePCD(path));
}

void
loadPCD(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin, Eigen::Quaternionf* orientation)
{
  // The format is told by content, not by suffix; PLY and text are read in cloud_formats.cpp.
  const CloudFormat format = detectCloudFormat(path); // (IOError: missing, a directory, not readable)
  if (format != CloudFormat::pcd)
    return detail::loadNonPCD(path, format, blob, origin, orientation);
  pcl::PCLPointCloud2 header;
  detail::readPCDHeader(path, header);
  requireMemory(path, static_cast<std::uint64_t>(header.width) * header.height * header.point_step);
  pcl::PCDReader reader;
  Eigen::Vector4f o;
  Eigen::Quaternionf q;
  int version = 0;
  // PCL reports the details itself through PCL_ERROR; silence it, we raise one clear error instead.
  const auto level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  const int rc = reader.read(path, blob, o, q, version);
  pcl::console::setVerbosityLevel(level);
  if (rc < 0)
    throw DataError("'" + path + "' is not a valid PCD file (bad header or truncated data)");
  const std::size_t expected = static_cast<std::size_t>(blob.width) * blob.height * blob.point_step;
  if (blob.data.size() < expected)
    throw DataError("'" + path + "' is truncated: " + std::to_string(blob.data.size()) + " of " +
                    std::to_string(expected) + " data bytes");
  if (origin)
    *origin = o;
  if (orientation)
    *orientation = q;
}

namespace {

/** The value of a field of one point as float, whatever numeric type PCD stores it in. */
float
fieldValue(const std::uint8_t* at, std::uint8_t datatype)
{
  auto as = [at](auto v) {
    std::memcpy(&v, at, sizeof v);
    return static_cast<float>(v);
  };
  switch (datatype) {
    case pcl::PCLPointField::INT8:
      return as(std::int8_t{});
    case pcl::PCLPointField::UINT8:
      return as(std::uint8_t{});
    case pcl::PCLPointField::INT16:
      return as(std::int16_t{});
    case pcl::PCLPointField::UINT16:
      return as(std::uint16_t{});
    case pcl::PCLPointField::INT32:
      return as(std::int32_t{});
    case pcl::PCLPointField::UINT32:
      return as(std::uint32_t{});
    case pcl::PCLPointField::INT64:
      return as(std::int64_t{});
    case pcl::PCLPointField::UINT64:
      return as(std::uint64_t{});
    case pcl::PCLPointField::FLOAT32:
      return as(float{});
    case pcl::PCLPointField::FLOAT64:
      return as(double{});
    default:
      return std::numeric_limits<float>::quiet_NaN();
  }
}

} // namespace

void
blobToXYZ(const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointXYZ>& cloud, bool zero_is_invalid)
{
  // x, y, z are read field by field in whatever numeric type they are stored (pcl::fromPCLPointCloud2 matches
  // float32 only, and fills the others with zeros).
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const int k = pcl::getFieldIndex(blob, names[a]);
    if (k < 0)
      throw DataError(std::string("cloud has no '") + names[a] + "' field (fields: " + pcl::getFieldsList(blob) + ")");
    xyz[a] = &blob.fields[static_cast<std::size_t>(k)];
    const std::size_t size = pcl::getFieldSize(xyz[a]->datatype);
    const std::uint8_t zeros[8] = {};
    if (size == 0 || std::isnan(fieldValue(zeros, xyz[a]->datatype)))
      throw DataError(std::string("field '") + names[a] + "' has a type that is not a number PCL reads (datatype " +
                      std::to_string(xyz[a]->datatype) + "; float16 is not: store x, y, z as float32 or float64)");
    if (xyz[a]->count > 1)
      throw DataError(std::string("field '") + names[a] + "' has " + std::to_string(xyz[a]->count) +
                      " values per point; x, y and z take one each");
    if (xyz[a]->offset + size > blob.point_step)
      throw DataError(std::string("field '") + names[a] + "' lies beyond the point's " +
                      std::to_string(blob.point_step) + " bytes");
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step)
    throw DataError("the cloud declares " + std::to_string(n) + " points of " + std::to_string(blob.point_step) +
                    " bytes but holds " + std::to_string(blob.data.size()) + " bytes");
  cloud.clear();
  cloud.resize(n);
  cloud.width = blob.width;
  cloud.height = blob.height;
  cloud.header = blob.header;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  bool dense = true;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* point = blob.data.data() + i * blob.point_step;
    pcl::PointXYZ& p = cloud[i];
    p.x = fieldValue(point + xyz[0]->offset, xyz[0]->datatype);
    p.y = fieldValue(point + xyz[1]->offset, xyz[1]->datatype);
    p.z = fieldValue(point + xyz[2]->offset, xyz[2]->datatype);
    if (zero_is_invalid && p.x == 0.0f && p.y == 0.0f && p.z == 0.0f)
      p.x = p.y = p.z = nan;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      p.x = p.y = p.z = nan; // +-inf counts as no return as well
      dense = false;
    }
  }
  cloud.is_dense = dense;
}

void
loadXYZ(const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, bool zero_is_invalid)
{
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  loadPCD(path, blob, &origin, &orientation);
  try {
    blobToXYZ(blob, cloud, zero_is_invalid);
  } catch (const DataError& e) {
    throw DataError("'" + path + "': " + describe(e));
  }
  cloud.sensor_origin_ = origin;
  cloud.sensor_orientation_ = orientation;
}

void
writeFileAtomic(const std::string& path, const std::string& contents)
{
  writeOutput(path,
              [&](std::ostream& out) { out.write(contents.data(), static_cast<std::streamsize>(contents.size())); });
}

std::string
readFile(const std::string& path)
{
  if (!fileReadable(path))
    throw IOError("cannot read '" + path + "': no such file or not readable");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {

/** The fields of blob that hold data, by offset: PCL names the padding of its point structs "_" (Open3D's reader
  * and PCL's PLY writer fail on such fields). \throws std::invalid_argument for a field beyond the point */
std::vector<pcl::PCLPointField>
dataFields(const pcl::PCLPointCloud2& blob)
{
  std::vector<pcl::PCLPointField> fields;
  for (const auto& f : blob.fields) {
    if (f.name == "_")
      continue;
    const std::size_t bytes = pcl::getFieldSize(f.datatype) * std::max<std::uint32_t>(1, f.count);
    if (bytes == 0 || f.offset + bytes > blob.point_step)
      throw std::invalid_argument("roomscan::savePCD: field '" + f.name + "' (type " + std::to_string(f.datatype) +
                                  ") does not fit in a point of " + std::to_string(blob.point_step) + " bytes");
    fields.push_back(f);
    fields.back().count = std::max<std::uint32_t>(1, f.count);
  }
  std::stable_sort(fields.begin(), fields.end(), [](const auto& a, const auto& b) { return a.offset < b.offset; });
  return fields;
}

/** The points of blob with only these fields, one after the other (the binary layout of PCD, and of nothing more);
  * the fields' offsets are set to that layout. */
std::vector<std::uint8_t>
packedPoints(const pcl::PCLPointCloud2& blob, std::vector<pcl::PCLPointField>& fields)
{
  std::vector<std::uint32_t> from;
  std::uint32_t step = 0;
  for (auto& f : fields) {
    from.push_back(f.offset);
    f.offset = step;
    step += pcl::getFieldSize(f.datatype) * f.count;
  }
  const std::size_t rows = blob.height, cols = blob.width;
  const std::size_t row_step = std::max<std::size_t>(blob.row_step, cols * blob.point_step);
  if (rows > 0 && cols > 0 && blob.data.size() < (rows - 1) * row_step + cols * blob.point_step)
    throw std::invalid_argument("roomscan::savePCD: " + std::to_string(blob.data.size()) + " bytes of data for " +
                                std::to_string(cols) + " x " + std::to_string(rows) + " points of " +
                                std::to_string(blob.point_step) + " bytes");
  std::vector<std::uint8_t> data(rows * cols * step);
  std::uint8_t* dst = data.data();
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) {
      const std::uint8_t* src = blob.data.data() + r * row_step + c * blob.point_step;
      for (std::size_t k = 0; k < fields.size(); ++k)
        std::memcpy(dst + fields[k].offset, src + from[k], pcl::getFieldSize(fields[k].datatype) * fields[k].count);
      dst += step;
    }
  return data;
}

/** The header of a binary PCD (v0.7) of these fields. */
std::string
pcdHeader(const std::vector<pcl::PCLPointField>& fields, const pcl::PCLPointCloud2& blob, const Eigen::Vector4f& origin,
          const Eigen::Quaternionf& orientation)
{
  std::string names, sizes, types, counts;
  for (const auto& f : fields) {
    names += " " + f.name;
    sizes += " " + std::to_string(pcl::getFieldSize(f.datatype));
    types += std::string(" ") + pcl::getFieldType(f.datatype);
    counts += " " + std::to_string(f.count);
  }
  char viewpoint[160];
  std::snprintf(viewpoint, sizeof(viewpoint), "%.9g %.9g %.9g %.9g %.9g %.9g %.9g", origin[0], origin[1], origin[2],
                orientation.w(), orientation.x(), orientation.y(), orientation.z());
  const std::size_t points = static_cast<std::size_t>(blob.width) * blob.height;
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes + "\nTYPE" +
         types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(blob.width) + "\nHEIGHT " +
         std::to_string(blob.height) + "\nVIEWPOINT " + viewpoint + "\nPOINTS " + std::to_string(points) +
         "\nDATA binary\n";
}

} // namespace

void
savePCD(const std::string& path, const pcl::PCLPointCloud2& blob, const Eigen::Vector4f& origin,
        const Eigen::Quaternionf& orientation)
{
  // Written by hand rather than by pcl::PCDWriter::writeBinary, which pads the file to the data plus a whole page
  // (zero bytes after the last point that strict readers refuse) and keeps the "_" padding fields.
  std::vector<pcl::PCLPointField> fields = dataFields(blob);
  const std::vector<std::uint8_t> data = packedPoints(blob, fields);
  const std::string header = pcdHeader(fields, blob, origin, orientation);
  writeOutput(path, [&](std::ostream& out) {
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  });
}

template<typename PointT>
void
savePCD(const std::string& path, const pcl::PointCloud<PointT>& cloud)
{
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(cloud, blob);
  savePCD(path, blob, cloud.sensor_origin_, cloud.sensor_orientation_);
}

template void savePCD<pcl::PointXYZ>(const std::string&, const pcl::PointCloud<pcl::PointXYZ>&);
template void savePCD<pcl::PointXYZI>(const std::string&, const pcl::PointCloud<pcl::PointXYZI>&);
template void savePCD<pcl::PointXYZRGB>(const std::string&, const pcl::PointCloud<pcl::PointXYZRGB>&);
template void savePCD<PointScan>(const std::string&, const pcl::PointCloud<PointScan>&);

std::uint32_t
labelColor(int label)
{
  // A fixed, well-separated palette (Kelly's colours of maximum contrast, without black and white).
  static const std::uint32_t kPalette[] = {0xF3C300, 0x875692, 0xF38400, 0xA1CAF1, 0xBE0032, 0xC2B280,
                                           0x008856, 0xE68FAC, 0x0067A5, 0xF99379, 0x604E97, 0xF6A600,
                                           0xB3446C, 0xDCD300, 0x882D17, 0x8DB600, 0x654522, 0xE25822};
  if (label < 0)
    return 0x808080;
  return kPalette[label % static_cast<int>(std::size(kPalette))];
}

std::uint32_t
classColor(PlaneClass c)
{
  switch (c) {
    case PlaneClass::floor:
      return 0x8B5A2B;
    case PlaneClass::ceiling:
      return 0x9ECAE1;
    case PlaneClass::wall:
      return 0xE6D8AD;
    case PlaneClass::door:
      return 0xD62728;
    case PlaneClass::table:
      return 0x2CA02C;
    case PlaneClass::cupboard:
      return 0x9467BD;
    case PlaneClass::window:
      return 0x17BECF;
    case PlaneClass::other:
      return 0xFF7F0E;
    case PlaneClass::unknown:
      break;
  }
  return 0x808080;
}

namespace {

/** out = blob's points with the fields named in `dropped` (and PCL's padding, "_") left out and the fields `added`
  * appended (their offsets are set here; their bytes are zero for the caller to fill). \return the offset of the
  * first added field in a point */
std::uint32_t
copyWithFields(const pcl::PCLPointCloud2& blob, const std::vector<std::string>& dropped,
               std::vector<pcl::PCLPointField> added, pcl::PCLPointCloud2& out)
{
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  out = pcl::PCLPointCloud2{};
  out.header = blob.header;
  out.width = blob.width;
  out.height = blob.height;
  out.is_bigendian = blob.is_bigendian;
  out.is_dense = blob.is_dense;
  std::vector<const pcl::PCLPointField*> kept;
  std::uint32_t offset = 0;
  for (const auto& f : blob.fields) {
    if (f.name == "_" || std::find(dropped.begin(), dropped.end(), f.name) != dropped.end())
      continue;
    pcl::PCLPointField g = f;
    g.offset = offset;
    offset += pcl::getFieldSize(f.datatype) * std::max<std::uint32_t>(1, f.count);
    out.fields.push_back(g);
    kept.push_back(&f);
  }
  const std::uint32_t first_added = offset;
  for (auto& f : added) {
    f.offset = offset;
    offset += pcl::getFieldSize(f.datatype) * std::max<std::uint32_t>(1, f.count);
    out.fields.push_back(f);
  }
  out.point_step = offset;
  out.row_step = out.point_step * out.width;
  out.data.assign(static_cast<std::size_t>(out.point_step) * n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* src = blob.data.data() + i * blob.point_step;
    std::uint8_t* dst = out.data.data() + i * out.point_step;
    for (std::size_t k = 0; k < kept.size(); ++k)
      std::memcpy(dst + out.fields[k].offset, src + kept[k]->offset,
                  pcl::getFieldSize(kept[k]->datatype) * std::max<std::uint32_t>(1, kept[k]->count));
  }
  return first_added;
}

pcl::PCLPointField
scalarField(const std::string& name, std::uint8_t datatype)
{
  pcl::PCLPointField f;
  f.name = name;
  f.datatype = datatype;
  f.count = 1;
  return f;
}

} // namespace

void
withLabelFields(const pcl::PCLPointCloud2& blob, const std::vector<int>& labels, pcl::PCLPointCloud2& out,
                const std::vector<std::uint32_t>* label_colors)
{
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (labels.size() != n)
    throw std::invalid_argument("roomscan::withLabelFields: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(n) + " points");
  // label as PCL's PointXYZL and PointXYZRGBL hold it; rgb as a packed float
  const std::uint32_t offset = copyWithFields(
    blob, {"label", "rgb", "rgba"},
    {scalarField("label", pcl::PCLPointField::UINT32), scalarField("rgb", pcl::PCLPointField::FLOAT32)}, out);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* dst = out.data.data() + i * out.point_step;
    const int l = labels[i];
    const std::uint32_t c =
      (label_colors && l >= 0 && l < static_cast<int>(label_colors->size())) ? (*label_colors)[l] : labelColor(l);
    const std::uint32_t stored = l >= 0 ? static_cast<std::uint32_t>(l) : kNoPlaneLabel;
    std::memcpy(dst + offset, &stored, 4);
    std::memcpy(dst + offset + 4, &c, 4);
  }
}

void
withIntField(const pcl::PCLPointCloud2& blob, const std::string& name, const std::vector<int>& values,
             pcl::PCLPointCloud2& out)
{
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (values.size() != n)
    throw std::invalid_argument("roomscan::withIntField: " + std::to_string(values.size()) + " values of '" + name +
                                "' for " + std::to_string(n) + " points");
  if (name.empty())
    throw std::invalid_argument("roomscan::withIntField: the field needs a name");
  const std::uint32_t offset = copyWithFields(blob, {name}, {scalarField(name, pcl::PCLPointField::INT32)}, out);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t v = values[i];
    std::memcpy(out.data.data() + i * out.point_step + offset, &v, 4);
  }
}

nlohmann::json
toJson(const Plane& p)
{
  nlohmann::json j;
  j["id"] = p.id;
  j["normal"] = vec(p.normal);
  j["d"] = p.d;
  j["centroid"] = vec(p.centroid);
  j["points"] = p.inliers.size();
  j["cells"] = p.support_cells.size();
  j["rms"] = p.rms;
  j["eigenvalues"] = vec(p.eigenvalues);
  j["u"] = vec(p.u);
  j["v"] = vec(p.v);
  j["rect_min"] = vec(p.rect_min);
  j["rect_max"] = vec(p.rect_max);
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& c : p.rectangleCorners())
    corners.push_back(vec(c));
  j["rectangle"] = corners;
  j["box"] = {{"min", vec(p.box_min)}, {"max", vec(p.box_max)}};
  nlohmann::json outline = nlohmann::json::array();
  for (const auto& c : p.outline)
    outline.push_back(vec(c));
  j["outline"] = outline;
  j["area"] = p.area();
  j["class"] = p.label == PlaneClass::unknown ? "unknown" : toString(p.label); // (toString gives "" for it)
  j["class_confidence"] = p.label_confidence;
  return j;
}

Plane
planeFromJson(const nlohmann::json& j)
{
  try {
    Plane p;
    p.id = j.at("id").get<int>();
    p.normal = vec3(j, "normal");
    p.d = j.at("d").get<float>();
    p.centroid = vec3(j, "centroid");
    p.eigenvalues = vec3(j, "eigenvalues");
    p.u = vec3(j, "u");
    p.v = vec3(j, "v");
    p.rms = j.at("rms").get<float>();
    p.rect_min = vec2(j, "rect_min");
    p.rect_max = vec2(j, "rect_max");
    p.box_min = vec3(j.at("box"), "min");
    p.box_max = vec3(j.at("box"), "max");
    for (const auto& c : j.at("outline")) {
      if (!c.is_array() || c.size() != 3)
        throw DataError("outline vertex is not an array of 3 numbers");
      p.outline.emplace_back(c[0].get<float>(), c[1].get<float>(), c[2].get<float>());
    }
    p.label = planeClassFromString(j.value("class", std::string()));
    p.label_confidence = j.value("class_confidence", 0.0f);
    if (!p.normal.allFinite() || std::abs(p.normal.norm() - 1.0f) > 1e-3f)
      throw DataError("normal is not a unit vector");
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw DataError(std::string("bad plane entry: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw DataError(std::string("bad plane entry: ") + e.what());
  }
}

namespace {

/** The up of a planes document when its source was sure of it (not "none", sign known), else nothing. */
std::optional<Eigen::Vector3f>
decidedUp(const nlohmann::json& doc)
{
  if (!doc.is_object() || !doc.contains("up") || doc.value("up_source", "given") == "none" ||
      !doc.value("up_sign_known", true))
    return std::nullopt;
  const nlohmann::json& up = doc["up"];
  if (!up.is_array() || up.size() != 3 || !up[0].is_number() || !up[1].is_number() || !up[2].is_number())
    return std::nullopt;
  const Eigen::Vector3f v(up[0].get<float>(), up[1].get<float>(), up[2].get<float>());
  if (!v.allFinite() || v.norm() < 1e-6f)
    return std::nullopt;
  return v.normalized();
}

/** A finite 3-vector at j[key]. \throws DataError */
Eigen::Vector3f
finiteVec3(const nlohmann::json& j, const char* key)
{
  const Eigen::Vector3f v = vec3(j, key);
  if (!v.allFinite())
    throw DataError(std::string(key) + " is not finite");
  return v;
}

CylinderShape
cylinderFromJson(const nlohmann::json& j)
{
  CylinderShape c;
  c.id = j.at("id").get<int>();
  c.axis_point = finiteVec3(j, "axis_point");
  c.axis = finiteVec3(j, "axis");
  c.radius = j.at("radius").get<float>();
  c.extent = vec2(j, "extent");
  if (std::abs(c.axis.norm() - 1.0f) > 1e-3f)
    throw DataError("axis is not a unit vector");
  if (!(c.radius > 0.0f) || !std::isfinite(c.radius) || !c.extent.allFinite() || !(c.extent.x() <= c.extent.y()))
    throw DataError("radius must be > 0 and extent [min, max] finite with min <= max");
  return c;
}

CuboidShape
cuboidFromJson(const nlohmann::json& j)
{
  CuboidShape c;
  c.id = j.at("id").get<int>();
  c.center = finiteVec3(j, "center");
  c.size = finiteVec3(j, "size");
  const nlohmann::json& axes = j.at("axes");
  if (!axes.is_array() || axes.size() != 3)
    throw DataError("axes is not an array of 3 unit vectors");
  for (int r = 0; r < 3; ++r) {
    if (!axes[r].is_array() || axes[r].size() != 3)
      throw DataError("axes is not an array of 3 unit vectors");
    c.axes.row(r) = Eigen::Vector3f(axes[r][0].get<float>(), axes[r][1].get<float>(), axes[r][2].get<float>());
  }
  if (!c.axes.allFinite() || !(c.axes * c.axes.transpose()).isIdentity(1e-3f))
    throw DataError("axes are not three orthonormal unit vectors");
  if (!(c.size.array() >= 0.0f).all())
    throw DataError("size must be >= 0 along every axis");
  c.label = planeClassFromString(j.value("class", std::string("other")));
  return c;
}

/** doc[key] parsed entry by entry, each error naming the file, the array and the entry. */
template<typename Shape>
std::vector<Shape>
shapesFromJson(const nlohmann::json& doc, const char* key, Shape (*parse)(const nlohmann::json&),
               const std::string& path)
{
  std::vector<Shape> shapes;
  if (!doc.is_object() || !doc.contains(key))
    return shapes;
  const nlohmann::json& list = doc[key];
  if (!list.is_array())
    throw DataError("'" + path + "': '" + key + "' is not an array");
  for (std::size_t k = 0; k < list.size(); ++k) {
    try {
      shapes.push_back(parse(list[k]));
    } catch (const nlohmann::json::exception& e) {
      throw DataError("'" + path + "': " + key + "[" + std::to_string(k) + "]: " + e.what());
    } catch (const std::invalid_argument& e) { // an unknown class name
      throw DataError("'" + path + "': " + key + "[" + std::to_string(k) + "]: " + e.what());
    } catch (const DataError& e) {
      throw DataError("'" + path + "': " + key + "[" + std::to_string(k) + "]: " + describe(e));
    }
  }
  return shapes;
}

} // namespace

PlanesFile
loadPlanesFile(const std::string& path)
{
  const std::string text = readFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw DataError("'" + path + "' is not valid JSON: " + e.what());
  }
  const nlohmann::json& list = j.is_object() ? j.value("planes", nlohmann::json::array()) : j;
  if (!list.is_array())
    throw DataError("'" + path + "' has no 'planes' array");
  PlanesFile file;
  for (const auto& e : list) {
    try {
      file.planes.push_back(planeFromJson(e));
    } catch (const DataError& err) {
      throw DataError("'" + path + "': " + describe(err));
    }
  }
  file.up = decidedUp(j);
  file.cylinders = shapesFromJson(j, "cylinders", &cylinderFromJson, path);
  file.cuboids = shapesFromJson(j, "cuboids", &cuboidFromJson, path);
  return file;
}

std::vector<Plane>
loadPlanesJson(const std::string& path)
{
  return loadPlanesFile(path).planes;
}

void
saveLabels(const std::string& path, const std::vector<int>& labels)
{
  std::string s;
  s.reserve(labels.size() * 3);
  for (int l : labels) {
    s += std::to_string(l);
    s += '\n';
  }
  writeFileAtomic(path, s);
}

std::vector<int>
loadLabels(const std::string& path)
{
  std::istringstream in(readFile(path));
  std::vector<int> labels;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty())
      continue;
    char* end = nullptr;
    const long v = std::strtol(line.c_str(), &end, 10);
    if (end == line.c_str() || (*end != '\0' && *end != '\r' && *end != ' '))
      throw DataError("'" + path + "' line " + std::to_string(n) + ": not an integer label: '" + line + "'");
    labels.push_back(static_cast<int>(v));
  }
  return labels;
}

} // namespace roomscan
