// SPDX-License-Identifier: BSD-3-Clause
// The formats beside PCD (PLY through pcl::PLYReader, plain text through roomscan's own parser), telling formats
// apart by content, and checking the memory a cloud needs before it is allocated.
#include "cloud_io_detail.h"

#include <roomscan/exceptions.h>

#include <pcl/PCLPointField.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace roomscan {

namespace {

constexpr std::size_t kSniffBytes = 4096;      // what detectCloudFormat() looks at
constexpr std::size_t kMaxPlyHeader = 65536;   // a longer PLY header is taken for garbage
constexpr std::size_t kRowSampleBytes = 65536; // what the row count of a text file is estimated from
constexpr std::uint64_t kUnlimited = std::numeric_limits<std::uint64_t>::max();

std::string
quoted(const std::string& path)
{
  return "'" + path + "'";
}

/// Up to max_chars of text for a message, every byte that is not printable ASCII shown as '?'.
std::string
printable(const std::string& text, std::size_t max_chars = 40)
{
  std::string out = text.substr(0, max_chars);
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
      c = '?';
  return out;
}

std::uint64_t
saturatingProduct(std::uint64_t a, std::uint64_t b)
{
  return (b != 0 && a > kUnlimited / b) ? kUnlimited : a * b;
}

std::uint64_t
saturatingSum(std::uint64_t a, std::uint64_t b)
{
  return a > kUnlimited - b ? kUnlimited : a + b;
}

/// A regular, readable file; IOError naming what it is otherwise.
std::uint64_t
requireReadableFile(const std::string& path)
{
  struct stat st
  {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw IOError("cannot read " + quoted(path) + ": is a directory");
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || ::access(path.c_str(), R_OK) != 0)
    throw IOError("cannot read " + quoted(path) + ": no such file or not readable");
  return static_cast<std::uint64_t>(st.st_size);
}

/// The first max_bytes of a file (all of it when shorter).
std::string
headBytes(const std::string& path, std::size_t max_bytes)
{
  std::ifstream in(path, std::ios::binary);
  std::string head(max_bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(max_bytes));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

void
stripCR(std::string& line)
{
  if (!line.empty() && line.back() == '\r')
    line.pop_back();
}

bool
isBlank(const std::string& line)
{
  return line.find_first_not_of(" \t") == std::string::npos;
}

// --- Text rows. PCL has no reader for .xyz/.txt/.csv/.pts; this parser is roomscan's own. ---

/// The separator of a file's rows, from its first row: ';' or ',' when it has one (CSV), blanks otherwise.
char
separatorOf(const std::string& row)
{
  if (row.find(';') != std::string::npos)
    return ';';
  if (row.find(',') != std::string::npos)
    return ',';
  return ' ';
}

/// Splits row in place into NUL-terminated values (blanks around a value are dropped).
/// \return false when a value between two separators is empty (",," or a trailing ',')
bool
splitRow(std::string& row, char separator, std::vector<const char*>& values)
{
  values.clear();
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  if (separator == ' ') {
    for (std::size_t i = 0; i < row.size();) {
      while (i < row.size() && blank(row[i]))
        ++i;
      if (i == row.size())
        break;
      values.push_back(&row[i]);
      while (i < row.size() && !blank(row[i]))
        ++i;
      if (i < row.size())
        row[i++] = '\0';
    }
    return true;
  }
  for (std::size_t start = 0;;) {
    std::size_t end = row.find(separator, start);
    const bool last = end == std::string::npos;
    if (last)
      end = row.size();
    std::size_t a = start, b = end;
    while (a < b && blank(row[a]))
      ++a;
    while (b > a && blank(row[b - 1]))
      --b;
    if (a == b)
      return false;
    row[b] = '\0'; // (at most the terminator, which may be set to '\0')
    values.push_back(&row[a]);
    if (last)
      return true;
    start = end + 1;
  }
}

bool
toFloat(const char* text, float& value)
{
  char* end = nullptr;
  value = std::strtof(text, &end);
  return end != text && *end == '\0';
}

bool
isNumber(const char* text)
{
  float ignored = 0.0f;
  return toFloat(text, ignored);
}

/// Length of a comment marker at the start of a line: '#', or '//' as CloudCompare writes before column names.
std::size_t
commentPrefix(const std::string& line)
{
  const std::size_t first = line.find_first_not_of(" \t");
  if (first == std::string::npos)
    return 0;
  if (line[first] == '#')
    return first + 1;
  if (line.compare(first, 2, "//") == 0)
    return first + 2;
  return 0;
}

/// What may come before the first row of a text cloud: comments, one line of column names, one point count (.pts).
struct TextPreamble
{
  std::vector<std::string> names;         ///< a line of names ("x,y,z,intensity")
  std::vector<std::string> comment_names; ///< names in a comment ("//X Y Z"), used when they fit the rows
  long long count = -1;                   ///< the point count of a .pts, -1 without one
};

/// Takes line into preamble when it is a comment, names or count line. \return false for a row (good or bad)
bool
takePreambleLine(const std::string& line, TextPreamble& preamble)
{
  const std::size_t prefix = commentPrefix(line);
  std::string body = line.substr(prefix);
  std::vector<const char*> values;
  const bool complete = splitRow(body, separatorOf(body), values);
  const bool all_names = !values.empty() && std::none_of(values.begin(), values.end(), isNumber);
  if (prefix > 0) {
    if (all_names && preamble.comment_names.empty())
      preamble.comment_names.assign(values.begin(), values.end());
    return true;
  }
  const bool integer = complete && values.size() == 1 && std::strspn(values[0], "0123456789") == std::strlen(values[0]);
  if (integer && preamble.count < 0 && preamble.names.empty()) {
    preamble.count = std::atoll(values[0]);
    return true;
  }
  if (all_names && preamble.names.empty()) {
    preamble.names.assign(values.begin(), values.end());
    return true;
  }
  return false;
}

/// How the columns of a text cloud map to fields.
struct TextColumns
{
  std::size_t count = 0;              ///< values per row
  std::vector<std::string> names;     ///< field name of each column
  std::vector<std::uint32_t> offsets; ///< byte offset of each column in a point (x, y, z first)
  std::size_t xyz[3] = {0, 1, 2};     ///< the columns of x, y, z
};

std::string
lowered(std::string s)
{
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// The columns from the first row and the preamble's names. \throws DataError
TextColumns
textColumns(const std::string& where, std::size_t values, const TextPreamble& preamble)
{
  if (values < 3)
    throw DataError(where + std::to_string(values) + " values; a row needs at least x, y and z");
  TextColumns c;
  c.count = values;
  if (!preamble.names.empty() && preamble.names.size() != values)
    throw DataError(where + "the header line names " + std::to_string(preamble.names.size()) +
                    " columns, the first row has " + std::to_string(values) + " values");
  const bool named = !preamble.names.empty();
  std::vector<std::string> names = named ? preamble.names : preamble.comment_names;
  if (names.size() != values)
    names.clear();
  const char* axes[3] = {"x", "y", "z"};
  std::size_t found[3] = {0, 1, 2};
  for (int a = 0; a < 3 && !names.empty(); ++a) {
    const auto it =
      std::find_if(names.begin(), names.end(), [&](const std::string& n) { return lowered(n) == axes[a]; });
    if (it == names.end() && named)
      throw DataError(where + "the header line names no '" + axes[a] + "' column");
    if (it == names.end())
      names.clear(); // (a comment that only looked like names: the columns are x, y, z, c3, ...)
    else
      found[a] = static_cast<std::size_t>(it - names.begin());
  }
  if (!names.empty())
    std::copy(found, found + 3, c.xyz);
  c.names.resize(values);
  c.offsets.resize(values);
  std::uint32_t next = 12;
  for (std::size_t k = 0; k < values; ++k) {
    c.names[k] = names.empty() ? "c" + std::to_string(k) : names[k];
    c.offsets[k] = next;
    for (int a = 0; a < 3; ++a)
      if (c.xyz[a] == k) {
        c.names[k] = axes[a];
        c.offsets[k] = static_cast<std::uint32_t>(4 * a);
      }
    if (c.offsets[k] == next)
      next += 4;
  }
  return c;
}

void
setTextFields(const TextColumns& c, pcl::PCLPointCloud2& blob)
{
  blob = pcl::PCLPointCloud2{};
  blob.fields.resize(c.count);
  for (std::size_t k = 0; k < c.count; ++k) {
    pcl::PCLPointField& f = blob.fields[k];
    f.name = c.names[k];
    f.offset = c.offsets[k];
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
  }
  std::sort(blob.fields.begin(), blob.fields.end(), [](const auto& a, const auto& b) { return a.offset < b.offset; });
  blob.point_step = static_cast<std::uint32_t>(4 * c.count);
  blob.height = 1;
}

/// Appends one row to blob.data. \throws DataError naming the line
void
appendTextRow(std::string& line, const std::string& where, char separator, const TextColumns& c,
              std::vector<const char*>& values, std::vector<std::uint8_t>& data)
{
  if (!splitRow(line, separator, values))
    throw DataError(where + "an empty value between two '" + std::string(1, separator) + "'");
  if (values.size() != c.count)
    throw DataError(where + std::to_string(values.size()) + " values, the first row has " + std::to_string(c.count));
  const std::size_t base = data.size();
  data.resize(base + 4 * c.count);
  for (std::size_t k = 0; k < c.count; ++k) {
    float v = 0.0f;
    if (!toFloat(values[k], v))
      throw DataError(where + "'" + printable(values[k], 20) + "' is not a number");
    std::memcpy(data.data() + base + c.offsets[k], &v, sizeof v);
  }
}

/// Whether the first bytes of a file read as a text cloud: printable, and a row of numbers after what may precede
/// it (comments, a names line, a count line).
bool
looksLikeText(const std::string& head, bool whole_file)
{
  for (const char ch : head) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r')
      return false;
  }
  std::istringstream in(head);
  TextPreamble preamble;
  std::vector<const char*> values;
  for (std::string line; std::getline(in, line);) {
    if (in.eof() && !whole_file)
      return false; // (a cut line)
    stripCR(line);
    if (isBlank(line) || takePreambleLine(line, preamble))
      continue;
    // (a row of numbers with too few or empty values is still text: the parser then names the line's fault)
    splitRow(line, separatorOf(line), values);
    return !values.empty() && std::all_of(values.begin(), values.end(), isNumber);
  }
  return false;
}

bool
looksLikePCD(const std::string& head)
{
  std::istringstream in(head);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# .PCD", 0) == 0)
      return true;
    if (line.empty() || line[0] == '#')
      continue;
    return line.rfind("VERSION", 0) == 0 || line.rfind("FIELDS", 0) == 0;
  }
  return false;
}

// --- PLY: the header is checked here, the data is read by pcl::PLYReader. ---

struct PlyProperty
{
  std::string name;
  std::uint8_t datatype = 0; ///< pcl::PCLPointField type; 0 for a list
  std::uint32_t size = 0;    ///< [bytes]; 0 for a list
};

struct PlyElement
{
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;

