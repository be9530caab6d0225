// SPDX-License-Identifier: BSD-3-Clause
// GridPlaneSegmentation on the real scans of ../shared/data (skipped when absent), with the facts their README states.
#include <roomscan/cloud_io.h>
#include <roomscan/scan_origin.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
constexpr double kDeg = M_PI / 180.0;

std::string
dataDir()
{
  return ROOMSCAN_SHARED_DATA_DIR;
}

bool
haveData()
{
  return std::filesystem::exists(dataDir() + "/pcl_rooms/room_scan1.pcd");
}

/** The planes of a file, with the defaults; (0, 0, 0) points are invalid returns, as in `roomscan extract`. */
struct Result
{
  Cloud::Ptr cloud = std::make_shared<Cloud>();
  std::vector<roomscan::Plane> planes;
  roomscan::GridPlaneStats stats;
};

Result
extractFile(const std::string& path,
            const std::function<void(roomscan::GridPlaneSegmentation<pcl::PointXYZ>&)>& set = {})
{
  Result r;
  roomscan::loadXYZ(path, *r.cloud);
  roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg;
  if (set)
    set(seg);
  seg.setInputCloud(r.cloud);
  seg.setSeed(3);
  seg.extract(r.planes);
  r.stats = seg.getStats();
  return r;
}

std::vector<std::string>
allScans()
{
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dataDir()))
    if (e.is_regular_file() && e.path().extension() == ".pcd")
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

/** Angle between two plane normals, sign ignored [deg]. */
double
angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b)
{
  return std::acos(std::min(1.0, std::abs(static_cast<double>(a.normalized().dot(b.normalized()))))) / kDeg;
}

/** PCA plane (normal, centroid) of all finite points of a cloud. */
std::pair<Eigen::Vector3d, Eigen::Vector3d>
pcaPlane(const Cloud& c)
{
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& p : c)
    if (std::isfinite(p.x)) {
      mean += p.getVector3fMap().cast<double>();
      ++n;
    }
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : c)
    if (std::isfinite(p.x)) {
      const Eigen::Vector3d q = p.getVector3fMap().cast<double>() - mean;
      cov += q * q.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  return {es.eigenvectors().col(0), mean};
}

} // namespace

TEST(GridPlaneSegmentationRealScans, EveryScanGivesValidDisjointPlanes)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  const auto files = allScans();
  ASSERT_GE(files.size(), 30u);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const Result r = extractFile(f);
    ASSERT_FALSE(r.planes.empty());
    std::vector<int> owner(r.cloud->size(), -1);
    for (const auto& pl : r.planes) {
      EXPECT_TRUE(pl.normal.allFinite() && std::isfinite(pl.d));
      EXPECT_NEAR(pl.normal.norm(), 1.0f, 1e-4f);
      EXPECT_GE(pl.inliers.size(), 3u);
      EXPECT_TRUE(std::is_sorted(pl.inliers.begin(), pl.inliers.end()));
      std::size_t far = 0;
      for (const auto i : pl.inliers) {
        ASSERT_GE(i, 0);
        ASSERT_LT(static_cast<std::size_t>(i), r.cloud->size());
        const auto& p = (*r.cloud)[i];
        ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << "a NaN or (0, 0, 0) point "
                                                                                       "was labelled";
        EXPECT_EQ(owner[i], -1) << "point " << i << " in two planes";
        owner[i] = pl.id;
        // Float rounding of the centred plane back to the cloud's frame: a hair beyond the inlier distance.
        far += std::abs(pl.signedDistance(p.getVector3fMap())) > r.stats.inlier_distance + 1e-3f ? 1 : 0;
      }
      EXPECT_EQ(far, 0u) << "plane " << pl.id << ": inliers farther than the inlier distance used";
    }
  }
}

