// SPDX-License-Identifier: BSD-3-Clause
// PlaneClassifier rules on hand-built planes of a box room, upright, tilted, partial.
#include <roomscan/segmentation/auto_up.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using roomscan::Plane;
using roomscan::PlaneClass;
using roomscan::PlaneClassifier;

namespace {

constexpr float kDeg = static_cast<float>(M_PI) / 180.0f;

/** A plane from a rectangle in 3D: centre, normal (towards the sensor), in-plane direction of the
  * first side, side lengths along u and v = normal x u.
  */
Plane
rectPlane(const Eigen::Vector3f& centre, const Eigen::Vector3f& normal, const Eigen::Vector3f& u_dir, float size_u,
          float size_v)
{
  Plane p;
  p.normal = normal.normalized();
  p.centroid = centre;
  p.d = p.normal.dot(centre);
  p.setInPlaneAxes(u_dir);
  p.rect_min = {-0.5f * size_u, -0.5f * size_v};
  p.rect_max = {0.5f * size_u, 0.5f * size_v};
  p.box_min = p.box_max = centre;
  for (const auto& c : p.rectangleCorners()) {
    p.box_min = p.box_min.cwiseMin(c);
    p.box_max = p.box_max.cwiseMax(c);
  }
  const float a = size_u * size_u / 12.0f, b = size_v * size_v / 12.0f;
  p.eigenvalues = {0.0f, std::min(a, b), std::max(a, b)};
  return p;
}

/** The plane moved rigidly by t (rectangle unchanged, box recomputed). */
Plane
transformed(const Plane& in, const Eigen::Affine3f& t)
{
  Plane p = in;
  p.normal = t.linear() * in.normal;
  p.u = t.linear() * in.u;
  p.v = t.linear() * in.v;
  p.centroid = t * in.centroid;
  p.d = p.normal.dot(p.centroid);
  p.box_min = p.box_max = p.centroid;
  for (const auto& c : p.rectangleCorners()) {
    p.box_min = p.box_min.cwiseMin(c);
    p.box_max = p.box_max.cwiseMax(c);
  }
  return p;
}

// The sensor is at the origin, 1 m above the floor of a 5 x 4 x 2.5 m room.
enum Index
{
  kFloor,
  kCeiling,
  kWallXMinus,
  kWallXPlus,
  kWallYMinus,
  kWallYPlus,
  kDoor,
  kWindow,
  kDesk,
  kCupboardFront,
  kCupboardTop,
  kChairBack,
  kFloorPiece,
  kCount
};

std::vector<Plane>
boxRoom()
{
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(), z = Eigen::Vector3f::UnitZ();
  std::vector<Plane> p(kCount);
  p[kFloor] = rectPlane({0, 0, -1}, z, x, 5.0f, 4.0f);
  p[kCeiling] = rectPlane({0, 0, 1.5f}, -z, x, 5.0f, 4.0f);
  p[kWallXMinus] = rectPlane({-2.5f, 0, 0.25f}, x, y, 4.0f, 2.5f);
  p[kWallXPlus] = rectPlane({2.5f, 0, 0.25f}, -x, y, 4.0f, 2.5f);
  p[kWallYMinus] = rectPlane({0, -2, 0.25f}, y, x, 5.0f, 2.5f);
  p[kWallYPlus] = rectPlane({0, 2, 0.25f}, -y, x, 5.0f, 2.5f);
  p[kDoor] = rectPlane({2.6f, 0.95f, 0.0f}, -x, y, 0.9f, 2.0f);           // 10 cm behind the wall x = 2.5
  p[kWindow] = rectPlane({-0.4f, 2.15f, 0.5f}, -y, x, 1.2f, 1.2f);        // 15 cm recess, sill 0.9 m
  p[kDesk] = rectPlane({1.0f, -1.0f, -0.25f}, z, x, 1.6f, 0.8f);          // 0.75 m high
  p[kCupboardFront] = rectPlane({-1.5f, -1.4f, -0.1f}, y, x, 1.0f, 1.8f); // 0.6 m in front of y = -2
  p[kCupboardTop] = rectPlane({-1.5f, -1.7f, 0.8f}, -z, x, 1.0f, 0.6f);   // 1.8 m high: no table
  p[kChairBack] = rectPlane({0.5f, 0.5f, -0.5f}, Eigen::Vector3f(1, 0, 1), y, 0.4f, 0.5f);
  p[kFloorPiece] = rectPlane({1.0f, -1.0f, -0.99f}, z, x, 1.0f, 0.5f); // under the desk, seen apart
  for (int i = 0; i < kCount; ++i)
    p[i].id = i;
  return p;
}

std::vector<PlaneClass>
expectedLabels()
{
  std::vector<PlaneClass> e(kCount);
  e[kFloor] = e[kFloorPiece] = PlaneClass::floor;
  e[kCeiling] = PlaneClass::ceiling;
  e[kWallXMinus] = e[kWallXPlus] = e[kWallYMinus] = e[kWallYPlus] = PlaneClass::wall;
  e[kDoor] = PlaneClass::door;
  e[kWindow] = PlaneClass::window;
  e[kDesk] = PlaneClass::table;
  e[kCupboardFront] = PlaneClass::cupboard;
  e[kCupboardTop] = e[kChairBack] = PlaneClass::other;
  return e;
}

void
expectLabels(const std::vector<Plane>& planes, const std::vector<PlaneClass>& expected)
{
  ASSERT_EQ(planes.size(), expected.size());
  for (std::size_t i = 0; i < planes.size(); ++i) {
    EXPECT_EQ(roomscan::toString(planes[i].label), roomscan::toString(expected[i])) << "plane " << planes[i].id;
    EXPECT_GE(planes[i].label_confidence, 0.5f) << "plane " << planes[i].id;
    EXPECT_LE(planes[i].label_confidence, 1.0f) << "plane " << planes[i].id;
  }
}

Eigen::Affine3f
someMotion()
{
  Eigen::Affine3f t = Eigen::Affine3f::Identity();
  t.translate(Eigen::Vector3f(3.0f, -7.0f, 0.4f));
  t.rotate(Eigen::AngleAxisf(25.0f * kDeg, Eigen::Vector3f(1.0f, 0.3f, 0.0f).normalized()));
  t.rotate(Eigen::AngleAxisf(40.0f * kDeg, Eigen::Vector3f::UnitZ()));
  return t;
}

/** A square corridor, 2.2 x 2.2 m and 12 m long along x, floor first, then ceiling and the walls at -y and +y, moved
  * by someMotion() away from +z: its walls read as floor and ceiling as well as the real ones. */
std::vector<Plane>
turnedSquareCorridor()
{
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(), z = Eigen::Vector3f::UnitZ();
  std::vector<Plane> corridor = {
    rectPlane({0, 0, -1.1f}, z, x, 12.0f, 2.2f), rectPlane({0, 0, 1.1f}, -z, x, 12.0f, 2.2f),
    rectPlane({0, -1.1f, 0}, y, x, 12.0f, 2.2f), rectPlane({0, 1.1f, 0}, -y, x, 12.0f, 2.2f)};
  for (auto& p : corridor)
    p = transformed(p, someMotion());
  return corridor;
}

} // namespace