  bool hasList() const
  {
    return std::any_of(properties.begin(), properties.end(), [](const PlyProperty& p) { return p.size == 0; });
  }

  std::uint64_t recordBytes() const
  {
    std::uint64_t bytes = 0;
    for (const auto& p : properties)
      bytes += p.size;
    return bytes;
  }
};

struct PlyHeader
{
  std::string format; ///< ascii, binary_little_endian or binary_big_endian
  std::vector<PlyElement> elements;
  std::uint64_t data_offset = 0; ///< [bytes] where the data begins
  int lines = 0;                 ///< lines of the header
};

/// PLY's scalar type names (both spellings) as PCL types; false for an unknown name.
bool
plyScalarType(const std::string& type, PlyProperty& p)
{
  static const struct
  {
    const char* name[2];
    std::uint8_t datatype;
    std::uint32_t size;
  } kTypes[] = {
    {{"char", "int8"}, pcl::PCLPointField::INT8, 1},        {{"uchar", "uint8"}, pcl::PCLPointField::UINT8, 1},
    {{"short", "int16"}, pcl::PCLPointField::INT16, 2},     {{"ushort", "uint16"}, pcl::PCLPointField::UINT16, 2},
    {{"int", "int32"}, pcl::PCLPointField::INT32, 4},       {{"uint", "uint32"}, pcl::PCLPointField::UINT32, 4},
    {{"float", "float32"}, pcl::PCLPointField::FLOAT32, 4}, {{"double", "float64"}, pcl::PCLPointField::FLOAT64, 8}};
  for (const auto& t : kTypes)
    if (type == t.name[0] || type == t.name[1]) {
      p.datatype = t.datatype;
      p.size = t.size;
      return true;
    }
  return false;
}

/// The property of one "property ..." header line. \throws DataError (via bad)
template<typename Bad>
PlyProperty
plyProperty(std::istringstream& ls, const Bad& bad)
{
  PlyProperty p, ignored;
  std::string type;
  ls >> type;
  if (type == "list") {
    std::string count_type, item_type;
    ls >> count_type >> item_type;
    if (!plyScalarType(count_type, ignored) || !plyScalarType(item_type, ignored))
      throw bad("unknown list type '" + printable(count_type + " " + item_type) + "'");
  } else if (!plyScalarType(type, p)) {
    throw bad("unknown property type '" + printable(type) + "'");
  }
  if (!(ls >> p.name))
    throw bad("a property without a name");
  return p;
}

/// The header of a PLY file, checked: it is what PCL 1.13 crashes on (no vertex element, no end_header).
PlyHeader
readPlyHeader(const std::string& path)
{
  const std::string head = headBytes(path, kMaxPlyHeader);
  const auto bad = [&](const std::string& why) { return DataError(quoted(path) + " is not a valid PLY file: " + why); };
  PlyHeader h;
  for (std::size_t pos = 0;;) {
    const std::size_t eol = head.find('\n', pos);
    if (eol == std::string::npos)
      throw bad("no end_header line in its first " + std::to_string(kMaxPlyHeader / 1024) + " KB");
    std::string line = head.substr(pos, eol - pos);
    pos = eol + 1;
    stripCR(line);
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (++h.lines == 1 && key != "ply")
      throw bad("it does not start with 'ply'");
    if (key == "format") {
      ls >> h.format;
      if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian")
        throw bad("unknown format '" + printable(h.format) + "'");
    } else if (key == "element") {
      PlyElement e;
      long long count = -1;
      if (!(ls >> e.name >> count) || count < 0)
        throw bad("bad element line '" + printable(line) + "'");
      e.count = static_cast<std::uint64_t>(count);
      h.elements.push_back(e);
    } else if (key == "property") {
      if (h.elements.empty())
        throw bad("a property before any element");
      h.elements.back().properties.push_back(plyProperty(ls, bad));
    } else if (key == "end_header") {
      h.data_offset = pos;
      break;
    } else if (h.lines > 1 && !key.empty() && key != "comment" && key != "obj_info") {
      throw bad("unknown header line '" + printable(line) + "'");
    }
  }
  if (h.format.empty())
    throw bad("no format line");
  return h;
}

const PlyElement&
plyVertices(const std::string& path, const PlyHeader& h)
{
  const auto vertex =
    std::find_if(h.elements.begin(), h.elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == h.elements.end())
    throw DataError(quoted(path) + " is not a PLY point cloud: it has no 'vertex' element");
  for (const char* axis : {"x", "y", "z"})
    if (std::none_of(vertex->properties.begin(), vertex->properties.end(),
                     [&](const PlyProperty& p) { return p.name == axis && p.size > 0; }))
      throw DataError(quoted(path) + ": its vertices have no '" + axis + "' property");
  return *vertex;
}

/// Checks that every ascii data row is numbers, with as many as its element declares (PCL reads a word as NaN).
void
validatePlyAsciiRows(const std::string& path, const PlyHeader& h)
{
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(h.data_offset));
  int number = h.lines;
  std::string line;
  std::vector<const char*> values;
  const auto nextRow = [&] {
    while (std::getline(in, line)) {
      ++number;
      stripCR(line);
      if (!isBlank(line))
        return true;
    }
    return false;
  };
  for (const PlyElement& e : h.elements) {
    for (std::uint64_t i = 0; i < e.count; ++i) {
      if (!nextRow())
        throw DataError(quoted(path) + " is truncated: " + std::to_string(i) + " of the " + std::to_string(e.count) +
                        " '" + e.name + "' rows the header declares");
      const std::string where = quoted(path) + " line " + std::to_string(number) + ": ";
      splitRow(line, ' ', values);
      for (const char* v : values)
        if (!isNumber(v))
          throw DataError(where + "'" + printable(v, 20) + "' is not a number");
      if (!e.hasList() && values.size() != e.properties.size())
        throw DataError(where + std::to_string(values.size()) + " values, the header declares " +
                        std::to_string(e.properties.size()) + " per " + e.name);
    }
  }
  if (nextRow())
    throw DataError(quoted(path) + " line " + std::to_string(number) +
                    ": more data rows than the header's elements declare");
}

