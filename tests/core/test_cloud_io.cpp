// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <unistd.h>

namespace {

std::string
out(const std::string& name)
{
  return std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/" + name;
}

void
writeText(const std::string& path, const std::string& text)
{
  std::ofstream(path, std::ios::binary) << text;
}

} // namespace

TEST(CloudIo, MissingFileIsAnIoErrorNamingThePath)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  try {
    roomscan::loadXYZ("/nonexistent/x.pcd", cloud);
    FAIL() << "no exception";
  } catch (const roomscan::IOError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.pcd"), std::string::npos);
  }
}

TEST(CloudIo, TruncatedBinaryPcdIsADataError)
{
  pcl::PointCloud<pcl::PointXYZ> cloud(100, 1);
  for (auto& p : cloud)
    p.getVector3fMap() = Eigen::Vector3f(1, 2, 3);
  const std::string full = out("full.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(full, cloud), 0);
  const std::string text = roomscan::readFile(full);
  writeText(out("truncated.pcd"), text.substr(0, text.size() - 500));
  pcl::PointCloud<pcl::PointXYZ> back;
  EXPECT_THROW(roomscan::loadXYZ(out("truncated.pcd"), back), roomscan::DataError);
  writeText(out("garbage.pcd"), "this is not a pcd file\n");
  EXPECT_THROW(roomscan::loadXYZ(out("garbage.pcd"), back), roomscan::DataError);
}

TEST(CloudIo, TruncatedAsciiPcdIsADataError)
{
  writeText(out("short_ascii.pcd"), "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                    "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n1 2 3\n4 5 6\n");
  pcl::PointCloud<pcl::PointXYZ> back;
  EXPECT_THROW(roomscan::loadXYZ(out("short_ascii.pcd"), back), roomscan::DataError);
}

TEST(CloudIo, NanAndZeroPointsBecomeInvalidAndTheCloudStaysOrganized)
{
  pcl::PointCloud<pcl::PointXYZ> cloud(3, 2);
  for (auto& p : cloud)
    p.getVector3fMap() = Eigen::Vector3f(1, 1, 1);
  cloud.at(0, 0).getVector3fMap() = Eigen::Vector3f::Zero();
  cloud.at(1, 1).x = std::numeric_limits<float>::quiet_NaN();
  cloud.at(2, 1).z = std::numeric_limits<float>::infinity();
  cloud.is_dense = false;
  ASSERT_EQ(pcl::io::savePCDFileASCII(out("holes.pcd"), cloud), 0);
  pcl::PointCloud<pcl::PointXYZ> back;
  roomscan::loadXYZ(out("holes.pcd"), back);
  ASSERT_EQ(back.width, 3u);
  ASSERT_EQ(back.height, 2u);
  EXPECT_FALSE(back.is_dense);
  EXPECT_TRUE(std::isnan(back.at(0, 0).x));
  EXPECT_TRUE(std::isnan(back.at(1, 1).y));
  EXPECT_TRUE(std::isnan(back.at(2, 1).z));
  EXPECT_FLOAT_EQ(back.at(1, 0).x, 1.0f);
  roomscan::loadXYZ(out("holes.pcd"), back, /*zero_is_invalid=*/false);
  EXPECT_FLOAT_EQ(back.at(0, 0).x, 0.0f);
}

TEST(CloudIo, CloudWithoutXyzIsADataError)
{
  writeText(out("noxyz.pcd"), "VERSION .7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\n"
                              "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n");
  pcl::PointCloud<pcl::PointXYZ> back;
  try {
    roomscan::loadXYZ(out("noxyz.pcd"), back);
    FAIL();
  } catch (const roomscan::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no 'x' field"), std::string::npos) << e.what();
  }
}

TEST(CloudIo, PlanesRoundTripThroughJson)
{
  roomscan::Plane p;
  p.id = 3;
  p.normal = Eigen::Vector3f(0, 0.6f, 0.8f);
  p.d = 1.5f;
  p.centroid = {1, 2, 3};
  p.rect_min = {-1, -2};
  p.rect_max = {3, 4};
  p.outline = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  p.label = roomscan::PlaneClass::wall;
  nlohmann::json doc;
  doc["planes"] = {roomscan::toJson(p)};
  roomscan::writeFileAtomic(out("planes.json"), doc.dump());
  const auto planes = roomscan::loadPlanesJson(out("planes.json"));
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_EQ(planes[0].id, 3);
  EXPECT_TRUE(planes[0].normal.isApprox(p.normal));
  EXPECT_FLOAT_EQ(planes[0].d, 1.5f);
  EXPECT_EQ(planes[0].outline.size(), 3u);
  EXPECT_EQ(planes[0].label, roomscan::PlaneClass::wall);
  writeText(out("bad_planes.json"), "{\"planes\": [{\"id\": 1}]}");
  EXPECT_THROW(roomscan::loadPlanesJson(out("bad_planes.json")), roomscan::DataError);
  writeText(out("notjson.json"), "{{{");
  EXPECT_THROW(roomscan::loadPlanesJson(out("notjson.json")), roomscan::DataError);
}

TEST(CloudIo, PlanesFilesReadTheShapesOfExtractShapes)
{
  // The cylinders and cuboids arrays as `roomscan extract --shapes` writes them; a bad entry names its array and index.
  const std::string good = R"({"planes": [], "cylinders": [{"id": 2, "axis_point": [1, 2, 0], "axis": [0, 0, 1],
    "radius": 0.25, "extent": [0, 0.8], "points": 400, "rms": 0.01}], "cuboids": [{"id": 0, "center": [3, 0, 0.4],
    "size": [0.6, 1.2, 0.8], "axes": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], "planes": [4, 5], "class": "table"}]})";
  writeText(out("shapes.json"), good);
  const roomscan::PlanesFile f = roomscan::loadPlanesFile(out("shapes.json"));
  ASSERT_EQ(f.cylinders.size(), 1u);
  EXPECT_EQ(f.cylinders[0].id, 2);
  EXPECT_TRUE(f.cylinders[0].axis_point.isApprox(Eigen::Vector3f(1, 2, 0)));
  EXPECT_FLOAT_EQ(f.cylinders[0].radius, 0.25f);
  EXPECT_FLOAT_EQ(f.cylinders[0].extent.y(), 0.8f);
  ASSERT_EQ(f.cuboids.size(), 1u);
  EXPECT_TRUE(f.cuboids[0].axes.row(1).isApprox(Eigen::RowVector3f(-1, 0, 0)));
  EXPECT_TRUE(f.cuboids[0].size.isApprox(Eigen::Vector3f(0.6f, 1.2f, 0.8f)));
  EXPECT_EQ(f.cuboids[0].label, roomscan::PlaneClass::table);
  // A planes file without shapes has none.
  writeText(out("no_shapes.json"), R"({"planes": []})");
  EXPECT_TRUE(roomscan::loadPlanesFile(out("no_shapes.json")).cylinders.empty());
  const std::vector<std::pair<std::string, std::string>> bad = {
    {R"({"cylinders": [{"id": 0, "axis_point": [0, 0, 0], "axis": [0, 0, 2], "radius": 1, "extent": [0, 1]}]})",
     "cylinders[0]: axis is not a unit vector"},
    {R"({"cylinders": [{"id": 0, "axis_point": [0, 0, 0], "axis": [0, 0, 1], "radius": -1, "extent": [0, 1]}]})",
     "cylinders[0]: radius must be > 0"},
    {R"({"cuboids": [{"id": 0, "center": [0, 0, 0], "size": [1, 1, 1], "axes": [[1, 0, 0], [1, 0, 0], [0, 0, 1]]}]})",
     "cuboids[0]: axes are not three orthonormal unit vectors"},
    {R"({"cuboids": [{"id": 0, "center": [0, 0, 0], "size": [1, 1, 1]}]})", "cuboids[0]: "},
    {R"({"cylinders": {"id": 0}})", "'cylinders' is not an array"}};
  for (const auto& [text, message] : bad) {
    writeText(out("bad_shapes.json"), text);
    try {
      roomscan::loadPlanesFile(out("bad_shapes.json"));
      ADD_FAILURE() << "no error for " << text;
    } catch (const roomscan::DataError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST(CloudIo, LabelsRoundTripAndRejectGarbage)
{
  roomscan::saveLabels(out("labels.txt"), {-1, 0, 5, 2});
  EXPECT_EQ(roomscan::loadLabels(out("labels.txt")), (std::vector<int>{-1, 0, 5, 2}));
  writeText(out("bad_labels.txt"), "1\nfoo\n");
  EXPECT_THROW(roomscan::loadLabels(out("bad_labels.txt")), roomscan::DataError);
}

TEST(CloudIo, LabelledCloudsKeepTheirFieldsAndReadBackInPcl)
{
  // A cloud with x y z intensity and an old label field: the output replaces the label, adds rgb, and every value
  // reads back through PCL's own reader (by field name, so a field written at the wrong offset fails).
  pcl::PointCloud<pcl::PointXYZL> in;
  for (int i = 0; i < 5; ++i) {
    pcl::PointXYZL p;
    p.x = 0.5f * static_cast<float>(i);
    p.y = -1.0f;
    p.z = 2.0f + static_cast<float>(i);
    p.label = 99;
    in.push_back(p);
  }
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(in, blob);
  const std::vector<int> labels = {0, -1, 1, 1, 0};
  const std::vector<std::uint32_t> colors = {0x112233, 0x445566};
  pcl::PCLPointCloud2 labelled;
  roomscan::withLabelFields(blob, labels, labelled, &colors);
  const std::string path = out("labelled.pcd");
  roomscan::savePCD(path, labelled, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity());
  pcl::PCLPointCloud2 back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  int label_fields = 0;
  for (const auto& f : back.fields)
    label_fields += f.name == "label" ? 1 : 0;
  EXPECT_EQ(label_fields, 1) << "the old label field is replaced, not kept beside the new one";
  pcl::PointCloud<pcl::PointXYZRGB> colored;
  pcl::fromPCLPointCloud2(back, colored);
  ASSERT_EQ(colored.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(colored[i].getVector3fMap(), in[i].getVector3fMap()) << "point " << i;
    const std::uint32_t expected = labels[i] >= 0 ? colors[labels[i]] : roomscan::labelColor(-1);
    EXPECT_EQ(colored[i].rgba & 0xFFFFFFu, expected & 0xFFFFFFu) << "point " << i;
  }
  // The label as PCL's uint32 field, read through its offset in the file's own field list; cast to int32, no plane
  // is -1 as in label text files.
  const auto label =
    std::find_if(back.fields.begin(), back.fields.end(), [](const auto& f) { return f.name == "label"; });
  ASSERT_NE(label, back.fields.end());
  EXPECT_EQ(label->datatype, pcl::PCLPointField::UINT32);
  for (std::size_t i = 0; i < 5; ++i) {
    std::int32_t l = 0;
    std::memcpy(&l, back.data.data() + i * back.point_step + label->offset, 4);
    EXPECT_EQ(l, labels[i]) << "point " << i;
  }
}

namespace {

/** What PCL printed on stderr while f ran (its console writes there; the "Failed to find match" of a field that
  * fromPCLPointCloud2 could not map among it). */
template<typename F>
std::string
stderrOf(F&& f)
{
  const std::string path = out("stderr.txt");
  std::fflush(stderr);
  const int saved = ::dup(2);
  std::FILE* file = std::fopen(path.c_str(), "w");
  ::dup2(::fileno(file), 2);
  f();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::fclose(file);
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/** The size of a PCD file's header (through "DATA binary\n") and the header's lines. */
std::size_t
headerSize(const std::string& path, std::string* header = nullptr)
{
  std::ifstream in(path, std::ios::binary);
  std::string line, text;
  while (std::getline(in, line)) {
    text += line + "\n";
    if (line.rfind("DATA", 0) == 0)
      break;
  }
  if (header)
    *header = text;
  return text.size();
}

/** The size of a file. */
std::size_t
fileSize(const std::string& path)
{
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  return static_cast<std::size_t>(in.tellg());
}

} // namespace

TEST(CloudIo, LabelledPcdsReadIntoPclLabelTypesWithEveryLabel)
{
  // An organized 4 x 3 PointScan cloud (PCL_ADD_POINT4D's padding and a gap before `line`): labelled, written,
  // and read into PCL's PointXYZL and PointXYZRGBL, whose uint32 label a signed field would not match (PCL prints
  // "Failed to find match for field 'label'" and reads 0).
  pcl::PointCloud<roomscan::PointScan> scan(4, 3);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    scan[i].getVector3fMap() = Eigen::Vector3f(0.25f * static_cast<float>(i), -1.0f, 3.0f);
    scan[i].range = 1.0f;
    scan[i].tilt = 0.0f;
    scan[i].beam = static_cast<std::uint16_t>(i % 4);
    scan[i].line = static_cast<std::uint32_t>(i / 4);
  }
  pcl::PCLPointCloud2 blob, labelled;
  pcl::toPCLPointCloud2(scan, blob);
  const std::vector<int> labels = {0, -1, 2, 7, 1, 1, -1, 0, 3, 2, 2, -1};
  roomscan::withLabelFields(blob, labels, labelled);
  const std::string path = out("labelled_scan.pcd");
  roomscan::savePCD(path, labelled);
  std::string header;
  const std::size_t header_bytes = headerSize(path, &header);
  EXPECT_EQ(header.find(" _"), std::string::npos) << header;
  EXPECT_NE(header.find("FIELDS x y z range tilt beam line label rgb\n"), std::string::npos) << header;
  EXPECT_NE(header.find("TYPE F F F F F U U U F\n"), std::string::npos) << header;
  EXPECT_NE(header.find("SIZE 4 4 4 4 4 2 4 4 4\n"), std::string::npos) << header;
  EXPECT_NE(header.find("COUNT 1 1 1 1 1 1 1 1 1\n"), std::string::npos) << header;
  EXPECT_NE(header.find("WIDTH 4\nHEIGHT 3\n"), std::string::npos) << header;
  EXPECT_EQ(fileSize(path), header_bytes + 12 * 34) << "exactly the points the header declares";
  pcl::PointCloud<pcl::PointXYZL> xyzl;
  pcl::PointCloud<pcl::PointXYZRGBL> xyzrgbl;
  const std::string printed = stderrOf([&] {
    ASSERT_EQ(pcl::io::loadPCDFile(path, xyzl), 0);
    ASSERT_EQ(pcl::io::loadPCDFile(path, xyzrgbl), 0);
  });
  EXPECT_EQ(printed.find("Failed to find match"), std::string::npos) << printed;
  ASSERT_EQ(xyzl.size(), 12u);
  ASSERT_EQ(xyzrgbl.size(), 12u);
  EXPECT_EQ(xyzl.width, 4u);
  EXPECT_EQ(xyzl.height, 3u);
  for (std::size_t i = 0; i < 12; ++i) {
    const std::uint32_t expected = labels[i] >= 0 ? static_cast<std::uint32_t>(labels[i]) : roomscan::kNoPlaneLabel;
    EXPECT_EQ(xyzl[i].label, expected) << "point " << i;
    EXPECT_EQ(xyzrgbl[i].label, expected) << "point " << i;
    EXPECT_EQ(static_cast<std::int32_t>(xyzl[i].label), labels[i]) << "point " << i;
    EXPECT_EQ(xyzl[i].getVector3fMap(), scan[i].getVector3fMap()) << "point " << i;
    EXPECT_EQ(xyzrgbl[i].rgba & 0xFFFFFFu, roomscan::labelColor(labels[i])) << "point " << i;
  }
  EXPECT_EQ(roomscan::kNoPlaneLabel, 4294967295u);
}

TEST(CloudIo, AnIntFieldBesideTheLabelsReadsBackInPclAndReplacesOneOfItsName)
{
  // map --shapes keeps the cylinder of each point beside its plane label: an int32 field, -1 for none, that PCL's
  // reader finds by name; the other fields keep their values and a field of the same name is replaced.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (int i = 0; i < 4; ++i)
    xyz.push_back(pcl::PointXYZ(0.5f * static_cast<float>(i), 1.0f, -2.0f));
  pcl::PCLPointCloud2 blob, labelled, once, twice;
  pcl::toPCLPointCloud2(xyz, blob);
  roomscan::withLabelFields(blob, {3, -1, 0, 3}, labelled);
  roomscan::withIntField(labelled, "cylinder", {0, 0, 1, 0}, once);
  const std::vector<int> cylinders = {-1, 7, 1000, -1};
  roomscan::withIntField(once, "cylinder", cylinders, twice);
  EXPECT_THROW(roomscan::withIntField(labelled, "cylinder", {1, 2}, once), std::invalid_argument);
  EXPECT_THROW(roomscan::withIntField(labelled, "", cylinders, once), std::invalid_argument);
  const std::string path = out("cylinder_field.pcd");
  roomscan::savePCD(path, twice);
  std::string header;
  headerSize(path, &header);
  EXPECT_NE(header.find("FIELDS x y z label rgb cylinder\n"), std::string::npos) << header;
  EXPECT_NE(header.find("TYPE F F F U F I\n"), std::string::npos) << header;
  pcl::PCLPointCloud2 back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  const auto field = std::find_if(back.fields.begin(), back.fields.end(),
                                  [](const pcl::PCLPointField& f) { return f.name == "cylinder"; });
  ASSERT_NE(field, back.fields.end());
  EXPECT_EQ(field->datatype, pcl::PCLPointField::INT32);
  pcl::PointCloud<pcl::PointXYZL> xyzl;
  pcl::fromPCLPointCloud2(back, xyzl);
  ASSERT_EQ(xyzl.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    std::int32_t c = 0;
    std::memcpy(&c, back.data.data() + i * back.point_step + field->offset, 4);
    EXPECT_EQ(c, cylinders[i]) << "point " << i;
    EXPECT_EQ(xyzl[i].getVector3fMap(), xyz[i].getVector3fMap()) << "point " << i;
  }
  EXPECT_EQ(xyzl[0].label, 3u);
  EXPECT_EQ(xyzl[1].label, roomscan::kNoPlaneLabel);
}

TEST(CloudIo, SavedPcdsHoldExactlyTheirPointsWithoutPadding)
{
  // A PointScan cloud through the typed savePCD (the path of simulate, smooth and replay): no "_" field, the
  // fields packed, nothing after the last point, and every value read back by PCL into the padded struct.
  pcl::PointCloud<roomscan::PointScan> scan(361, 3);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    scan[i].getVector3fMap() = Eigen::Vector3f(static_cast<float>(i), 0.5f, -2.0f);
    scan[i].range = 0.125f * static_cast<float>(i);
    scan[i].tilt = -0.5f;
    scan[i].beam = static_cast<std::uint16_t>(i % 361);
    scan[i].line = static_cast<std::uint32_t>(i / 361 + 70000);
  }
  scan.sensor_origin_ = Eigen::Vector4f(0.1f, -2.0f, 1.5f, 0.0f);
  scan.sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitZ()));
  const std::string path = out("scan_packed.pcd");
  roomscan::savePCD(path, scan);
  std::string header;
  const std::size_t header_bytes = headerSize(path, &header);
  EXPECT_EQ(header.find(" _"), std::string::npos) << header;
  EXPECT_EQ(fileSize(path), header_bytes + scan.size() * 26) << header;
  pcl::PointCloud<roomscan::PointScan> back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  ASSERT_EQ(back.width, 361u);
  ASSERT_EQ(back.height, 3u);
  EXPECT_TRUE(back.sensor_origin_.isApprox(scan.sensor_origin_));
  EXPECT_TRUE(back.sensor_orientation_.isApprox(scan.sensor_orientation_));
  for (std::size_t i = 0; i < scan.size(); ++i) {
    EXPECT_EQ(back[i].getVector3fMap(), scan[i].getVector3fMap()) << "point " << i;
    EXPECT_EQ(back[i].range, scan[i].range) << "point " << i;
    EXPECT_EQ(back[i].tilt, scan[i].tilt) << "point " << i;
    EXPECT_EQ(back[i].beam, scan[i].beam) << "point " << i;
    EXPECT_EQ(back[i].line, scan[i].line) << "point " << i;
  }
  // A blob whose fields do not fit its points, or whose data is short, is refused and leaves no file.
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(scan, blob);
  blob.data.resize(blob.data.size() - 1);
  const std::string bad = out("short_blob.pcd");
  std::remove(bad.c_str());
  EXPECT_THROW(roomscan::savePCD(bad, blob), std::invalid_argument);
  EXPECT_FALSE(std::ifstream(bad).good());
  blob.data.resize(blob.data.size() + 1);
  blob.fields.back().offset = blob.point_step - 2;
  EXPECT_THROW(roomscan::savePCD(bad, blob), std::invalid_argument);
}