TEST(PlaneClassifier, LabelsEveryPrimitiveOfABoxRoom)
{
  auto planes = boxRoom();
  PlaneClassifier c;
  c.classify(planes);
  expectLabels(planes, expectedLabels());
  const auto& info = c.getInfo();
  ASSERT_TRUE(info.floor_height.has_value());
  ASSERT_TRUE(info.ceiling_height.has_value());
  EXPECT_FLOAT_EQ(*info.floor_height, -1.0f);
  EXPECT_FLOAT_EQ(*info.ceiling_height, 1.5f);
  EXPECT_FALSE(info.up_estimated);
  EXPECT_EQ(info.host[kDoor], kWallXPlus);
  EXPECT_EQ(info.host[kWindow], kWallYPlus);
  EXPECT_EQ(info.host[kCupboardFront], kWallYMinus);
  EXPECT_EQ(info.host[kWallXMinus], -1);
  EXPECT_FLOAT_EQ(planes[kFloor].label_confidence, 1.0f);     // large, level, exactly horizontal
  EXPECT_LE(planes[kFloorPiece].label_confidence, 0.75f);     // pieces are less certain
  EXPECT_FLOAT_EQ(planes[kChairBack].label_confidence, 1.0f); // neither horizontal nor vertical
}

TEST(PlaneClassifier, TiltedAndMovedRoomWithMatchingUp)
{
  const Eigen::Affine3f t = someMotion();
  auto planes = boxRoom();
  for (auto& p : planes)
    p = transformed(p, t);
  PlaneClassifier c;
  c.setUp(t.linear() * Eigen::Vector3f::UnitZ() * 3.0f); // any length
  c.setSensorOrigin(t.translation());
  c.classify(planes);
  expectLabels(planes, expectedLabels());
  EXPECT_TRUE(c.getInfo().up.isApprox(t.linear() * Eigen::Vector3f::UnitZ(), 1e-5f));
}