/// Checks that the file holds the data its header declares: the bytes up to the vertices' end (binary), each
/// element's rows (ascii, which takes a pass over the file but no memory).
void
checkPlyData(const std::string& path, const PlyHeader& h, const PlyElement& vertex, std::uint64_t file_size)
{
  if (vertex.count > std::numeric_limits<std::uint32_t>::max())
    throw DataError(quoted(path) + " declares " + std::to_string(vertex.count) +
                    " vertices, more than a PCL cloud holds (2^32 - 1)");
  if (h.format == "ascii")
    return validatePlyAsciiRows(path, h);
  // Where the vertices end is known when no element up to them has a list (faces usually come after).
  const std::uint64_t available = file_size - std::min(file_size, h.data_offset);
  std::uint64_t needed = 0;
  bool known = true;
  for (const PlyElement& e : h.elements) {
    known = known && !e.hasList();
    needed = saturatingSum(needed, saturatingProduct(e.count, e.recordBytes()));
    if (&e == &vertex)
      break;
  }
  if (known && available < needed)
    throw DataError(quoted(path) + " is truncated: " + std::to_string(available) + " of " + std::to_string(needed) +
                    " data bytes");
}

/// Runs a PCL reader with its console output silenced: PCL prints details through PCL_ERROR, we raise one error.
template<typename Read>
int
quietly(const Read& read)
{
  const auto level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  const int rc = read();
  pcl::console::setVerbosityLevel(level);
  return rc;
}