TEST(GridPlaneSegmentationRealScans, RoomScansContainPerpendicularPlanesAmongTheLargest)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  // Rooms, halls and corridors (DLUT, PCL's NDT room, NavVis offices, the Kinect office) are made of floors,
  // ceilings and walls: two of the seven largest planes meet at a right angle (within 3 deg). (DLUT B604, tilted
  // by some 7 deg, has one perpendicular pair, two walls; the second is its seventh largest plane since a wall that
  // a small piece used to chain to a surface 14 deg off it stands on its own.)
  std::size_t rooms = 0;
  for (const auto& f : allScans()) {
    if (f.find("/lms400/") != std::string::npos)
      continue; // a table scene, checked below
    SCOPED_TRACE(f);
    ++rooms;
    const Result r = extractFile(f);
    double best = 90;
    const std::size_t k = std::min<std::size_t>(7, r.planes.size());
    for (std::size_t i = 0; i < k; ++i)
      for (std::size_t j = i + 1; j < k; ++j)
        best = std::min(best, std::abs(90.0 - angleDeg(r.planes[i].normal, r.planes[j].normal)));
    EXPECT_LT(best, 3.0) << "no two of the largest planes are perpendicular";
  }
  EXPECT_GE(rooms, 35u);
}

TEST(GridPlaneSegmentationRealScans, PclRoomFloorAndCeilingAtTheirDocumentedHeights)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  // The data's README: z up, floor near z = -1.26, ceiling near z = +1.66 in both scans.
  for (const std::string name : {"room_scan1.pcd", "room_scan2.pcd"}) {
    SCOPED_TRACE(name);
    const Result r = extractFile(dataDir() + "/pcl_rooms/" + name);
    auto findHorizontal = [&](float height) {
      for (const auto& pl : r.planes)
        if (angleDeg(pl.normal, Eigen::Vector3f::UnitZ()) < 3.0 && pl.inliers.size() > 2000 &&
            std::abs(pl.centroid.z() - height) < 0.06f)
          return true;
      return false;
    };
    EXPECT_TRUE(findHorizontal(-1.26f)) << "no floor";
    EXPECT_TRUE(findHorizontal(1.66f)) << "no ceiling";
  }
}

TEST(GridPlaneSegmentationRealScans, PclRoomHasOneFloorItsCeilingAndWallsClassifiedSo)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  // z up (the data's README): the classifier's default up. Floor near z = -1.26, ceiling near z = +1.66.
  for (const std::string name : {"room_scan1.pcd", "room_scan2.pcd"}) {
    SCOPED_TRACE(name);
    Result r = extractFile(dataDir() + "/pcl_rooms/" + name);
    roomscan::PlaneClassifier classifier;
    classifier.setSensorOrigin(r.cloud->sensor_origin_.head<3>());
    classifier.classify(r.planes);
    int floors = 0, ceilings = 0;
    std::size_t ceiling_points = 0;
    for (const auto& pl : r.planes) {
      if (pl.label == roomscan::PlaneClass::floor) {
        ++floors;
        EXPECT_NEAR(pl.centroid.z(), -1.26f, 0.06f) << "a floor off the floor's height";
        EXPECT_GT(pl.area(), 10.0f);
      } else if (pl.label == roomscan::PlaneClass::ceiling) {
        ++ceilings;
        ceiling_points += pl.inliers.size();
        EXPECT_NEAR(pl.centroid.z(), 1.66f, 0.1f) << "a ceiling off the ceiling's height";
      }
    }
    EXPECT_EQ(floors, 1);
    EXPECT_EQ(ceilings, 1); // (PclRoomCeilingIsOnePlaneThoughTheScannerBentIt)
    EXPECT_GT(ceiling_points, 20000u);
    // The large vertical planes (4 m^2 and more) are walls.
    int walls = 0;
    for (const auto& pl : r.planes)
      if (std::abs(pl.normal.z()) < std::sin(5 * kDeg) && pl.area() >= 4.0f) {
        EXPECT_EQ(pl.label, roomscan::PlaneClass::wall)
          << "plane " << pl.id << " (" << pl.area() << " m^2) is " << roomscan::toString(pl.label);
        ++walls;
      }
    EXPECT_GE(walls, 3);
  }
}