TEST(PlaneClassifier, TiltedRoomWithTheDefaultUpIsMisread)
{
  // The rules depend on up: with the sensor frame's +z on a room tilted 40 deg nothing is horizontal.
  Eigen::Affine3f t(Eigen::AngleAxisf(40.0f * kDeg, Eigen::Vector3f::UnitX()));
  auto planes = boxRoom();
  for (auto& p : planes)
    p = transformed(p, t);
  PlaneClassifier c;
  c.classify(planes);
  for (const auto& p : planes) {
    EXPECT_NE(p.label, PlaneClass::floor);
    EXPECT_NE(p.label, PlaneClass::ceiling);
  }
}

TEST(PlaneClassifier, EstimatesARotatedUp)
{
  for (const float angle : {20.0f, 35.0f, 70.0f}) {
    const Eigen::Affine3f t(Eigen::AngleAxisf(angle * kDeg, Eigen::Vector3f(0.6f, 0.8f, 0.0f)));
    auto planes = boxRoom();
    for (auto& p : planes)
      p = transformed(p, t);
    const Eigen::Vector3f truth = t.linear() * Eigen::Vector3f::UnitZ();
    PlaneClassifier c;
    const auto up = c.estimateUp(planes);
    ASSERT_TRUE(up.has_value()) << angle;
    EXPECT_GT(up->dot(truth), std::cos(0.1f * kDeg)) << angle;
    // ... and classify() with estimation labels the room as with the true up.
    c.setEstimateUp(true);
    c.classify(planes);
    EXPECT_TRUE(c.getInfo().up_estimated);
    expectLabels(planes, expectedLabels());
  }
}

TEST(PlaneClassifier, UpEstimationNeedsOrthogonalPlanes)
{
  auto planes = boxRoom();
  std::vector<Plane> parallel{planes[kFloor], planes[kCeiling], planes[kDesk]};
  PlaneClassifier c;
  EXPECT_FALSE(c.estimateUp(parallel).has_value());
  EXPECT_FALSE(c.estimateUp({}).has_value());
  // classify() then keeps the given up.
  c.setEstimateUp(true);
  c.setUp({0, 0, 2});
  c.classify(parallel);
  EXPECT_FALSE(c.getInfo().up_estimated);
  EXPECT_EQ(parallel[0].label, PlaneClass::floor);
  EXPECT_EQ(parallel[1].label, PlaneClass::ceiling);
  EXPECT_EQ(parallel[2].label, PlaneClass::table);
}

TEST(PlaneClassifier, RoomWithoutCeilingInView)
{
  auto planes = boxRoom();
  planes.erase(planes.begin() + kCeiling);
  auto expected = expectedLabels();
  expected.erase(expected.begin() + kCeiling);
  PlaneClassifier c;
  c.classify(planes);
  expectLabels(planes, expected); // walls by their height extent, the cupboard against its wall's top
  EXPECT_TRUE(c.getInfo().floor_height.has_value());
  EXPECT_FALSE(c.getInfo().ceiling_height.has_value());
}

TEST(PlaneClassifier, NoHorizontalPlaneClaimsNoFloor)
{
  const auto room = boxRoom();
  std::vector<Plane> planes;
  for (int i : {kWallXMinus, kWallXPlus, kWallYMinus, kWallYPlus, kDoor, kWindow, kCupboardFront, kChairBack})
    planes.push_back(room[i]);
  PlaneClassifier c;
  c.classify(planes);
  EXPECT_FALSE(c.getInfo().floor_height.has_value());
  EXPECT_FALSE(c.getInfo().ceiling_height.has_value());
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(planes[i].label, PlaneClass::wall) << i;
  EXPECT_EQ(planes[4].label, PlaneClass::door);
  EXPECT_EQ(planes[5].label, PlaneClass::window); // sill measured from the wall's bottom
  EXPECT_EQ(planes[6].label, PlaneClass::other);  // a cupboard needs the floor it stands on
  EXPECT_EQ(planes[7].label, PlaneClass::other);
  // Walls only, and nothing at all.
  std::vector<Plane> walls(room.begin() + kWallXMinus, room.begin() + kWallYPlus + 1);
  c.classify(walls);
  for (const auto& p : walls)
    EXPECT_EQ(p.label, PlaneClass::wall);
  std::vector<Plane> none;
  EXPECT_NO_THROW(c.classify(none));
}