// --- Memory. ---

std::uint64_t
readNumber(const std::string& file)
{
  std::ifstream in(file);
  std::string text;
  if (!(in >> text) || text.find_first_not_of("0123456789") != std::string::npos)
    return kUnlimited; // (also "max": no limit)
  return std::stoull(text);
}

/// What the cgroup (v2) of this process may still allocate; kUnlimited without a limit.
std::uint64_t
cgroupHeadroom()
{
  std::ifstream self("/proc/self/cgroup");
  std::string line, dir;
  while (std::getline(self, line))
    if (line.rfind("0::", 0) == 0)
      dir = "/sys/fs/cgroup" + line.substr(3);
  if (dir.empty())
    return kUnlimited;
  const std::uint64_t limit = readNumber(dir + "/memory.max");
  const std::uint64_t used = readNumber(dir + "/memory.current");
  if (limit == kUnlimited || used == kUnlimited)
    return kUnlimited;
  return limit > used ? limit - used : 0;
}

/// PCL's datatype of a PCD field of type 'F', 'I' or 'U' and size 1, 2, 4 or 8 bytes. (Float16 and 8-bit floats
/// have no PCL type: 0, which blobToXYZ() refuses.)
std::uint8_t
pcdDatatype(char type, int size)
{
  if (type == 'F')
    return size == 8 ? pcl::PCLPointField::FLOAT64 : size == 4 ? pcl::PCLPointField::FLOAT32 : 0;
  if (type == 'I')
    return size == 1   ? pcl::PCLPointField::INT8
           : size == 2 ? pcl::PCLPointField::INT16
           : size == 4 ? pcl::PCLPointField::INT32
                       : pcl::PCLPointField::INT64;
  return size == 1   ? pcl::PCLPointField::UINT8
         : size == 2 ? pcl::PCLPointField::UINT16
         : size == 4 ? pcl::PCLPointField::UINT32
                     : pcl::PCLPointField::UINT64;
}

} // namespace

