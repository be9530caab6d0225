// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/sim/scene.h>

#include <nlohmann/json.hpp>
#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/vtk_lib_io.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sys/stat.h>

namespace roomscan {

namespace {

constexpr double kDeg = M_PI / 180.0;

/** Reads one primitive's fields and raises errors that name the scene, the primitive and the field. */
class Reader
{
public:
  Reader(const nlohmann::json& j, const std::string& source, std::size_t index) : j_(j), source_(source)
  {
    if (!j.is_object())
      fail("is not a JSON object");
    type_ = j.contains("type") && j["type"].is_string() ? j["type"].get<std::string>() : "";
    id_ = j.contains("id") && j["id"].is_string() ? j["id"].get<std::string>() : type_ + "#" + std::to_string(index);
    index_ = index;
  }

  [[noreturn]] void fail(const std::string& what) const
  {
    throw DataError("scene '" + source_ + "': primitive " + std::to_string(index_) + " ('" + id_ + "'" +
                    (type_.empty() ? "" : ", " + type_) + "): " + what);
  }

  const std::string& type() const { return type_; }
  const std::string& id() const { return id_; }
  bool has(const char* key) const { return j_.contains(key); }

  double number(const char* key, bool positive) const
  {
    if (!j_.contains(key))
      fail(std::string("missing '") + key + "'");
    if (!j_[key].is_number())
      fail(std::string("'") + key + "' must be a number");
    const double v = j_[key].get<double>();
    if (!std::isfinite(v) || (positive && v <= 0.0))
      fail(std::string("'") + key + "' must be " + (positive ? "positive" : "finite") + ", got " + j_[key].dump());
    return v;
  }

  double numberOr(const char* key, double fallback) const { return j_.contains(key) ? number(key, false) : fallback; }

  Eigen::Vector3d vec3(const char* key, bool positive = false) const
  {
    if (!j_.contains(key))
      fail(std::string("missing '") + key + "'");
    return parseVec3(j_[key], key, positive);
  }