TEST(PlaneClassifier, DoorStandingCoplanarBetweenWallSegments)
{
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY();
  auto planes = boxRoom();
  // Replace wall x = 2.5 by two segments y in [-2, 0.3] and [1.2, 2] with the door flush between them.
  planes[kWallXPlus] = rectPlane({2.5f, -0.85f, 0.25f}, -x, y, 2.3f, 2.5f);
  planes[kDoor] = rectPlane({2.5f, 0.75f, 0.0f}, -x, y, 0.9f, 2.0f);
  planes.push_back(rectPlane({2.5f, 1.6f, 0.25f}, -x, y, 0.8f, 2.5f));
  PlaneClassifier c;
  c.classify(planes);
  EXPECT_EQ(planes[kDoor].label, PlaneClass::door);
  EXPECT_EQ(planes[kWallXPlus].label, PlaneClass::wall);
  EXPECT_EQ(planes.back().label, PlaneClass::wall); // narrow, but floor to ceiling
}

TEST(PlaneClassifier, DoorAndWindowSizeRules)
{
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY();
  auto planes = boxRoom();
  planes[kDoor] = rectPlane({2.65f, 0.95f, 0.0f}, -x, y, 1.6f, 2.0f);   // too wide for a door
  planes[kWindow] = rectPlane({-0.4f, 2.15f, 0.0f}, -y, x, 1.5f, 2.0f); // recessed, but reaching the floor
  PlaneClassifier c;
  c.classify(planes);
  EXPECT_EQ(planes[kDoor].label, PlaneClass::other);
  EXPECT_EQ(planes[kWindow].label, PlaneClass::other);
  // A door 0.5 m behind the wall is too deep.
  planes = boxRoom();
  planes[kDoor] = rectPlane({3.0f, 0.95f, 0.0f}, -x, y, 0.9f, 2.0f);
  c.classify(planes);
  EXPECT_EQ(planes[kDoor].label, PlaneClass::other);
  // Parameters move the boundary.
  PlaneClassifier::Params p;
  p.door_max_recess = 0.6f;
  c.setParams(p);
  c.classify(planes);
  EXPECT_EQ(planes[kDoor].label, PlaneClass::door);
}

TEST(PlaneClassifier, TableHeightsAndLowCeilings)
{
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), z = Eigen::Vector3f::UnitZ();
  auto planes = boxRoom();
  planes[kDesk] = rectPlane({1.0f, -1.0f, -0.75f}, z, x, 1.6f, 0.8f);  // 0.25 m: a bench, not a table
  planes.push_back(rectPlane({1.0f, 1.0f, 0.05f}, -z, x, 1.0f, 0.6f)); // 1.05 m high, just above the sensor
  PlaneClassifier c;
  c.classify(planes);
  EXPECT_EQ(planes[kDesk].label, PlaneClass::other);
  EXPECT_EQ(planes.back().label, PlaneClass::table);
  // A large horizontal plane above the sensor but only 1.5 m above the floor is no ceiling.
  std::vector<Plane> low{planes[kFloor], rectPlane({0, 0, 0.5f}, -z, x, 3.0f, 2.0f)};
  c.classify(low);
  EXPECT_EQ(low[0].label, PlaneClass::floor);
  EXPECT_EQ(low[1].label, PlaneClass::other);
  // No floor in view: no table either.
  std::vector<Plane> small_desk{rectPlane({1.0f, -1.0f, -0.25f}, z, x, 0.8f, 0.6f)};
  c.classify(small_desk);
  EXPECT_FALSE(c.getInfo().floor_height.has_value());
  EXPECT_EQ(small_desk[0].label, PlaneClass::other);
  // A large desk alone is taken for the floor: it is the lowest large horizontal plane below the sensor.
  std::vector<Plane> desk_only{boxRoom()[kDesk]};
  c.classify(desk_only);
  EXPECT_EQ(desk_only[0].label, PlaneClass::floor);
}