std::uint64_t
availableMemory()
{
  std::uint64_t bytes = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    if (key == "MemAvailable:") {
      std::uint64_t kb = 0;
      meminfo >> kb;
      bytes = kb * 1024;
      break;
    }
    meminfo.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  if (bytes == 0) {
    const long pages = ::sysconf(_SC_AVPHYS_PAGES), page_size = ::sysconf(_SC_PAGESIZE);
    bytes = (pages > 0 && page_size > 0) ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size)
                                         : kUnlimited;
  }
  bytes = std::min(bytes, cgroupHeadroom());
  struct rlimit limit
  {};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
    bytes = std::min<std::uint64_t>(bytes, limit.rlim_cur);
  return bytes;
}

void
requireMemory(const std::string& path, std::uint64_t bytes, std::uint64_t available)
{
  if (bytes <= available)
    return;
  char text[160];
  std::snprintf(text, sizeof text, "needs %.1f GB, have %.1f GB (memory for its points)",
                static_cast<double>(bytes) / 1e9, static_cast<double>(available) / 1e9);
  throw DataError(quoted(path) + ": " + text);
}

CloudFormat
detectCloudFormat(const std::string& path)
{
  const std::uint64_t size = requireReadableFile(path);
  const std::string head = headBytes(path, kSniffBytes);
  if (head.rfind("ply\n", 0) == 0 || head.rfind("ply\r\n", 0) == 0)
    return CloudFormat::ply;
  if (looksLikePCD(head))
    return CloudFormat::pcd;
  if (looksLikeText(head, size <= kSniffBytes))
    return CloudFormat::text;
  return CloudFormat::unknown;
}