TEST(GridPlaneSegmentationRealScans, Lms400FloorAndTableMatchThePlanesOfPclsTutorial)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  // plane_0 (the floor) and plane_1 (the table top) are what PCL's RANSAC tutorial extracts from the scene.
  const Result r = extractFile(dataDir() + "/lms400/table_scene_lms400_downsampled_voxel_ascii.pcd");
  for (const std::string name : {"table_scene_lms400_plane_0.pcd", "table_scene_lms400_plane_1.pcd"}) {
    SCOPED_TRACE(name);
    Cloud ref;
    roomscan::loadXYZ(dataDir() + "/lms400/" + name, ref);
    ASSERT_GT(ref.size(), 1000u);
    const auto [normal, centroid] = pcaPlane(ref);
    const roomscan::Plane* match = nullptr;
    for (const auto& pl : r.planes)
      if (angleDeg(pl.normal, normal.cast<float>()) < 2.0 &&
          std::abs(pl.signedDistance(centroid.cast<float>())) < 0.02f)
        match = &pl;
    ASSERT_NE(match, nullptr) << "the plane of PCL's tutorial is not among " << r.planes.size() << " planes";
    // Most of the tutorial's inliers lie within our inlier distance of our plane, and our plane holds as many.
    std::size_t near = 0;
    for (const auto& p : ref)
      near += std::abs(match->signedDistance(p.getVector3fMap())) < r.stats.inlier_distance ? 1 : 0;
    EXPECT_GT(static_cast<double>(near), 0.95 * static_cast<double>(ref.size()));
    EXPECT_GT(static_cast<double>(match->inliers.size()), 0.85 * static_cast<double>(ref.size()));
  }
}

// The Kinect's depth levels lie 2.9e-3 * z^2 apart (7 cm at 5 m). Without the quantization model the back wall, 2.4
// deg from facing the camera, comes out as slabs facing it exactly, one level each: 4.771, 4.838, 4.906, 4.977 and
// 5.050 m are the wall, 5.125 and 5.202 m the door leaf in it (the RGB shows a door there, recessed about 12 cm:
// 1 m wide, 2.2 m tall). With it, the wall is one plane with its true tilt and the door another.
TEST(GridPlaneSegmentationRealScans, KinectOfficeBackWallIsOnePlaneAndItsDoorAnother)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  const std::string file = dataDir() + "/kinect/office1.pcd";
  const Result slabs = extractFile(file, [](auto& seg) { seg.setDepthQuantization(false); });
  std::set<pcl::index_t> wall_points, door_points; // the points of the slabs, by their depth
  int slab_count = 0;
  for (const auto& pl : slabs.planes)
    if (std::abs(pl.normal.z()) > 0.9999f && pl.centroid.z() > 4.7f && pl.centroid.z() < 5.3f &&
        pl.inliers.size() > 500) {
      ++slab_count;
      for (const auto i : pl.inliers)
        ((*slabs.cloud)[i].z < 5.09f ? wall_points : door_points).insert(i);
    }
  EXPECT_GE(slab_count, 6);
  ASSERT_GT(wall_points.size(), 80000u);
  ASSERT_GT(door_points.size(), 15000u);

  const Result r = extractFile(file);
  EXPECT_EQ(r.stats.depth_axis, 2);
  EXPECT_NEAR(r.stats.depth_step, 2.9e-3f, 0.1e-3f);
  // The largest plane facing the camera holds nearly all the wall's slabs, and little else.
  const roomscan::Plane* wall = nullptr;
  for (const auto& pl : r.planes)
    if (std::abs(pl.normal.z()) > 0.9f && (!wall || pl.inliers.size() > wall->inliers.size()))
      wall = &pl;
  ASSERT_NE(wall, nullptr);
  std::size_t of_wall = 0;
  for (const auto i : wall->inliers)
    of_wall += wall_points.count(i);
  EXPECT_GE(of_wall, 0.97 * wall_points.size()) << "of " << wall_points.size() << " points of the wall's slabs";
  EXPECT_GE(of_wall, 0.97 * wall->inliers.size());
  const double tilt = angleDeg(wall->normal, Eigen::Vector3f::UnitZ());
  EXPECT_GT(tilt, 1.5) << "the wall still faces the camera exactly: slabs";
  EXPECT_LT(tilt, 4.0);
  // The door is one plane of its own, behind the wall's.
  const roomscan::Plane* door = nullptr;
  std::size_t of_door = 0;
  for (const auto& pl : r.planes) {
    std::size_t n = 0;
    for (const auto i : pl.inliers)
      n += door_points.count(i);
    if (n > of_door) {
      of_door = n;
      door = &pl;
    }
  }
  ASSERT_NE(door, nullptr);
  EXPECT_NE(door, wall);
  EXPECT_GE(of_door, 0.97 * door_points.size());
  EXPECT_GT(std::abs(wall->signedDistance(door->centroid)), 0.08f);
}