TEST(PlaneClassifier, InvalidGeometryIsOther)
{
  auto planes = boxRoom();
  planes[kDesk].normal = Eigen::Vector3f(NAN, 0, 1);
  planes[kChairBack].centroid.x() = std::numeric_limits<float>::infinity();
  PlaneClassifier c;
  c.classify(planes);
  EXPECT_EQ(planes[kDesk].label, PlaneClass::other);
  EXPECT_EQ(planes[kChairBack].label, PlaneClass::other);
  EXPECT_EQ(planes[kFloor].label, PlaneClass::floor);
  EXPECT_EQ(planes[kCupboardFront].label, PlaneClass::cupboard);
}

TEST(PlaneClassifier, InvalidParamsThrow)
{
  auto expectThrowNaming = [](PlaneClassifier::Params p, const std::string& field) {
    try {
      p.validate();
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("roomscan::PlaneClassifier::" + field), std::string::npos) << e.what();
    }
    EXPECT_THROW(PlaneClassifier{p}, std::invalid_argument);
  };
  PlaneClassifier::Params p;
  EXPECT_NO_THROW(p.validate());
  auto q = p;
  q.horizontal_max_tilt = 0.0f;
  expectThrowNaming(q, "horizontal_max_tilt");
  q = p;
  q.vertical_max_tilt = 50.0f;
  expectThrowNaming(q, "vertical_max_tilt");
  q = p;
  q.floor_min_area = -1.0f;
  expectThrowNaming(q, "floor_min_area");
  q = p;
  q.wall_min_height = NAN;
  expectThrowNaming(q, "wall_min_height");
  q = p;
  q.door_min_width = 1.5f; // above door_max_width
  expectThrowNaming(q, "door_min_width");
  q = p;
  q.table_max_height = 0.2f; // below table_min_height
  expectThrowNaming(q, "table_min_height");
  q = p;
  q.window_max_depth = 0.01f;
  expectThrowNaming(q, "window_min_depth");
  q = p;
  q.up_frame_veto_no_axis = 0.5f;
  expectThrowNaming(q, "up_frame_veto_no_axis");
  q = p;
  q.up_tilt_axis_angle = 90.0f;
  expectThrowNaming(q, "up_tilt_axis_angle");
  q = p;
  q.up_tilt_axis_factor = 0.0f;
  expectThrowNaming(q, "up_tilt_axis_factor");
  PlaneClassifier c;
  EXPECT_THROW(c.setUp(Eigen::Vector3f::Zero()), std::invalid_argument);
  EXPECT_THROW(c.setUp(Eigen::Vector3f(NAN, 0, 1)), std::invalid_argument);
  EXPECT_TRUE(c.getUp().isApprox(Eigen::Vector3f::UnitZ())); // unchanged
}

TEST(PlaneClassifier, LandmarksCarryFloorPlanLinesOfWalls)
{
  auto planes = boxRoom();
  PlaneClassifier c;
  c.classify(planes);
  const nlohmann::json j = roomscan::landmarksToJson(planes, c.getInfo().up);
  const auto& list = j.at("landmarks");
  EXPECT_EQ(list.size(), static_cast<std::size_t>(kCount - 2)); // all but the two "other"
  bool wall_seen = false;
  for (const auto& l : list) {
    EXPECT_TRUE(l.contains("rectangle"));
    EXPECT_TRUE(l.contains("area"));
    if (l.at("id").get<int>() == kFloor) {
      EXPECT_EQ(l.at("class"), "floor");
      EXPECT_NEAR(l.at("height").get<float>(), -1.0f, 1e-6f);
      EXPECT_NEAR(l.at("area").get<float>(), 20.0f, 1e-4f);
    }
    if (l.at("id").get<int>() == kWallYMinus) {
      wall_seen = true;
      const auto& f = l.at("floor_line");
      const float x0 = f.at("start")[0].get<float>(), y0 = f.at("start")[1].get<float>();
      const float x1 = f.at("end")[0].get<float>(), y1 = f.at("end")[1].get<float>();
      EXPECT_NEAR(std::min(x0, x1), -2.5f, 1e-5f);
      EXPECT_NEAR(std::max(x0, x1), 2.5f, 1e-5f);
      EXPECT_NEAR(y0, -2.0f, 1e-5f);
      EXPECT_NEAR(y1, -2.0f, 1e-5f);
      EXPECT_NEAR(f.at("normal")[0].get<float>(), 0.0f, 1e-6f);
      EXPECT_NEAR(f.at("normal")[1].get<float>(), 1.0f, 1e-6f); // faces the sensor
      EXPECT_NEAR(f.at("offset").get<float>(), -2.0f, 1e-5f);
    }
  }
  EXPECT_TRUE(wall_seen);
  EXPECT_EQ(roomscan::landmarksToJson(planes, c.getInfo().up, true).at("landmarks").size(),
            static_cast<std::size_t>(kCount));
}