void
loadTextCloud(const std::string& path, pcl::PCLPointCloud2& blob)
{
  const std::uint64_t size = requireReadableFile(path);
  std::ifstream in(path, std::ios::binary);
  std::string line;
  TextPreamble preamble;
  int number = 0;
  bool found_row = false;
  while (!found_row && std::getline(in, line)) {
    ++number;
    stripCR(line);
    found_row = !isBlank(line) && !takePreambleLine(line, preamble);
  }
  if (!found_row)
    throw DataError(quoted(path) + " has no row of numbers");
  const auto where = [&] { return quoted(path) + " line " + std::to_string(number) + ": "; };
  const char separator = separatorOf(line);
  std::vector<const char*> values;
  std::string first = line;
  if (!splitRow(first, separator, values))
    throw DataError(where() + "an empty value between two '" + std::string(1, separator) + "'");
  const TextColumns columns = textColumns(where(), values.size(), preamble);
  setTextFields(columns, blob);
  // The row count, estimated from the lines of the first 64 KB, gives the memory the points will need.
  const std::string sample = headBytes(path, kRowSampleBytes);
  const auto lines =
    static_cast<std::uint64_t>(std::max<std::ptrdiff_t>(1, std::count(sample.begin(), sample.end(), '\n')));
  const std::uint64_t rows = saturatingProduct(size, lines) / std::max<std::uint64_t>(1, sample.size()) + 1;
  requireMemory(path, saturatingProduct(rows, blob.point_step));
  blob.data.reserve(static_cast<std::size_t>(rows) * blob.point_step);
  appendTextRow(line, where(), separator, columns, values, blob.data);
  while (std::getline(in, line)) {
    ++number;
    stripCR(line);
    if (!isBlank(line) && commentPrefix(line) == 0)
      appendTextRow(line, where(), separator, columns, values, blob.data);
  }
  blob.width = static_cast<std::uint32_t>(blob.data.size() / blob.point_step);
  blob.row_step = blob.width * blob.point_step;
  blob.is_dense = false; // (not known without a pass over the points; blobToXYZ() finds the NaNs)
  if (preamble.count >= 0 && static_cast<long long>(blob.width) != preamble.count)
    throw DataError(quoted(path) + " has " + std::to_string(blob.width) + " rows, but its first line declares " +
                    std::to_string(preamble.count) + " points");
}