// The ceiling of room_scan1 and room_scan2 is bent: in three parts 2.5 deg apart (each flat to 0.7 cm rms), whose
// planes meet 3 cm apart at their seam; one plane through all has rms 2.1 cm (the scanner's calibration: the walls
// lean 1-2.6 deg too). A robot wants one ceiling: the large parts whose planes meet within the merge distance join.
TEST(GridPlaneSegmentationRealScans, PclRoomCeilingIsOnePlaneThoughTheScannerBentIt)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  auto ceilings = [](const Result& r) {
    std::vector<const roomscan::Plane*> out;
    for (const auto& pl : r.planes)
      if (angleDeg(pl.normal, Eigen::Vector3f::UnitZ()) < 5.0 && pl.centroid.z() > 1.5f && pl.inliers.size() > 300)
        out.push_back(&pl);
    return out;
  };
  for (const std::string name : {"room_scan1.pcd", "room_scan2.pcd"}) {
    SCOPED_TRACE(name);
    const std::string file = dataDir() + "/pcl_rooms/" + name;
    const Result parts = extractFile(file, [](auto& seg) { seg.setBentMergeAngle(0.0f); });
    std::size_t part_points = 0;
    for (const auto* pl : ceilings(parts))
      part_points += pl->inliers.size();
    EXPECT_GE(ceilings(parts).size(), 2u) << "the ceiling is no longer bent: this test says nothing";

    const Result r = extractFile(file);
    const auto one = ceilings(r);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_GE(one[0]->inliers.size(), part_points);
    EXPECT_GT(one[0]->inliers.size(), 30000u);
    EXPECT_NEAR(one[0]->centroid.z(), 1.66f, 0.03f);
    EXPECT_LT(one[0]->rms, 0.03f);
  }
}

// --up auto on the scans whose frame is documented (the data's README): the floor, the ceiling and the largest wall
// get their classes from the planes alone. pcl_rooms: z up, floor at -1.26, ceiling at +1.66. Kinect office: a camera
// frame, y down (its VIEWPOINT orientation, a half turn about x, is no statement of up: the planes decide).
TEST(GridPlaneSegmentationRealScans, AutoUpFindsFloorCeilingAndWallsInTheirOwnFrames)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  struct Expected
  {
    const char* file;
    Eigen::Vector3f up;
    bool ceiling_in_view;
  };
  const Expected expected[] = {{"pcl_rooms/room_scan1.pcd", Eigen::Vector3f::UnitZ(), true},
                               {"pcl_rooms/room_scan2.pcd", Eigen::Vector3f::UnitZ(), true},
                               {"kinect/office1.pcd", -Eigen::Vector3f::UnitY(), false}};
  for (const Expected& e : expected) {
    Result r = extractFile(dataDir() + "/" + e.file);
    roomscan::PlaneClassifier classifier;
    classifier.setAutoUp(true);
    classifier.setSensorOrigin(r.cloud->sensor_origin_.head<3>());
    // As `roomscan extract` does: an organized cloud's rows may show the level axis it was scanned about (the
    // Kinect's image rows share the horizontal line through its optical centre).
    classifier.setTiltAxis(roomscan::tiltAxisOf(roomscan::findScanAxis(*r.cloud, r.cloud->sensor_origin_.head<3>())));
    classifier.classify(r.planes);
    const auto& est = classifier.getInfo().up_estimate;
    ASSERT_TRUE(est.axis_known && est.sign_known) << e.file << ": " << est.reason;
    EXPECT_GT(est.up.dot(e.up), std::cos(5.0 * kDeg)) << e.file;
    int floors = 0, ceilings = 0;
    const roomscan::Plane* largest_vertical = nullptr;
    for (const auto& p : r.planes) {
      floors += p.label == roomscan::PlaneClass::floor ? 1 : 0;
      ceilings += p.label == roomscan::PlaneClass::ceiling ? 1 : 0;
      if (std::abs(p.normal.dot(e.up)) < 0.2f && (!largest_vertical || p.area() > largest_vertical->area()))
        largest_vertical = &p;
    }
    EXPECT_EQ(floors, 1) << e.file << ": the floor as one plane";
    EXPECT_GE(ceilings, e.ceiling_in_view ? 1 : 0) << e.file;
    ASSERT_NE(largest_vertical, nullptr) << e.file;
    EXPECT_EQ(largest_vertical->label, roomscan::PlaneClass::wall) << e.file << ": the largest vertical plane";
  }
}