TEST(CloudIo, CoordinatesOfEveryNumericTypeAreReadAndOthersRejected)
{
  // x, y, z as float64, int16, uint8, int32 and float32 in one blob: every value read, none as zero.
  pcl::PCLPointCloud2 blob;
  blob.width = 2;
  blob.height = 1;
  auto field = [&](const char* name, std::uint32_t offset, std::uint8_t datatype) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = datatype;
    f.count = 1;
    blob.fields.push_back(f);
  };
  field("x", 0, pcl::PCLPointField::FLOAT64);
  field("y", 8, pcl::PCLPointField::INT16);
  field("z", 10, pcl::PCLPointField::UINT8);
  blob.point_step = 11;
  blob.row_step = 22;
  blob.data.resize(22);
  const double x[2] = {1.25, -3.5};
  const std::int16_t y[2] = {-7, 300};
  const std::uint8_t z[2] = {2, 250};
  for (int i = 0; i < 2; ++i) {
    std::memcpy(&blob.data[11 * i], &x[i], 8);
    std::memcpy(&blob.data[11 * i + 8], &y[i], 2);
    blob.data[11 * i + 10] = z[i];
  }
  pcl::PointCloud<pcl::PointXYZ> cloud;
  roomscan::blobToXYZ(blob, cloud);
  ASSERT_EQ(cloud.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FLOAT_EQ(cloud[i].x, static_cast<float>(x[i]));
    EXPECT_FLOAT_EQ(cloud[i].y, static_cast<float>(y[i]));
    EXPECT_FLOAT_EQ(cloud[i].z, static_cast<float>(z[i]));
  }
  // A type PCL does not know (float16 in a PCD header), two values per coordinate, or a field beyond the point.
  pcl::PCLPointCloud2 bad = blob;
  bad.fields[1].datatype = 255;
  EXPECT_THROW(
    {
      try {
        roomscan::blobToXYZ(bad, cloud);
      } catch (const roomscan::DataError& e) {
        EXPECT_NE(std::string(e.what()).find("field 'y'"), std::string::npos) << e.what();
        throw;
      }
    },
    roomscan::DataError);
  bad = blob;
  bad.fields[2].count = 2;
  EXPECT_THROW(roomscan::blobToXYZ(bad, cloud), roomscan::DataError);
  bad = blob;
  bad.fields[0].offset = 6;
  EXPECT_THROW(roomscan::blobToXYZ(bad, cloud), roomscan::DataError);
  bad = blob;
  bad.data.resize(15);
  EXPECT_THROW(roomscan::blobToXYZ(bad, cloud), roomscan::DataError);
}