void
loadPLY(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin, Eigen::Quaternionf* orientation)
{
  const std::uint64_t size = requireReadableFile(path);
  const PlyHeader header = readPlyHeader(path);
  const PlyElement& vertex = plyVertices(path, header);
  checkPlyData(path, header, vertex, size);
  requireMemory(path, saturatingProduct(vertex.count, vertex.recordBytes()));
  pcl::PLYReader reader;
  Eigen::Vector4f o = Eigen::Vector4f::Zero();
  Eigen::Quaternionf q = Eigen::Quaternionf::Identity();
  int version = 0;
  if (quietly([&] { return reader.read(path, blob, o, q, version); }) < 0)
    throw DataError(quoted(path) + " is not a valid PLY file (pcl::PLYReader could not read its data)");
  const std::size_t expected = static_cast<std::size_t>(blob.width) * blob.height * blob.point_step;
  if (blob.data.size() < expected)
    throw DataError(quoted(path) + " is truncated: " + std::to_string(blob.data.size()) + " of " +
                    std::to_string(expected) + " data bytes");
  if (origin)
    *origin = o;
  if (orientation)
    *orientation = q;
}

void
loadCloud(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin, Eigen::Quaternionf* orientation)
{
  loadPCD(path, blob, origin, orientation); // (loadPCD() is the dispatcher: its first name)
}

void
loadCloudHeader(const std::string& path, pcl::PCLPointCloud2& blob)
{
  const CloudFormat format = detectCloudFormat(path);
  if (format == CloudFormat::pcd) {
    detail::readPCDHeader(path, blob);
  } else if (format != CloudFormat::ply) {
    detail::loadNonPCD(path, format, blob, nullptr, nullptr); // text has no header; unknown throws
  } else {
    const PlyHeader h = readPlyHeader(path);
    const PlyElement& vertex = plyVertices(path, h);
    checkPlyData(path, h, vertex, requireReadableFile(path));
    blob = pcl::PCLPointCloud2{};
    for (const PlyProperty& p : vertex.properties) {
      if (p.size == 0)
        continue;
      pcl::PCLPointField f;
      f.name = p.name;
      f.offset = blob.point_step;
      f.datatype = p.datatype;
      f.count = 1;
      blob.fields.push_back(f);
      blob.point_step += p.size;
    }
    blob.width = static_cast<std::uint32_t>(vertex.count);
    blob.height = 1;
    blob.row_step = blob.width * blob.point_step;
  }
}

namespace detail {

void
loadNonPCD(const std::string& path, CloudFormat format, pcl::PCLPointCloud2& blob, Eigen::Vector4f* origin,
           Eigen::Quaternionf* orientation)
{
  if (format == CloudFormat::ply)
    return loadPLY(path, blob, origin, orientation);
  if (format != CloudFormat::text) {
    if (requireReadableFile(path) == 0)
      throw DataError(quoted(path) + " is empty");
    throw DataError(quoted(path) + " is not a PCD, PLY or text point cloud (it starts with no PCD header, no 'ply' "
                                   "and no row of numbers)");
  }
  loadTextCloud(path, blob);
  if (origin)
    *origin = Eigen::Vector4f::Zero();
  if (orientation)
    *orientation = Eigen::Quaternionf::Identity();
}

pcl::PCLPointCloud2
pcdHeaderBlob(const PcdHeader& header)
{
  pcl::PCLPointCloud2 blob;
  for (std::size_t i = 0; i < header.fields.size(); ++i) {
    pcl::PCLPointField& f = blob.fields.emplace_back();
    f.name = header.fields[i];
    f.offset = blob.point_step;
    f.datatype = pcdDatatype(header.types[i], header.sizes[i]);
    f.count = static_cast<std::uint32_t>(header.counts[i]);
    blob.point_step += static_cast<std::uint32_t>(header.sizes[i] * header.counts[i]);
  }
  blob.width = static_cast<std::uint32_t>(header.width);
  blob.height = static_cast<std::uint32_t>(header.height);
  blob.row_step = blob.width * blob.point_step;
  return blob;
}

} // namespace detail

} // namespace roomscan