// The DLUT scans store VIEWPOINT 0 0 0 in a robot frame below the scanner; their rows show where it was (a tilt axis
// along y, 0.62 or 0.82 m above the origin: the README of the data), and that axis, being horizontal, rules out the
// corridor walls as floor and ceiling. Up is then known and right, or unknown: never wrong.
TEST(GridPlaneSegmentationRealScans, DlutScansFromTheirTiltAxisFindUpOrSayUnknown)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  const Eigen::Vector3f dlut_up = Eigen::Vector3f(-0.2f, 0.0f, 0.98f).normalized(); // the frame is tilted
  int scans = 0, known = 0;
  for (const std::string& file : allScans()) {
    if (file.find("/dlut/") == std::string::npos)
      continue;
    ++scans;
    Cloud::Ptr cloud = std::make_shared<Cloud>();
    roomscan::loadXYZ(file, *cloud);
    const auto axis = roomscan::findScanAxis(*cloud);
    ASSERT_TRUE(axis) << file;
    EXPECT_GT(std::abs(axis->direction.y()), 0.999f) << file;
    EXPECT_NEAR(axis->point.x(), 0.0f, 0.02f) << file;
    EXPECT_TRUE(std::abs(axis->point.z() - 0.622f) < 0.01f || std::abs(axis->point.z() - 0.823f) < 0.01f)
      << file << ": axis at z = " << axis->point.z();
    EXPECT_TRUE(roomscan::isNodding(*axis)) << file;
    cloud->sensor_origin_.head<3>() = axis->point;
    roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg;
    seg.setInputCloud(cloud);
    std::vector<roomscan::Plane> planes;
    seg.extract(planes);
    roomscan::PlaneClassifier classifier;
    classifier.setAutoUp(true);
    classifier.setSensorOrigin(axis->point);
    classifier.setTiltAxis(axis->direction);
    classifier.classify(planes);
    const auto& est = classifier.getInfo().up_estimate;
    if (!(est.axis_known && est.sign_known))
      continue;
    ++known;
    EXPECT_GT(est.up.dot(dlut_up), std::cos(10.0 * kDeg)) << file;
    const auto count = [&](roomscan::PlaneClass c) {
      return std::count_if(planes.begin(), planes.end(), [&](const roomscan::Plane& p) { return p.label == c; });
    };
    EXPECT_EQ(count(roomscan::PlaneClass::floor), 1) << file;
    EXPECT_GE(count(roomscan::PlaneClass::ceiling), 1) << file;
  }
  EXPECT_EQ(scans, 30);
  EXPECT_GE(known, 24) << "of the 30 DLUT scans, up known (the README's table: 24)";
}

// The NavVis rooms are unorganized multi-view clouds (z up) with floor and ceiling cropped away, and a VIEWPOINT that
// is no sensor position: the planes cannot tell up, and must say so rather than take a wall for the floor.
TEST(GridPlaneSegmentationRealScans, NavvisRoomsWithoutFloorOrCeilingNeverGetAWrongUp)
{
  if (!haveData())
    GTEST_SKIP() << "real scans not found in " << dataDir();
  for (const std::string& file : allScans()) {
    if (file.find("/navvis/") == std::string::npos)
      continue;
    Result r = extractFile(file);
    roomscan::PlaneClassifier classifier;
    classifier.setAutoUp(true);
    classifier.setSensorOrigin(r.cloud->sensor_origin_.head<3>());
    classifier.classify(r.planes);
    const auto& est = classifier.getInfo().up_estimate;
    if (est.axis_known && est.sign_known)
      EXPECT_GT(est.up.z(), std::cos(10.0 * kDeg)) << file << ": a known up must be the true one";
    else
      for (const auto& p : r.planes)
        EXPECT_NE(p.label, roomscan::PlaneClass::floor) << file << ": no floor while up is unknown";
  }
}