  Eigen::Vector3d parseVec3(const nlohmann::json& a, const std::string& key, bool positive) const
  {
    if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
      fail("'" + key + "' must be an array of 3 numbers, got " + a.dump());
    const Eigen::Vector3d v(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
    if (!v.allFinite() || (positive && (v.array() <= 0.0).any()))
      fail("'" + key + "' must be 3 " + (positive ? "positive" : "finite") + " numbers, got " + a.dump());
    return v;
  }

  PlaneClass label(const nlohmann::json& v, PlaneClass fallback) const
  {
    if (v.is_null())
      return fallback;
    if (!v.is_string())
      fail("class must be a string");
    try {
      const PlaneClass c = planeClassFromString(v.get<std::string>());
      return c == PlaneClass::unknown ? PlaneClass::other : c;
    } catch (const std::invalid_argument&) {
      fail("unknown class '" + v.get<std::string>() +
           "' (valid: floor, ceiling, wall, door, table, cupboard, window, other)");
    }
  }

  PlaneClass label(PlaneClass fallback = PlaneClass::other) const
  {
    return label(j_.contains("class") ? j_["class"] : nlohmann::json(), fallback);
  }

  const nlohmann::json& json() const { return j_; }

private:
  const nlohmann::json& j_;
  const std::string& source_;
  std::string type_, id_;
  std::size_t index_ = 0;
};

Eigen::Matrix3d
yawRotation(double yaw)
{
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

bool
isFile(const std::string& p)
{
  struct stat st
  {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

const char* const kBoxFaces[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

/** What the primitives of a scene add up to, in scene order: the faces (ground truth), the shapes that realise them,
  * the solids and the room boxes. Scene::fromJson() moves them into the scene. */
struct SceneParts
{
  struct Room
  {
    Eigen::Vector3d center, half; ///< [m]
    double yaw;                   ///< [rad]
  };
  std::vector<SceneFace> faces;
  std::vector<Shape> shapes;
  SceneSolids solids;
  std::vector<Room> rooms;

  /** \return the new face's id */
  int addFace(const std::string& name, PlaneClass label, bool planar, const Eigen::Vector3d& n, double d)
  {
    SceneFace f;
    f.id = static_cast<int>(faces.size());
    f.name = name;
    f.label = label;
    f.planar = planar;
    f.normal = n;
    f.d = d;
    faces.push_back(f);
    return f.id;
  }

  /** A planar face o + a e1 + b e2 (a, b in [0, 1]) with holes given in metres along e1 and e2. */
  void addParallelogram(const std::string& name, PlaneClass label, const Eigen::Vector3d& o, const Eigen::Vector3d& e1,
                        const Eigen::Vector3d& e2, const std::vector<Eigen::Vector4d>& holes_m, const Reader& r)
  {
    const Eigen::Vector3d n = e1.cross(e2).normalized();
    Shape s;
    s.type = Shape::Type::parallelogram;
    s.face = addFace(name, label, true, n, n.dot(o));
    s.o = o;
    s.e1 = e1;
    s.e2 = e2;
    const double lu = e1.norm(), lv = e2.norm();
    for (const auto& h : holes_m) {
      if (!(h[0] < h[2] && h[1] < h[3]) || h[0] < 0 || h[1] < 0 || h[2] > lu + 1e-9 || h[3] > lv + 1e-9)
        r.fail("hole [" + std::to_string(h[0]) + ", " + std::to_string(h[1]) + ", " + std::to_string(h[2]) + ", " +
               std::to_string(h[3]) + "] is not inside the face '" + name + "' (" + std::to_string(lu) + " x " +
               std::to_string(lv) + " m)");
      s.holes.emplace_back(h[0] / lu, h[1] / lv, h[2] / lu, h[3] / lv);
    }
    shapes.push_back(std::move(s));
  }
};

/** A hole [u0, v0, u1, v1] [m]. */
Eigen::Vector4d
parseHole(const nlohmann::json& a, const Reader& r)
{
  if (!a.is_array() || a.size() != 4)
    r.fail("a hole must be [u0, v0, u1, v1], got " + a.dump());
  Eigen::Vector4d h;
  for (int k = 0; k < 4; ++k) {
    if (!a[k].is_number())
      r.fail("a hole must be [u0, v0, u1, v1], got " + a.dump());
    h[k] = a[k].get<double>();
  }
  return h;
}

/** The holes of a room, by the name of the face they are in. */
std::map<std::string, std::vector<Eigen::Vector4d>>
readRoomHoles(const Reader& r)
{
  std::map<std::string, std::vector<Eigen::Vector4d>> holes;
  if (!r.has("holes"))
    return holes;
  if (!r.json()["holes"].is_array())
    r.fail("'holes' must be an array");
  for (const auto& h : r.json()["holes"]) {
    if (!h.is_object() || !h.contains("face") || !h["face"].is_string() || !h.contains("rect"))
      r.fail("a room hole must be {\"face\": \"+x\", \"rect\": [u0, v0, u1, v1]}");
    const std::string face = h["face"].get<std::string>();
    if (face != "+x" && face != "-x" && face != "+y" && face != "-y" && face != "floor" && face != "ceiling")
      r.fail("unknown room face '" + face + "' (valid: +x, -x, +y, -y, floor, ceiling)");
    holes[face].push_back(parseHole(h["rect"], r));
  }
  return holes;
}

/** A room: four walls, floor and ceiling, seen from inside. */
void
addRoom(const Reader& r, SceneParts& parts)
{
  const Eigen::Vector3d c = r.vec3("center"), size = r.vec3("size", true);
  const double yaw = r.numberOr("yaw_deg", 0.0) * kDeg;
  const Eigen::Matrix3d R = yawRotation(yaw);
  std::map<std::string, std::vector<Eigen::Vector4d>> holes = readRoomHoles(r);
  const Eigen::Vector3d half = size / 2;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Walls: origin at the wall's left end (seen from inside) at floor level, e1 to the right, e2 up.
  const std::pair<const char*, Eigen::Vector3d> walls[4] = {{"+x", Eigen::Vector3d::UnitX()},
                                                            {"-x", -Eigen::Vector3d::UnitX()},
                                                            {"+y", Eigen::Vector3d::UnitY()},
                                                            {"-y", -Eigen::Vector3d::UnitY()}};
  for (const auto& [face, nl] : walls) {
    const Eigen::Vector3d left = up.cross(nl);
    const double width = std::abs(left.dot(size)), depth = std::abs(nl.dot(half));
    const Eigen::Vector3d o = c + R * (nl * depth + left * (width / 2) - up * half.z());
    parts.addParallelogram(r.id() + "/wall" + face, PlaneClass::wall, o, R * (-left * width), R * (up * size.z()),
                           holes[face], r);
  }
  parts.addParallelogram(r.id() + "/floor", PlaneClass::floor, c + R * Eigen::Vector3d(-half.x(), -half.y(), -half.z()),
                         R * Eigen::Vector3d(size.x(), 0, 0), R * Eigen::Vector3d(0, size.y(), 0), holes["floor"], r);
  parts.addParallelogram(r.id() + "/ceiling", PlaneClass::ceiling,
                         c + R * Eigen::Vector3d(-half.x(), -half.y(), half.z()), R * Eigen::Vector3d(size.x(), 0, 0),
                         R * Eigen::Vector3d(0, size.y(), 0), holes["ceiling"], r);
  parts.rooms.push_back({c, half, yaw});
}

/** A box's orientation: yaw_deg about z, then rpy_deg (roll, pitch, yaw about x, y, z) in the yawed frame. */
Eigen::Matrix3d
boxRotation(const Reader& r)
{
  Eigen::Matrix3d R = yawRotation(r.numberOr("yaw_deg", 0.0) * kDeg);
  if (r.has("rpy_deg")) {
    const Eigen::Vector3d rpy = r.vec3("rpy_deg") * kDeg;
    R =
      R * (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  }
  return R;
}

/** The classes of a box's faces named in face_classes (the others take the box's class, base). */
std::map<std::string, PlaneClass>
readFaceClasses(const Reader& r, PlaneClass base)
{
  std::map<std::string, PlaneClass> face_classes;
  if (!r.has("face_classes"))
    return face_classes;
  const auto& fc = r.json()["face_classes"];
  if (!fc.is_object())
    r.fail("'face_classes' must be an object like {\"+z\": \"table\"}");
  for (auto it = fc.begin(); it != fc.end(); ++it) {
    if (std::find(std::begin(kBoxFaces), std::end(kBoxFaces), it.key()) == std::end(kBoxFaces))
      r.fail("unknown box face '" + it.key() + "' (valid: +x, -x, +y, -y, +z, -z)");
    face_classes[it.key()] = r.label(it.value(), base);
  }
  return face_classes;
}

/** A box seen from outside: six faces in the order +x -x +y -y +z -z. */
void
addBox(const Reader& r, SceneParts& parts)
{
  const Eigen::Vector3d c = r.vec3("center"), size = r.vec3("size", true);
  const Eigen::Matrix3d R = boxRotation(r);
  const PlaneClass base = r.label();
  const std::map<std::string, PlaneClass> face_classes = readFaceClasses(r, base);
  parts.solids.boxes.push_back({r.id(), c, R, size, static_cast<int>(parts.faces.size())});
  Shape s;
  s.type = Shape::Type::box;
  s.o = c;
  s.e1 = R.col(0) * size.x() / 2;
  s.e2 = R.col(1) * size.y() / 2;
  s.e3 = R.col(2) * size.z() / 2;
  const Eigen::Vector3d* axes[3] = {&s.e1, &s.e2, &s.e3};
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d n = (k % 2 == 0 ? 1.0 : -1.0) * axes[k / 2]->normalized();
    const Eigen::Vector3d p = c + (k % 2 == 0 ? 1.0 : -1.0) * *axes[k / 2];
    const auto it = face_classes.find(kBoxFaces[k]);
    const int id =
      parts.addFace(r.id() + "/" + kBoxFaces[k], it == face_classes.end() ? base : it->second, true, n, n.dot(p));
    if (k == 0)
      s.face = id;
  }
  parts.shapes.push_back(std::move(s));
}

/** A parallelogram corner + a edge_u + b edge_v, with holes [m] along the edges. */
void
addRectangle(const Reader& r, SceneParts& parts)
{
  const Eigen::Vector3d o = r.vec3("corner"), e1 = r.vec3("edge_u"), e2 = r.vec3("edge_v");
  if (e1.norm() < 1e-6 || e2.norm() < 1e-6 || e1.cross(e2).norm() < 1e-9 * e1.norm() * e2.norm())
    r.fail("'edge_u' and 'edge_v' must be non-zero and not parallel");
  std::vector<Eigen::Vector4d> holes;
  if (r.has("holes")) {
    if (!r.json()["holes"].is_array())
      r.fail("'holes' must be an array");
    for (const auto& h : r.json()["holes"])
      holes.push_back(parseHole(h, r));
  }
  parts.addParallelogram(r.id(), r.label(), o, e1, e2, holes, r);
}

/** An upright cylinder: its side and its top disc. */
void
addCylinder(const Reader& r, SceneParts& parts)
{
  const Eigen::Vector3d base = r.vec3("base");
  const double radius = r.number("radius", true), height = r.number("height", true);
  const PlaneClass label = r.label();
  Shape side;
  side.type = Shape::Type::cylinder;
  side.face = parts.addFace(r.id() + "/side", label, false, Eigen::Vector3d::UnitZ(), 0.0);
  side.o = base;
  side.e1 = Eigen::Vector3d::UnitZ();
  side.r = radius;
  side.h = height;
  parts.shapes.push_back(side);
  Shape top;
  top.type = Shape::Type::disc;
  top.o = base + Eigen::Vector3d(0, 0, height);
  top.e3 = Eigen::Vector3d::UnitZ();
  top.r = radius;
  top.face = parts.addFace(r.id() + "/top", label, true, top.e3, top.o.z());
  parts.shapes.push_back(top);
  parts.solids.cylinders.push_back({r.id(), base, Eigen::Vector3d::UnitZ(), radius, height, side.face, top.face});
}

/** A mesh file (PLY, OBJ or STL; relative to base_dir), scaled, turned by yaw_deg and moved: one face of triangles. */
void
addMesh(const Reader& r, const std::string& base_dir, SceneParts& parts)
{
  if (!r.has("file") || !r.json()["file"].is_string())
    r.fail("missing 'file' (a PLY, OBJ or STL mesh)");
  std::string file = r.json()["file"].get<std::string>();
  if (!file.empty() && file[0] != '/')
    file = base_dir + "/" + file;
  if (!isFile(file))
    r.fail("mesh file '" + file + "' does not exist");
  pcl::PolygonMesh mesh;
  if (pcl::io::loadPolygonFile(file, mesh) == 0 || mesh.polygons.empty())
    r.fail("mesh file '" + file + "' does not load (not a PLY, OBJ or STL mesh, or no faces)");
  pcl::PointCloud<pcl::PointXYZ> vertices;
  pcl::fromPCLPointCloud2(mesh.cloud, vertices);
  const double scale = r.has("scale") ? r.number("scale", true) : 1.0;
  const Eigen::Vector3d pos = r.has("position") ? r.vec3("position") : Eigen::Vector3d::Zero();
  const Eigen::Matrix3d R = yawRotation(r.numberOr("yaw_deg", 0.0) * kDeg);
  const int face = parts.addFace(r.id(), r.label(), false, Eigen::Vector3d::UnitZ(), 0.0);
  auto vertex = [&](std::uint32_t k) {
    if (k >= vertices.size())
      r.fail("mesh file '" + file + "' has a face with vertex index " + std::to_string(k) + " out of range");
    return Eigen::Vector3d(pos + R * (scale * vertices[k].getVector3fMap().cast<double>()));
  };
  for (const auto& poly : mesh.polygons)
    for (std::size_t k = 2; k < poly.vertices.size(); ++k) { // fan triangulation
      Shape t;
      t.type = Shape::Type::triangle;
      t.face = face;
      t.o = vertex(poly.vertices[0]);
      t.e1 = vertex(poly.vertices[k - 1]) - t.o;
      t.e2 = vertex(poly.vertices[k]) - t.o;
      parts.shapes.push_back(t);
    }
}

/** One primitive, by its type. */
void
addPrimitive(const Reader& r, const std::string& base_dir, SceneParts& parts)
{
  const std::string& type = r.type();
  if (type == "room")
    addRoom(r, parts);
  else if (type == "box")
    addBox(r, parts);
  else if (type == "rectangle")
    addRectangle(r, parts);
  else if (type == "cylinder")
    addCylinder(r, parts);
  else if (type == "mesh")
    addMesh(r, base_dir, parts);
  else
    r.fail(type.empty() ? "missing 'type'"
                        : "unknown primitive type '" + type + "' (valid: room, box, rectangle, cylinder, mesh)");
}

/** The optional "scanner" object: position [m] and yaw_deg, which overwrite position and yaw [rad] when given. */
void
readScanner(const nlohmann::json& j, const std::string& source, Eigen::Vector3d& position, double& yaw)
{
  if (!j.contains("scanner"))
    return;
  const auto& sc = j["scanner"];
  if (!sc.is_object())
    throw DataError("scene '" + source + "': 'scanner' must be an object");
  if (sc.contains("position")) {
    const auto& p = sc["position"];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      throw DataError("scene '" + source + "': scanner 'position' must be an array of 3 numbers");
    position = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
  }
  if (sc.contains("yaw_deg")) {
    if (!sc["yaw_deg"].is_number())
      throw DataError("scene '" + source + "': scanner 'yaw_deg' must be a number");
    yaw = sc["yaw_deg"].get<double>() * kDeg;
  }
}

} // namespace

std::string
Scene::builtinPath(const std::string& name)
{
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("ROOMSCAN_DATA_DIR"))
    dirs.emplace_back(env);
  dirs.emplace_back(ROOMSCAN_SOURCE_DATA_DIR);
  dirs.emplace_back(ROOMSCAN_INSTALL_DATA_DIR);
  for (const auto& dir : dirs) {
    const std::string p = dir + "/scenes/" + name + ".json";
    if (isFile(p))
      return p;
  }
  return "";
}

Scene
Scene::load(const std::string& name_or_path)
{
  std::string path = name_or_path;
  if (!isFile(path) && name_or_path.find('/') == std::string::npos && name_or_path.find(".json") == std::string::npos) {
    path = builtinPath(name_or_path);
    if (path.empty())
      throw IOError("unknown scene '" + name_or_path + "' (built-in: office, corridor, hall; or a .json file)");
  }
  const std::string text = readFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw DataError("scene '" + path + "' is not valid JSON: " + e.what());
  }
  const auto slash = path.find_last_of('/');
  return fromJson(j, path, slash == std::string::npos ? "." : path.substr(0, slash));
}

Scene
Scene::fromJson(const nlohmann::json& j, const std::string& source, const std::string& base_dir)
{
  Scene scene;
  if (!j.is_object())
    throw DataError("scene '" + source + "': top level must be a JSON object");
  scene.name_ = j.value("name", source);
  if (!j.contains("primitives") || !j["primitives"].is_array() || j["primitives"].empty())
    throw DataError("scene '" + source + "': missing or empty 'primitives' array");
  SceneParts parts;
  const auto& prims = j["primitives"];
  for (std::size_t i = 0; i < prims.size(); ++i)
    addPrimitive(Reader(prims[i], source, i), base_dir, parts);
  readScanner(j, source, scene.default_position_, scene.default_yaw_);
  scene.faces_ = std::move(parts.faces);
  scene.solids_ = std::move(parts.solids);
  for (const auto& room : parts.rooms)
    scene.rooms_.push_back({room.center, room.half, room.yaw});
  scene.caster_.build(std::move(parts.shapes));
  if (!scene.insideRoom(scene.default_position_))
    throw DataError("scene '" + source + "': the scanner position is outside every room");
  return scene;
}

SceneSolids
Scene::solidsInFrame(const Eigen::Isometry3d& frame_to_scene) const
{
  const Eigen::Isometry3d scene_to_frame = frame_to_scene.inverse();
  SceneSolids out = solids_;
  for (auto& c : out.cylinders) {
    c.base = scene_to_frame * c.base;
    c.axis = scene_to_frame.linear() * c.axis;
  }
  for (auto& b : out.boxes) {
    b.center = scene_to_frame * b.center;
    b.axes = scene_to_frame.linear() * b.axes;
  }
  return out;
}

int
Scene::cylinderOfFace(int face) const
{
  for (std::size_t k = 0; k < solids_.cylinders.size(); ++k)
    if (solids_.cylinders[k].side_face == face || solids_.cylinders[k].top_face == face)
      return static_cast<int>(k);
  return -1;
}

int
Scene::boxOfFace(int face) const
{
  for (std::size_t k = 0; k < solids_.boxes.size(); ++k)
    if (face >= solids_.boxes[k].first_face && face < solids_.boxes[k].first_face + 6)
      return static_cast<int>(k);
  return -1;
}

bool
Scene::insideRoom(const Eigen::Vector3d& p) const
{
  if (rooms_.empty())
    return true;
  for (const auto& room : rooms_) {
    const Eigen::Vector3d q = yawRotation(-room.yaw) * (p - room.center);
    if ((q.cwiseAbs().array() < room.half.array()).all())
      return true;
  }
  return false;
}

} // namespace roomscan