TEST(PlaneClassifier, FloorPlanLinesOfATiltedRoomKeepLengthAndDistance)
{
  const Eigen::Affine3f t(Eigen::AngleAxisf(30.0f * kDeg, Eigen::Vector3f(1.0f, 1.0f, 0.0f).normalized()));
  const Eigen::Vector3f up = t.linear() * Eigen::Vector3f::UnitZ();
  const auto frame = roomscan::FloorPlanFrame::fromUp(up);
  EXPECT_NEAR(frame.x_axis.dot(up), 0.0f, 1e-6f);
  EXPECT_TRUE(frame.x_axis.cross(frame.y_axis).isApprox(frame.up, 1e-5f));
  const auto room = boxRoom();
  for (int i : {kWallXMinus, kWallXPlus, kWallYMinus, kWallYPlus}) {
    const auto line = roomscan::floorPlanLine(transformed(room[i], t), frame);
    const float length = (line.end - line.start).norm();
    EXPECT_NEAR(length, i <= kWallXPlus ? 4.0f : 5.0f, 1e-4f) << i;
    // The sensor (origin) is 2.5 or 2 m in front of the wall.
    EXPECT_NEAR(-line.offset, i <= kWallXPlus ? 2.5f : 2.0f, 1e-4f) << i;
    EXPECT_NEAR(line.normal.dot(line.end - line.start), 0.0f, 1e-4f) << i;
  }
}

TEST(PlaneClassifier, APatchBelowTheFloorDoesNotTakeItsClass)
{
  // A 1.2 m^2 pit 0.25 m below a 20 m^2 floor: larger than floor_min_area, but a small share of the floor.
  auto planes = boxRoom();
  planes.push_back(rectPlane({-1.0f, 1.0f, -1.25f}, Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(), 1.2f, 1.0f));
  planes.back().id = kCount;
  PlaneClassifier c;
  c.classify(planes);
  EXPECT_EQ(planes[kFloor].label, PlaneClass::floor);
  EXPECT_EQ(planes[kCount].label, PlaneClass::other);
  EXPECT_FLOAT_EQ(*c.getInfo().floor_height, -1.0f);
  // Without the share rule the pit is the lowest plane of floor size and takes the floor (the old behaviour).
  PlaneClassifier::Params p;
  p.floor_min_share = 0.0f;
  PlaneClassifier old(p);
  old.classify(planes);
  EXPECT_EQ(planes[kCount].label, PlaneClass::floor);
  EXPECT_FLOAT_EQ(*old.getInfo().floor_height, -1.25f);
}

TEST(PlaneClassifier, ScannerAFootAboveTheFloorIsNormal)
{
  // The box room seen from 0.3 m above its floor (a small robot).
  auto planes = boxRoom();
  PlaneClassifier c;
  c.setSensorOrigin({0.0f, 0.0f, -0.7f});
  c.classify(planes);
  expectLabels(planes, expectedLabels());
}

TEST(PlaneClassifier, TheTiltAxisOfANoddingScannerIsNoUpCandidate)
{
  // A square corridor, 2.2 x 2.2 m, turned away from +z: its walls read as floor and ceiling as well as the real
  // ones, so up is unknown. A scanner nodding about the corridor's cross axis (y) has that axis level, which rules
  // the walls out.
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(), z = Eigen::Vector3f::UnitZ();
  const std::vector<Plane> corridor = turnedSquareCorridor();
  const Eigen::Affine3f motion = someMotion();
  PlaneClassifier c;
  c.setSensorOrigin(motion * Eigen::Vector3f(0.0f, 0.0f, 0.3f));
  const auto without = c.estimateUpFromRoom(corridor);
  EXPECT_FALSE(without.axis_known) << without.reason;
  c.setTiltAxis(motion.linear() * y);
  const auto with = c.estimateUpFromRoom(corridor);
  ASSERT_TRUE(with.axis_known) << with.reason;
  EXPECT_GT(std::abs(with.up.dot(motion.linear() * z)), std::cos(1.0f * kDeg));
  // Nodding about x (looking across the corridor) leaves both readings level: unknown again.
  c.setTiltAxis(motion.linear() * x);
  EXPECT_FALSE(c.estimateUpFromRoom(corridor).axis_known);
}

// chooseAutoUp(), the --up auto of the tool and the Python module: the planes first, the VIEWPOINT when they are
// unsure.

TEST(ChooseAutoUp, PlanesThatAreSureWinOverTheViewpoint)
{
  auto planes = boxRoom();
  PlaneClassifier c;
  const auto choice = roomscan::chooseAutoUp(c, planes, Eigen::Quaternionf::Identity());
  EXPECT_EQ(choice.source, "planes");
  EXPECT_FALSE(choice.overruled_viewpoint_up);
  c.classify(planes);
  expectLabels(planes, expectedLabels());
  EXPECT_TRUE(roomscan::autoUpWarnings(choice, c.getInfo(), "--up x,y,z").empty());

  // A VIEWPOINT orientation that puts up along -y (a camera's convention) loses to the room, and says so.
  auto again = boxRoom();
  PlaneClassifier d;
  const Eigen::Quaternionf camera(Eigen::AngleAxisf(90.0f * kDeg, Eigen::Vector3f::UnitX()));
  const auto overruled = roomscan::chooseAutoUp(d, again, camera);
  EXPECT_EQ(overruled.source, "planes");
  ASSERT_TRUE(overruled.overruled_viewpoint_up);
  EXPECT_GT(overruled.overruled_viewpoint_up->dot(-Eigen::Vector3f::UnitY()), 0.999f);
  EXPECT_GT(overruled.planes_up.dot(Eigen::Vector3f::UnitZ()), 0.999f);
  d.classify(again);
  expectLabels(again, expectedLabels());
  const auto warnings = roomscan::autoUpWarnings(overruled, d.getInfo(), "--up x,y,z");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("the VIEWPOINT orientation puts up at (", 0), 0u) << warnings[0];
  EXPECT_NE(warnings[0].find("the planes are taken (give --up x,y,z to choose)"), std::string::npos) << warnings[0];
}

TEST(ChooseAutoUp, TheViewpointDecidesWhenThePlanesAreUnsure)
{
  // The turned square corridor reads as well with its walls as floor: only the VIEWPOINT's up tells them apart.
  const Eigen::Vector3f z = Eigen::Vector3f::UnitZ();
  const std::vector<Plane> corridor = turnedSquareCorridor();
  const Eigen::Affine3f motion = someMotion();
  const Eigen::Vector3f sensor = motion * Eigen::Vector3f(0.0f, 0.0f, 0.3f);

  auto with_viewpoint = corridor;
  PlaneClassifier c;
  c.setSensorOrigin(sensor);
  const auto choice = roomscan::chooseAutoUp(c, with_viewpoint, Eigen::Quaternionf(motion.linear()));
  EXPECT_EQ(choice.source, "viewpoint");
  c.classify(with_viewpoint);
  EXPECT_GT(c.getInfo().up.dot(motion.linear() * z), 0.999f);
  EXPECT_EQ(roomscan::toString(with_viewpoint[0].label), "floor");
  EXPECT_EQ(roomscan::toString(with_viewpoint[1].label), "ceiling");
  EXPECT_EQ(roomscan::toString(with_viewpoint[2].label), "wall");

  // Without a VIEWPOINT orientation the planes' unsure reading stays, and what it decides is unknown.
  auto without = corridor;
  PlaneClassifier d;
  d.setSensorOrigin(sensor);
  const auto unsure = roomscan::chooseAutoUp(d, without, Eigen::Quaternionf::Identity());
  EXPECT_EQ(unsure.source, "planes");
  d.classify(without);
  for (const auto& p : without)
    EXPECT_EQ(p.label, PlaneClass::unknown) << "plane " << &p - without.data();
  const auto warnings = roomscan::autoUpWarnings(unsure, d.getInfo(), "up=(x, y, z)");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("up is unknown (", 0), 0u) << warnings[0];
  EXPECT_NE(warnings[0].find("labelled unknown (give up=(x, y, z))"), std::string::npos) << warnings[0];
}
