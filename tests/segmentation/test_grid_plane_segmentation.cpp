// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/sim/virtual_tilt_scanner.h>
#include <roomscan/point_types.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/impl/grid_plane_segmentation.hpp> // for a point type of the test's own
#include <roomscan/segmentation/segcomp.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pcl/common/io.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/impl/pcl_base.hpp>
#include <pcl/register_point_struct.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <type_traits>

using roomscan::GridPlaneSegmentation;
using roomscan::Plane;

namespace test_types {
/** x, y, z and nothing else, unpadded: not PCL_ADD_POINT4D's layout. */
struct PlainXyz
{
  float x, y, z;
};
} // namespace test_types
POINT_CLOUD_REGISTER_POINT_STRUCT(test_types::PlainXyz, (float, x, x)(float, y, y)(float, z, z))
template class roomscan::GridPlaneSegmentation<test_types::PlainXyz>;

namespace {

constexpr float kDeg = static_cast<float>(M_PI / 180.0);

/** A box room 7 x 5 x 2.8 m with two coplanar desks 0.5 m apart, a cupboard in front of a wall, a low table. */
const char* kRoom = R"({
  "name": "known",
  "scanner": {"position": [-1.0, 0.3, 1.4], "yaw_deg": 0},
  "primitives": [
    {"type": "room", "id": "room", "center": [0, 0, 1.4], "size": [7, 5, 2.8]},
    {"type": "box", "id": "desk1", "center": [0.5, -2.0, 0.735], "size": [1.4, 0.8, 0.03], "face_classes": {"+z": "table"}},
    {"type": "box", "id": "desk2", "center": [2.4, -2.0, 0.735], "size": [1.4, 0.8, 0.03], "face_classes": {"+z": "table"}},
    {"type": "box", "id": "cupboard", "center": [3.2, 1.2, 1.0], "size": [0.5, 1.2, 2.0], "class": "cupboard"},
    {"type": "box", "id": "low_table", "center": [1.0, 0.9, 0.45], "size": [1.0, 0.7, 0.04], "face_classes": {"+z": "table"}}
  ]})";

struct Sweep
{
  roomscan::SimulatedSweep sweep;
  std::vector<int> labels;
  std::vector<roomscan::GroundTruthPlane> planes;
};

Sweep
simulate(const roomscan::Scene& scene, double noise, const Eigen::Isometry3f& T, std::uint64_t seed = 1)
{
  roomscan::VirtualTiltScanner::Params p;
  p.noise_sigma = noise;
  p.seed = seed;
  const roomscan::VirtualTiltScanner sim(scene, p);
  Sweep s;
  s.sweep = sim.simulate(1)[0];
  std::vector<roomscan::GroundTruthPlane> unused;
  roomscan::transformSweep(T, s.sweep, unused);
  sim.groundTruth(s.sweep, s.labels, s.planes); // significance counted in the grid the extractor sees
  return s;
}

/** The id of every ground-truth plane of the sweep by its name ("table/+z", "room/floor", ...). */
std::map<std::string, int>
planeIdsByName(const Sweep& s)
{
  std::map<std::string, int> id;
  for (const auto& g : s.planes)
    id[g.name] = g.id;
  return id;
}

Eigen::Isometry3f
randomPose(std::mt19937& rng, float offset)
{
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> angle(0.2f, 3.0f);
  return Eigen::Translation3f(offset * n(rng), offset * n(rng), offset * n(rng)) *
         Eigen::AngleAxisf(angle(rng), Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized());
}

std::vector<Plane>
extract(const pcl::PointCloud<roomscan::PointScan>::ConstPtr& cloud, roomscan::GridPlaneParams params = {})
{
  GridPlaneSegmentation<roomscan::PointScan> seg;
  seg.setParams(params);
  seg.setInputCloud(cloud);
  std::vector<Plane> planes;
  seg.extract(planes);
  return planes;
}

/** Every significant ground-truth plane matched by exactly one detected plane within the angle and
  * distance tolerances, and every detected plane explained by a ground-truth face. */
void
expectPlanesMatch(const Sweep& s, const std::vector<Plane>& planes, float max_angle_deg, float max_dist)
{
  std::map<int, int> detections_of; // gt id -> number of detected planes that are mostly on it
  for (const auto& pl : planes) {
    std::map<int, int> votes;
    for (auto i : pl.inliers)
      ++votes[s.sweep.faces[i]];
    const auto best =
      std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    ASSERT_NE(best, votes.end());
    const auto gt = std::find_if(s.planes.begin(), s.planes.end(), [&](const auto& g) { return g.id == best->first; });
    ASSERT_NE(gt, s.planes.end()) << "plane " << pl.id << " lies on no planar face";
    EXPECT_GE(best->second, 0.8 * pl.inliers.size()) << "plane " << pl.id << " mixes faces: " << gt->name;
    const float angle = std::acos(std::min(1.0f, std::abs(pl.normal.dot(gt->normal)))) / kDeg;
    EXPECT_LT(angle, max_angle_deg) << gt->name;
    EXPECT_GT(pl.normal.dot(gt->normal), 0.0f) << gt->name << ": both normals face the sensor";
    // the planes are within max_dist of each other where the points are
    EXPECT_LT(std::abs(gt->normal.dot(pl.centroid) - gt->d), max_dist) << gt->name;
    EXPECT_LT(
      std::abs(pl.signedDistance(gt->normal * gt->d + (pl.centroid - gt->normal * gt->normal.dot(pl.centroid)))),
      max_dist)
      << gt->name;
    ++detections_of[gt->id];
  }
  for (const auto& g : s.planes) {
    if (!g.significant)
      continue;
    EXPECT_EQ(detections_of[g.id], 1) << g.name << " (" << g.cells << " cells)";
  }
}

} // namespace

TEST(GridPlaneSegmentation, FindsEveryPlaneOfRotatedBoxRoomsWithinHalfADegreeAndOneCentimetre)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Isometry3f T = trial == 0 ? Eigen::Isometry3f::Identity() : randomPose(rng, 30.0f);
    const Sweep s = simulate(scene, 0.0, T);
    auto cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
    const auto planes = extract(cloud);
    SCOPED_TRACE("trial " + std::to_string(trial));
    expectPlanesMatch(s, planes, 0.5f, 0.01f);
  }
}

TEST(GridPlaneSegmentation, SplitsCoplanarButSeparateTables)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  const auto planes = extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
  std::set<int> desk_planes;
  std::map<std::string, int> by_name;
  for (const auto& g : s.planes)
    by_name[g.name] = g.id;
  for (const auto& pl : planes) {
    std::map<int, int> votes;
    for (auto i : pl.inliers)
      ++votes[s.sweep.faces[i]];
    const int d1 = votes[by_name["desk1/+z"]], d2 = votes[by_name["desk2/+z"]];
    if (d1 + d2 > static_cast<int>(pl.inliers.size()) / 2) {
      EXPECT_TRUE(d1 == 0 || d2 == 0) << "one plane covers both desks";
      desk_planes.insert(pl.id);
    }
  }
  EXPECT_EQ(desk_planes.size(), 2u);
}

TEST(GridPlaneSegmentation, ScoresAboveNinetyFivePercentMeanF1OnNoisySweeps)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  std::mt19937 rng(5);
  roomscan::SegComp segcomp;
  double sum = 0;
  const int trials = 4;
  for (int trial = 0; trial < trials; ++trial) {
    const Sweep s = simulate(scene, 0.01, randomPose(rng, 5.0f), 100 + trial);
    const auto planes = extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
    std::vector<int> labels(s.sweep.cloud.size(), -1);
    for (const auto& pl : planes)
      for (auto i : pl.inliers)
        labels[i] = pl.id;
    const auto r = segcomp.compare(labels, s.labels);
    EXPECT_GE(r.f1, 0.85) << "trial " << trial;
    sum += r.f1;
  }
  EXPECT_GE(sum / trials, 0.95);
}

TEST(GridPlaneSegmentation, SameSeedSameOutputAtOneAndTwoThreads)
{
  const auto scene = roomscan::Scene::load("office");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  auto cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
  roomscan::GridPlaneParams p;
  p.seed = 77;
  p.threads = 1;
  const auto a = extract(cloud, p);
  const auto a2 = extract(cloud, p);
  p.threads = 2;
  const auto b = extract(cloud, p);
  ASSERT_FALSE(a.empty());
  for (const auto* other : {&a2, &b}) {
    ASSERT_EQ(a.size(), other->size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].inliers, (*other)[k].inliers);
      EXPECT_EQ(a[k].normal, (*other)[k].normal);
      EXPECT_EQ(a[k].d, (*other)[k].d);
    }
  }
}

TEST(GridPlaneSegmentation, NanPointsAndIndicesAcrossStreamsChangeOnlyTheIndices)
{
  // The cloud is read in streams of 65536 indices: NaN points between the finite ones move the stream
  // boundaries, and an index list picks the same points again. The planes must stay the same. A point is missing
  // when any of its coordinates is NaN or infinite.
  const auto scene = roomscan::Scene::load("office");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  auto dense = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
  ASSERT_GT(dense->size(), 65536u);
  auto holed = std::make_shared<pcl::PointCloud<roomscan::PointScan>>();
  holed->sensor_origin_ = dense->sensor_origin_;
  std::vector<pcl::index_t> to_dense; // holed index -> dense index (-1: not finite)
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < dense->size(); ++i) {
    holed->push_back((*dense)[i]);
    to_dense.push_back(static_cast<pcl::index_t>(i));
    if (i % 3 == 2) {
      roomscan::PointScan missing = (*dense)[i]; // all NaN, or one coordinate infinite or NaN
      const int kind = static_cast<int>(i / 3 % 4);
      if (kind == 0)
        missing.x = missing.y = missing.z = nan;
      else if (kind == 1)
        missing.x = inf;
      else if (kind == 2)
        missing.y = -inf;
      else
        missing.z = nan;
      holed->push_back(missing);
      to_dense.push_back(-1);
    }
  }
  roomscan::GridPlaneParams p;
  p.threads = 2;
  const auto a = extract(dense, p);
  const auto b = extract(holed, p);
  GridPlaneSegmentation<roomscan::PointScan> seg;
  seg.setParams(p);
  seg.setInputCloud(holed);
  auto indices = std::make_shared<pcl::Indices>();
  for (std::size_t i = 0; i < holed->size(); ++i)
    if (to_dense[i] >= 0 || i % 2 == 0) // every finite point and half the NaN ones: other stream boundaries
      indices->push_back(static_cast<pcl::index_t>(i));
  seg.setIndices(indices);
  std::vector<Plane> c;
  seg.extract(c);
  ASSERT_FALSE(a.empty());
  for (const std::vector<Plane>* other : {&b, static_cast<const std::vector<Plane>*>(&c)}) {
    ASSERT_EQ(a.size(), other->size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k].normal.dot((*other)[k].normal), 1.0f, 1e-6f) << "plane " << k;
      EXPECT_NEAR(a[k].d, (*other)[k].d, 1e-5f) << "plane " << k;
      pcl::Indices mapped;
      for (auto i : (*other)[k].inliers) {
        ASSERT_GE(to_dense[i], 0) << "a NaN point is an inlier";
        mapped.push_back(to_dense[i]);
      }
      EXPECT_EQ(mapped, a[k].inliers) << "plane " << k;
    }
  }
}

TEST(GridPlaneSegmentation, EveryPointTypeGivesTheSamePlanes)
{
  // The cloud is read through each type's own layout (four packed floats with PCL_ADD_POINT4D, field by field
  // otherwise): the same points give the same planes and inliers, bit for bit, whatever else the points hold.
  const auto scene = roomscan::Scene::load("office");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  auto scan = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
  auto run = [&](auto cloud) {
    pcl::copyPointCloud(*scan, *cloud);
    cloud->sensor_origin_ = scan->sensor_origin_;
    GridPlaneSegmentation<typename std::decay_t<decltype(*cloud)>::PointType> seg;
    seg.setInputCloud(cloud);
    std::vector<Plane> planes;
    seg.extract(planes);
    return planes;
  };
  const auto a = extract(scan);
  ASSERT_GE(a.size(), 5u);
  const std::vector<Plane> others[] = {run(std::make_shared<pcl::PointCloud<pcl::PointXYZ>>()),
                                       run(std::make_shared<pcl::PointCloud<pcl::PointXYZI>>()),
                                       run(std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>()),
                                       run(std::make_shared<pcl::PointCloud<test_types::PlainXyz>>())};
  for (const auto& b : others) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].normal, b[k].normal) << "plane " << k;
      EXPECT_EQ(a[k].d, b[k].d) << "plane " << k;
      EXPECT_EQ(a[k].inliers, b[k].inliers) << "plane " << k;
    }
  }
}

TEST(GridPlaneSegmentation, HonoursIndices)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  const Sweep s = simulate(scene, 0.005, Eigen::Isometry3f::Identity());
  auto cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
  // Only the upper half of the scan lines: no floor (the tilt is below the horizon in the lower rows).
  auto indices = std::make_shared<pcl::Indices>();
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if ((*cloud)[i].tilt > 0.1f)
      indices->push_back(static_cast<pcl::index_t>(i));
  GridPlaneSegmentation<roomscan::PointScan> seg;
  seg.setInputCloud(cloud);
  seg.setIndices(indices);
  std::vector<Plane> planes;
  seg.extract(planes);
  ASSERT_FALSE(planes.empty());
  const std::set<pcl::index_t> allowed(indices->begin(), indices->end());
  for (const auto& pl : planes) {
    for (auto i : pl.inliers)
      ASSERT_TRUE(allowed.count(i)) << i;
    EXPECT_LT(pl.normal.dot(Eigen::Vector3f::UnitZ()), 0.9f) << "the floor is not among the indices";
  }
}

TEST(GridPlaneSegmentation, SegmentGivesPclCoefficientsAndIndices)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::copyPointCloud(s.sweep.cloud, *xyz);
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setInputCloud(xyz);
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  seg.segment(coefficients, inliers);
  ASSERT_GE(coefficients.size(), 6u);
  ASSERT_EQ(coefficients.size(), inliers.size());
  for (std::size_t k = 0; k < coefficients.size(); ++k) {
    ASSERT_EQ(coefficients[k].values.size(), 4u);
    const Eigen::Vector4f c(coefficients[k].values[0], coefficients[k].values[1], coefficients[k].values[2],
                            coefficients[k].values[3]);
    EXPECT_NEAR(c.head<3>().norm(), 1.0f, 1e-4f);
    double rms = 0;
    for (auto i : inliers[k].indices)
      rms += std::pow(c.head<3>().dot((*xyz)[i].getVector3fMap()) + c[3], 2);
    EXPECT_LT(std::sqrt(rms / inliers[k].indices.size()), 0.02);
    if (k > 0) {
      EXPECT_LE(inliers[k].indices.size(), inliers[k - 1].indices.size());
    }
  }
}

TEST(GridPlaneSegmentation, AgreesWithPclSacSegmentationOnASinglePlane)
{
  // Oracle: a noisy tilted plane with 20 % outliers; PCL's RANSAC with optimized coefficients is the reference.
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  const Eigen::Vector3f n = Eigen::Vector3f(0.2f, -0.3f, 0.93f).normalized();
  const float d = 1.3f;
  const Eigen::Vector3f a = n.unitOrthogonal(), b = n.cross(a);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i = 0; i < 40000; ++i) {
    pcl::PointXYZ p;
    if (i % 5 == 0)
      p.getVector3fMap() = Eigen::Vector3f(u(rng), u(rng), u(rng));
    else
      p.getVector3fMap() = d * n + u(rng) * a + u(rng) * b + noise(rng) * n;
    cloud->push_back(p);
  }
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(0.02);
  sac.setOptimizeCoefficients(true);
  sac.setInputCloud(cloud);
  pcl::PointIndices sac_inliers;
  pcl::ModelCoefficients sac_coef;
  sac.segment(sac_inliers, sac_coef);
  Eigen::Vector3f sn(sac_coef.values[0], sac_coef.values[1], sac_coef.values[2]);
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setInputCloud(cloud);
  std::vector<Plane> planes;
  seg.extract(planes);
  ASSERT_GE(planes.size(), 1u);
  const Plane& p = planes[0];
  EXPECT_LT(std::acos(std::min(1.0f, std::abs(p.normal.dot(sn)))) / kDeg, 0.1f);
  EXPECT_LT(std::acos(std::min(1.0f, std::abs(p.normal.dot(n)))) / kDeg, 0.1f);
  EXPECT_NEAR(std::abs(p.d), std::abs(sac_coef.values[3]), 0.005f);
  EXPECT_GT(p.inliers.size(), 0.9 * sac_inliers.indices.size());
}

TEST(GridPlaneSegmentation, RobustToEmptyNanSinglePointCollinearAndDuplicatePoints)
{
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  std::vector<Plane> planes;
  seg.extract(planes); // no input at all
  EXPECT_TRUE(planes.empty());
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  seg.setInputCloud(cloud);
  seg.extract(planes);
  EXPECT_TRUE(planes.empty());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud->assign(5000, pcl::PointXYZ(nan, nan, nan));
  seg.setInputCloud(cloud);
  seg.extract(planes);
  EXPECT_TRUE(planes.empty());
  cloud->assign(1, pcl::PointXYZ(1, 2, 3));
  seg.setInputCloud(cloud);
  seg.extract(planes);
  EXPECT_TRUE(planes.empty());
  // Collinear points (a line through many cells) and thousands of copies of one point.
  cloud->clear();
  for (int i = 0; i < 20000; ++i)
    cloud->push_back(pcl::PointXYZ(0.001f * i, 0.0005f * i, 0.0002f * i));
  for (int i = 0; i < 20000; ++i)
    cloud->push_back(pcl::PointXYZ(-5.0f, -5.0f, -5.0f));
  seg.setInputCloud(cloud);
  seg.extract(planes);
  EXPECT_TRUE(planes.empty());
  for (const auto& pl : planes)
    EXPECT_TRUE(pl.normal.allFinite());
}

TEST(GridPlaneSegmentation, WorksFarFromTheOrigin)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  for (float offset : {5.0e4f, 1.0e6f}) {
    const Eigen::Isometry3f T(Eigen::Translation3f(offset, -offset, 0.5f * offset));
    const Sweep s = simulate(scene, 0.0, T);
    const auto planes = extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
    SCOPED_TRACE("offset " + std::to_string(offset));
    // float coordinates at 1e6 m are quantized to 6 cm, which bounds the accuracy of the input itself
    expectPlanesMatch(s, planes, 1.0f, offset > 1e5f ? 0.15f : 0.02f);
  }
}

/** The planes of a sweep and the statistics, with the same parameters at any call. */
struct Extraction
{
  std::vector<Plane> planes;
  roomscan::GridPlaneStats stats;
};

template<typename PointT>
Extraction
extractWithStats(const typename pcl::PointCloud<PointT>::ConstPtr& cloud, int threads = 1)
{
  GridPlaneSegmentation<PointT> seg;
  roomscan::GridPlaneParams p;
  p.threads = threads;
  seg.setParams(p);
  seg.setInputCloud(cloud);
  Extraction e;
  seg.extract(e.planes);
  e.stats = seg.getStats();
  return e;
}

TEST(GridPlaneSegmentation, FarOutliersChangeNothingElse)
{
  // One point at 1e12 m, five at 1e30 m and one at -1e30 m on each axis, after an office sweep: the mean of all
  // points used to lie among the outliers, and every real point fell outside the grid's key range (0 planes).
  const auto scene = roomscan::Scene::load("office");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  auto clean = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
  auto dirty = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(*clean);
  std::vector<Eigen::Vector3f> far = {{1e12f, 2.0f, 1.0f}};
  for (int k = 0; k < 5; ++k)
    far.emplace_back(1e30f, 1e30f * static_cast<float>(k), -1e30f);
  for (int a = 0; a < 3; ++a)
    far.push_back(-1e30f * Eigen::Vector3f::Unit(a));
  for (const auto& x : far) {
    roomscan::PointScan q = clean->front();
    q.getVector3fMap() = x;
    dirty->push_back(q);
  }
  for (int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const Extraction a = extractWithStats<roomscan::PointScan>(clean, threads);
    const Extraction b = extractWithStats<roomscan::PointScan>(dirty, threads);
    ASSERT_GE(a.planes.size(), 10u);
    EXPECT_EQ(a.stats.out_of_range_points, 0u);
    EXPECT_EQ(b.stats.out_of_range_points, far.size());
    EXPECT_EQ(b.stats.points, a.stats.points);
    ASSERT_EQ(b.planes.size(), a.planes.size());
    for (std::size_t k = 0; k < a.planes.size(); ++k) { // bit for bit, and the outliers in no plane (label -1)
      EXPECT_EQ(b.planes[k].normal, a.planes[k].normal) << "plane " << k;
      EXPECT_EQ(b.planes[k].d, a.planes[k].d) << "plane " << k;
      EXPECT_EQ(b.planes[k].centroid, a.planes[k].centroid) << "plane " << k;
      EXPECT_EQ(b.planes[k].inliers, a.planes[k].inliers) << "plane " << k;
    }
  }
}

TEST(GridPlaneSegmentation, ExtremeAndSubnormalCoordinatesDoNotCrash)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  const Sweep s = simulate(scene, 0.005, Eigen::Isometry3f::Identity());
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::copyPointCloud(s.sweep.cloud, *cloud);
  const Extraction clean = extractWithStats<pcl::PointXYZ>(cloud);
  const float big = std::numeric_limits<float>::max(), tiny = std::numeric_limits<float>::denorm_min();
  const std::vector<pcl::PointXYZ> extremes = {{big, big, big},    {-big, -big, -big},  {big, -big, 0.0f},
                                               {0.0f, 0.0f, -big}, {tiny, -tiny, tiny}, {-tiny, 0.0f, tiny}};
  for (const auto& q : extremes)
    cloud->push_back(q);
  const Extraction e = extractWithStats<pcl::PointXYZ>(cloud);
  EXPECT_EQ(e.stats.out_of_range_points, 4u); // the subnormal ones lie at the sensor, within reach
  EXPECT_EQ(e.planes.size(), clean.planes.size());
  // Only extreme points: no plane, no crash; the ones at +FLT_MAX are the median and are kept.
  cloud->clear();
  for (int k = 0; k < 300; ++k)
    cloud->push_back(k % 3 == 0 ? pcl::PointXYZ(-big, -big, -big) : pcl::PointXYZ(big, big, big));
  const Extraction only = extractWithStats<pcl::PointXYZ>(cloud);
  EXPECT_TRUE(only.planes.empty());
  EXPECT_EQ(only.stats.out_of_range_points, 100u);
}

TEST(GridPlaneSegmentation, TheReachOfTheGridIsAQuarterOfItsKeys)
{
  // 2^19 cells less a margin of 64: about 5 km at 1 cm, 105 km at the default 20 cm.
  EXPECT_FLOAT_EQ(roomscan::gridReach(0.01f), (524288.0f - 64.0f) * 0.01f);
  EXPECT_FLOAT_EQ(roomscan::gridReach(0.2f), (524288.0f - 64.0f) * 0.2f);
  std::vector<Eigen::Vector3f> v = {{3, -1, 7}, {1, 5, 2}, {2, 0, 9}, {1e30f, 1e30f, -1e30f}};
  EXPECT_EQ(roomscan::detail::medianPoint(v), Eigen::Vector3f(3, 5, 7)); // the upper median of an even count
  std::vector<Eigen::Vector3f> none;
  EXPECT_EQ(roomscan::detail::medianPoint(none), Eigen::Vector3f::Zero());
}

TEST(GridPlaneSegmentation, InvalidParametersNameTheField)
{
  auto expectInvalid = [](auto mutate, const char* field) {
    roomscan::GridPlaneParams p;
    mutate(p);
    try {
      p.validate();
      ADD_FAILURE() << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectInvalid([](auto& p) { p.cell_size = 0; }, "cell_size");
  expectInvalid([](auto& p) { p.cell_size = -1; }, "cell_size");
  expectInvalid([](auto& p) { p.min_points_per_cell = 0; }, "min_points_per_cell");
  expectInvalid([](auto& p) { p.ransac_iterations = 0; }, "ransac_iterations");
  expectInvalid([](auto& p) { p.inlier_distance = -0.1f; }, "inlier_distance");
  expectInvalid([](auto& p) { p.merge_angle_deg = 90; }, "merge_angle_deg");
  expectInvalid([](auto& p) { p.merge_angle_deg = 0; }, "merge_angle_deg");
  expectInvalid([](auto& p) { p.merge_distance = 0; }, "merge_distance");
  expectInvalid([](auto& p) { p.min_cells = 0; }, "min_cells");
  expectInvalid([](auto& p) { p.adaptive_noise_factor = -1; }, "adaptive_noise_factor");
  expectInvalid([](auto& p) { p.recess_depth = -0.1f; }, "recess_depth");
  expectInvalid([](auto& p) { p.fit_noise_factor = -1; }, "fit_noise_factor");
  expectInvalid([](auto& p) { p.refine_passes = 0; }, "refine_passes");
  expectInvalid([](auto& p) { p.refine_passes = 9; }, "refine_passes");
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  EXPECT_THROW(seg.setCellSize(-0.2f), std::invalid_argument);
  EXPECT_FLOAT_EQ(seg.getCellSize(), 0.2f); // unchanged after the refused value
  EXPECT_THROW(seg.setNumberOfThreads(-1), std::invalid_argument);
}

TEST(GridPlaneSegmentation, RefinementRecoversTheBorderPoints)
{
  const auto scene = roomscan::Scene::load("office");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  auto cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
  roomscan::GridPlaneParams p;
  auto labelled = [&](const std::vector<Plane>& planes) {
    std::size_t n = 0, correct = 0;
    for (const auto& pl : planes) {
      std::map<int, int> votes;
      for (auto i : pl.inliers)
        ++votes[s.labels[i]];
      int best = 0;
      for (const auto& [k, v] : votes)
        if (k >= 0)
          best = std::max(best, v);
      n += pl.inliers.size();
      correct += best;
    }
    return std::make_pair(n, correct);
  };
  p.refine = false;
  const auto plain = labelled(extract(cloud, p));
  p.refine = true;
  const auto refined = labelled(extract(cloud, p));
  EXPECT_GT(refined.second, plain.second * 1.02) << "refinement adds correctly labelled points";
  EXPECT_GT(static_cast<double>(refined.second) / refined.first, 0.97);
}

TEST(GridPlaneSegmentation, OutlinesAreOnThePlaneAndBoundTheInliers)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  // At 5 mm every plane is refitted to its final inliers; at 3 cm the noise widens the bands and none is.
  for (const double noise : {0.005, 0.03}) {
    const Sweep s = simulate(scene, noise, Eigen::Isometry3f::Identity());
    auto cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
    for (auto type : {roomscan::OutlineType::bbox, roomscan::OutlineType::hull, roomscan::OutlineType::cells}) {
      roomscan::GridPlaneParams p;
      p.outline = type;
      const auto planes = extract(cloud, p);
      ASSERT_FALSE(planes.empty());
      for (const auto& pl : planes) {
        ASSERT_GE(pl.outline.size(), 4u) << roomscan::toString(type);
        for (const auto& v : pl.outline)
          EXPECT_LT(pl.distance(v), 1e-3f);
        const float area = pl.area();
        EXPECT_GT(area, 0.0f);
        // rms, boxes and rectangle describe exactly the inliers
        double sq = 0;
        for (auto i : pl.inliers) {
          const Eigen::Vector3f x = (*cloud)[i].getVector3fMap();
          sq += std::pow(pl.signedDistance(x), 2);
          EXPECT_TRUE((x.array() >= pl.box_min.array() - 1e-5f).all() &&
                      (x.array() <= pl.box_max.array() + 1e-5f).all());
          const Eigen::Vector2f q = pl.toPlane(x);
          EXPECT_TRUE((q.array() >= pl.rect_min.array() - 1e-4f).all() &&
                      (q.array() <= pl.rect_max.array() + 1e-4f).all());
        }
        EXPECT_NEAR(pl.rms, std::sqrt(sq / pl.inliers.size()), 2e-4);
        if (type == roomscan::OutlineType::hull) {
          EXPECT_LE(area, pl.rectangleArea() * 1.001f);
        } else if (type == roomscan::OutlineType::bbox) {
          EXPECT_NEAR(area, pl.rectangleArea(), 1e-3f * pl.rectangleArea());
        }
      }
    }
  }
}

TEST(GridPlaneSegmentation, MeasuresTheRangeNoiseAndWidensTheThresholdsOnlyWhenNeeded)
{
  // A rotated room: planes that lie exactly on cell boundaries (the axis-aligned case) have their noise cut in
  // half by the grid, and their cells underestimate it.
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  std::mt19937 rng(17);
  const Eigen::Isometry3f pose = randomPose(rng, 3.0f);
  auto run = [](const Sweep& s, float factor, roomscan::GridPlaneStats& st) {
    GridPlaneSegmentation<roomscan::PointScan> seg;
    seg.setAdaptiveNoiseFactor(factor);
    seg.setInputCloud(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
    std::vector<Plane> planes;
    seg.extract(planes);
    st = seg.getStats();
    std::vector<int> labels(s.sweep.cloud.size(), -1);
    for (const auto& pl : planes)
      for (auto i : pl.inliers)
        labels[i] = pl.id;
    return roomscan::SegComp().compare(labels, s.labels).f1;
  };
  for (double noise : {0.01, 0.02, 0.03}) {
    SCOPED_TRACE("noise " + std::to_string(noise));
    const Sweep s = simulate(scene, noise, pose, 3);
    roomscan::GridPlaneStats st, off;
    const double f1 = run(s, 3.0f, st), f1_off = run(s, 0.0f, off);
    EXPECT_NEAR(st.noise_sigma, noise, 0.15 * noise); // the simulator's range noise, measured on the cells
    EXPECT_FLOAT_EQ(off.inlier_distance, 0.05f);      // switched off: the thresholds stay as given
    const float widened = 3.0f * st.noise_sigma;
    if (widened <= 0.05f) {
      EXPECT_FLOAT_EQ(st.inlier_distance, 0.05f); // the paper's values stand while they cover 3 sigma
      EXPECT_FLOAT_EQ(st.merge_angle_deg, 15.0f);
      EXPECT_EQ(f1, f1_off);
    } else {
      EXPECT_NEAR(st.inlier_distance, widened, 1e-6f);
      EXPECT_FLOAT_EQ(st.merge_distance, 0.05f); // compared with centroids, whose noise averages out
      EXPECT_GT(st.merge_angle_deg, 15.0f);
      EXPECT_LE(st.merge_angle_deg, 30.0f);
    }
    std::printf("noise %.2f m: sigma measured %.4f m, F1 %.3f (thresholds fixed: %.3f)\n", noise, st.noise_sigma, f1,
                f1_off);
  }
  // In the built-in office at 3 cm noise (far walls, many small faces) the widened thresholds pay off clearly.
  const Sweep office = simulate(roomscan::Scene::load("office"), 0.03, Eigen::Isometry3f::Identity(), 8);
  roomscan::GridPlaneStats st, off;
  const double f1 = run(office, 3.0f, st), f1_off = run(office, 0.0f, off);
  std::printf("office, noise 0.03 m: sigma measured %.4f m, F1 %.3f (thresholds fixed: %.3f)\n", st.noise_sigma, f1,
              f1_off);
  EXPECT_NEAR(st.noise_sigma, 0.03, 0.15 * 0.03);
  EXPECT_GT(f1, f1_off + 0.1);
}

TEST(GridPlaneSegmentation, AWallBrokenByARecessedDoorIsOnePlane)
{
  // A floor-to-ceiling door, 15 cm deep in its recess, cuts the wall in two; the sensor sees into the recess
  // (not through the wall), so the two wall pieces are one plane, and the door leaf is its own.
  const char* kDoorRoom = R"({
    "name": "door",
    "scanner": {"position": [0.0, 0.0, 1.4], "yaw_deg": 90},
    "primitives": [
      {"type": "room", "id": "room", "center": [0, 0, 1.4], "size": [7, 5, 2.8],
       "holes": [{"face": "+y", "rect": [3.0, 0.0, 4.0, 2.8]}]},
      {"type": "rectangle", "id": "jamb_l", "class": "other", "corner": [-0.5, 2.5, 0.0], "edge_u": [0, 0.15, 0],
       "edge_v": [0, 0, 2.8]},
      {"type": "rectangle", "id": "jamb_r", "class": "other", "corner": [0.5, 2.5, 0.0], "edge_u": [0, 0.15, 0],
       "edge_v": [0, 0, 2.8]},
      {"type": "rectangle", "id": "door", "class": "door", "corner": [-0.5, 2.65, 0.0], "edge_u": [1, 0, 0],
       "edge_v": [0, 0, 2.8]}
    ]})";
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kDoorRoom), "door");
  const Sweep s = simulate(scene, 0.01, Eigen::Isometry3f::Identity());
  const auto planes = extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
  int wall_planes = 0, door_planes = 0;
  for (const auto& pl : planes) {
    std::map<std::string, int> votes;
    for (auto i : pl.inliers) {
      const auto g =
        std::find_if(s.planes.begin(), s.planes.end(), [&](const auto& q) { return q.id == s.sweep.faces[i]; });
      ++votes[g == s.planes.end() ? "" : g->name];
    }
    wall_planes += votes["room/wall+y"] > static_cast<int>(pl.inliers.size()) / 2;
    door_planes += votes["door"] > static_cast<int>(pl.inliers.size()) / 2;
  }
  EXPECT_EQ(wall_planes, 1);
  EXPECT_EQ(door_planes, 1);
  // With recesses counted as seeing through, the wall falls apart at the door.
  roomscan::GridPlaneParams strict;
  strict.recess_depth = 0.0f;
  int strict_wall_planes = 0;
  for (const auto& pl : extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud), strict)) {
    int on_wall = 0;
    for (auto i : pl.inliers) {
      const auto g =
        std::find_if(s.planes.begin(), s.planes.end(), [&](const auto& q) { return q.id == s.sweep.faces[i]; });
      on_wall += g != s.planes.end() && g->name == "room/wall+y";
    }
    strict_wall_planes += on_wall > static_cast<int>(pl.inliers.size()) / 2;
  }
  EXPECT_EQ(strict_wall_planes, 2);
}

TEST(GridPlaneSegmentation, AReusedSegmenterGivesWhatANewOneGives)
{
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  std::mt19937 rng(9);
  const Sweep a = simulate(scene, 0.01, randomPose(rng, 3.0f), 21);
  const Sweep b = simulate(scene, 0.01, randomPose(rng, 3.0f), 22);
  auto ca = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(a.sweep.cloud);
  auto cb = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(b.sweep.cloud);
  GridPlaneSegmentation<roomscan::PointScan> kept;
  std::vector<Plane> first, other, again;
  kept.setInputCloud(ca);
  kept.extract(first);
  kept.setInputCloud(cb);
  kept.extract(other);
  kept.setInputCloud(ca);
  kept.extract(again);
  const auto fresh_a = extract(ca), fresh_b = extract(cb);
  ASSERT_EQ(first.size(), fresh_a.size());
  ASSERT_EQ(again.size(), fresh_a.size());
  ASSERT_EQ(other.size(), fresh_b.size());
  for (std::size_t k = 0; k < fresh_a.size(); ++k) {
    EXPECT_EQ(again[k].inliers, fresh_a[k].inliers);
    EXPECT_EQ(again[k].normal, fresh_a[k].normal);
    EXPECT_EQ(first[k].inliers, fresh_a[k].inliers);
  }
  for (std::size_t k = 0; k < fresh_b.size(); ++k)
    EXPECT_EQ(other[k].inliers, fresh_b[k].inliers);
}

TEST(GridPlaneSegmentation, ADoorJambNarrowerThanACellIsFoundUntilted)
{
  // A door 15 cm deep in its recess, seen at an angle: the right jamb, a 15 cm x 2.1 m strip narrower than a
  // cell, meets the wall behind it on one border and the door in front of it on the other. Within the inlier
  // band of a jamb cell lie strips of both, on opposite sides of the jamb and at opposite ends, which tilt a
  // plain fit of it. The jamb should come out as one plane, untilted, with most of its points; today it does
  // so in only 2 of the 6 poses. Measured (seeded, deterministic: the golden tests guard the output), the plane
  // holding most of the jamb's 507 points, default fit against the plain one:
  //   pose 0 (identity) 62.8 deg, 28 % (plain 45.1 deg, 26 %): BAD, the jamb is not found. The one plane with
  //                     a majority of jamb points is a 257-point plane cutting across it (144 jamb, 61 wall,
  //                     47 door, 5 head points); the wall behind takes 95 jamb points, the door 42, and 224
  //                     are in no plane. The plain fit is as bad (two such planes, 45 and 54 deg off).
  //   pose 1             4.9 deg, 75 % (plain 7.6 deg, 51 %): bad, tilted and short of points
  //   pose 2             3.6 deg, 79 % (plain 9.5 deg, 50 %): bad, tilted beyond 3 deg
  //   pose 3             3.2 deg, 84 % (plain 11.8 deg, 62 %): bad, just beyond 3 deg
  //   pose 4             2.3 deg, 87 % (plain 6.2 deg, 70 %): good
  //   pose 5             0.5 deg, 85 % (plain 7.6 deg, 67 %): good
  // Each pose is bounded on its own, a little beyond today's value (0.25 deg, 2 points of share), so a change
  // that makes any one pose worse fails even where a median over the six would not move. Good means within
  // 3 deg with at least 78 % of the jamb's points.
  struct PoseBound
  {
    float max_angle_deg; ///< [deg]
    float min_share;     ///< of the jamb's points
  };
  constexpr PoseBound kBounds[6] = {{63.05f, 0.26f}, {5.20f, 0.73f}, {3.90f, 0.77f},
                                    {3.50f, 0.82f},  {2.60f, 0.85f}, {0.80f, 0.83f}};
  const char* kJambRoom = R"({
    "name": "jamb",
    "scanner": {"position": [-2.0, 0.3, 1.0], "yaw_deg": 45},
    "primitives": [
      {"type": "room", "id": "room", "center": [0, 0, 1.3], "size": [7, 5, 2.6],
       "holes": [{"face": "+y", "rect": [3.0, 0.0, 4.0, 2.1]}]},
      {"type": "rectangle", "id": "jamb_l", "class": "other", "corner": [-0.5, 2.5, 0.0], "edge_u": [0, 0.15, 0],
       "edge_v": [0, 0, 2.1]},
      {"type": "rectangle", "id": "jamb_r", "class": "other", "corner": [0.5, 2.5, 0.0], "edge_u": [0, 0.15, 0],
       "edge_v": [0, 0, 2.1]},
      {"type": "rectangle", "id": "head", "class": "other", "corner": [-0.5, 2.5, 2.1], "edge_u": [1, 0, 0],
       "edge_v": [0, 0.15, 0]},
      {"type": "rectangle", "id": "door", "class": "door", "corner": [-0.5, 2.65, 0.0], "edge_u": [1, 0, 0],
       "edge_v": [0, 0, 2.1]}
    ]})";
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kJambRoom), "jamb");
  std::mt19937 rng(7);
  std::vector<float> angles, shares, plain_angles, plain_shares;
  int good = 0, plain_good = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Isometry3f T = trial == 0 ? Eigen::Isometry3f::Identity() : randomPose(rng, 3.0f);
    const Sweep s = simulate(scene, 0.01, T, 40 + trial);
    const auto jamb = std::find_if(s.planes.begin(), s.planes.end(), [](const auto& g) { return g.name == "jamb_r"; });
    ASSERT_NE(jamb, s.planes.end());
    ASSERT_TRUE(jamb->significant);
    auto measure = [&](const roomscan::GridPlaneParams& params, float& angle_deg, float& share) {
      angle_deg = 90;
      share = 0;
      for (const auto& pl : extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud), params)) {
        const auto on =
          std::count_if(pl.inliers.begin(), pl.inliers.end(), [&](auto i) { return s.sweep.faces[i] == jamb->id; });
        if (on <= static_cast<long>(pl.inliers.size()) / 2)
          continue;
        angle_deg = std::acos(std::min(1.0f, std::abs(pl.normal.dot(jamb->normal)))) / kDeg;
        share = static_cast<float>(on) / static_cast<float>(jamb->points);
      }
    };
    float angle = 0, share = 0, plain_angle = 0, plain_share = 0;
    measure({}, angle, share);
    roomscan::GridPlaneParams plain;
    plain.fit_noise_factor = 0;
    plain.refine_passes = 1;
    measure(plain, plain_angle, plain_share);
    SCOPED_TRACE("pose " + std::to_string(trial));
    const bool is_good = angle < 3.0f && share >= 0.78f;
    std::printf("jamb, pose %d: angle %.2f deg (bound %.2f), %.1f %% of its points (bound %.0f %%), %s; plain fit: "
                "%.2f deg, %.1f %%\n",
                trial, angle, kBounds[trial].max_angle_deg, 100 * share, 100 * kBounds[trial].min_share,
                is_good ? "good" : "bad", plain_angle, 100 * plain_share);
    EXPECT_LE(angle, kBounds[trial].max_angle_deg);
    EXPECT_GE(share, kBounds[trial].min_share);
    angles.push_back(angle);
    shares.push_back(share);
    plain_angles.push_back(plain_angle);
    plain_shares.push_back(plain_share);
    good += is_good;
    plain_good += plain_angle < 3.0f && plain_share >= 0.78f;
  }
  EXPECT_GE(good, 2); // poses 4 and 5
  EXPECT_EQ(plain_good, 0);
  // The default fit against the plain one (no noise band, one refinement pass), over the six poses: medians
  // 3.4 deg / 82 % against 8.6 deg / 57 %.
  auto median = [](std::vector<float> v) {
    std::sort(v.begin(), v.end());
    return 0.5f * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  EXPECT_GT(median(plain_angles), median(angles) + 4.5f);
  EXPECT_GT(median(shares), median(plain_shares) + 0.2f);
}

TEST(GridPlaneSegmentation, PiecesThatNoPlaneExplainsTogetherStayApart)
{
  // Two 1.6 m square patches 0.6 m apart, nothing seen between them (a hidden gap). The second one's centre lies
  // on the first one's plane, but it is turned 12 deg about its centre: within the merge angle, yet no single plane
  // holds both (the joint plane's rms would be about 5 cm). Both must come out on their own, each true to 0.5 deg.
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.004f);
  std::uniform_real_distribution<float> u(-0.8f, 0.8f);
  const Eigen::Vector3f n_a = Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f n_b = Eigen::AngleAxisf(12.0f * kDeg, Eigen::Vector3f::UnitY()) * n_a;
  const Eigen::Vector3f c_a(0, 0, 0), c_b(2.2f, 0, 0);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& [c, n] : {std::pair{c_a, n_a}, std::pair{c_b, n_b}}) {
    const Eigen::Vector3f a = n.cross(Eigen::Vector3f::UnitY()).normalized(), b = n.cross(a);
    for (int i = 0; i < 12000; ++i) {
      pcl::PointXYZ p;
      p.getVector3fMap() = c + u(rng) * a + u(rng) * b + noise(rng) * n;
      cloud->push_back(p);
    }
  }
  cloud->sensor_origin_ = Eigen::Vector4f(1.1f, 0.3f, 2.5f, 0);
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setInputCloud(cloud);
  seg.setMinCells(5);
  std::vector<Plane> planes;
  seg.extract(planes);
  ASSERT_EQ(planes.size(), 2u);
  for (const Eigen::Vector3f& n : {n_a, n_b}) {
    double best = 90;
    for (const auto& pl : planes)
      best = std::min(best, std::acos(std::min(1.0, std::abs(static_cast<double>(pl.normal.dot(n))))) / kDeg);
    EXPECT_LT(best, 0.5);
  }
  for (const auto& pl : planes)
    EXPECT_GT(pl.inliers.size(), 10000u);
}

TEST(GridPlaneSegmentation, ASmallPieceOnTwoPlanesDoesNotChainThemIntoOne)
{
  // A floor (A), a board (C) tilted 10 deg up from a hinge line on the floor, and a small piece (B) of the floor
  // next to the hinge, nothing seen between them (hidden gaps). B's centre lies on A's plane and, 3.5 cm off,
  // on C's plane too: each pair with B passes the coplanarity test, while C's centre lies 16 cm off A's plane.
  // Merging B with one of them must not chain A and C into one plane: both come out, each true to 0.5 deg.
  std::mt19937 rng(9);
  std::normal_distribution<float> noise(0.0f, 0.004f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const Eigen::Vector3f n_a = Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f n_c = Eigen::AngleAxisf(-10.0f * kDeg, Eigen::Vector3f::UnitY()) * n_a;
  const Eigen::Vector3f hinge(0.6f, 0, 0), along_c = n_c.cross(Eigen::Vector3f::UnitY()).normalized();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  auto patch = [&](const Eigen::Vector3f& origin, const Eigen::Vector3f& a, const Eigen::Vector3f& n, float len_a,
                   float len_b, int count) {
    for (int i = 0; i < count; ++i) {
      pcl::PointXYZ p;
      p.getVector3fMap() = origin + len_a * u(rng) * a + len_b * u(rng) * Eigen::Vector3f::UnitY() + noise(rng) * n;
      cloud->push_back(p);
    }
  };
  patch(Eigen::Vector3f(-2.6f, 0, 0), Eigen::Vector3f::UnitX(), n_a, 2.4f, 2.4f, 12000); // A: x in [-2.6, -0.2]
  patch(Eigen::Vector3f(0.3f, 1.0f, 0), Eigen::Vector3f::UnitX(), n_a, 0.2f, 0.4f, 250); // B: x in [0.3, 0.5]
  patch(hinge + 0.3f * along_c * (along_c.x() > 0 ? 1.0f : -1.0f), along_c * (along_c.x() > 0 ? 1.0f : -1.0f), n_c,
        1.4f, 2.4f, 7000); // C: from 0.3 m beyond the hinge
  cloud->sensor_origin_ = Eigen::Vector4f(-0.5f, 1.2f, 3.0f, 0);
  GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setInputCloud(cloud);
  std::vector<Plane> planes;
  seg.extract(planes);
  for (const Eigen::Vector3f& n : {n_a, n_c}) {
    double best = 90;
    std::size_t points = 0;
    for (const auto& pl : planes) {
      const double angle = std::acos(std::min(1.0, std::abs(static_cast<double>(pl.normal.dot(n))))) / kDeg;
      if (angle < best) {
        best = angle;
        points = pl.inliers.size();
      }
    }
    EXPECT_LT(best, 0.5);
    EXPECT_GT(points, (n == n_a ? 12000u : 7000u) * 9 / 10);
  }
}

TEST(GridPlaneSegmentation, NoPlaneAcrossTheStepFromAWallToARecessedDoor)
{
  // A door 16 cm deep in its recess, seen at an angle at 3 cm range noise: one jamb faces away from the sensor,
  // so the wall steps back to the door there with no surface in between. The cells along that edge hold strips
  // of both, and their planes, tilted across the step, grow into a column region. Such a plane takes only
  // points that the wall and the door hold within the noise: it must not come out as a plane, and the wall and
  // the door must keep their points.
  const char* kStepRoom = R"({
    "name": "step",
    "scanner": {"position": [-2.2, -0.5, 1.2], "yaw_deg": 60},
    "primitives": [
      {"type": "room", "id": "room", "center": [0, 0, 1.4], "size": [7, 5, 2.8],
       "holes": [{"face": "+y", "rect": [3.5, 0.0, 4.5, 2.2]}]},
      {"type": "rectangle", "id": "jamb_l", "class": "other", "corner": [0.0, 2.5, 0.0], "edge_u": [0, 0.16, 0],
       "edge_v": [0, 0, 2.2]},
      {"type": "rectangle", "id": "jamb_r", "class": "other", "corner": [1.0, 2.5, 0.0], "edge_u": [0, 0.16, 0],
       "edge_v": [0, 0, 2.2]},
      {"type": "rectangle", "id": "head", "class": "other", "corner": [0.0, 2.5, 2.2], "edge_u": [1, 0, 0],
       "edge_v": [0, 0.16, 0]},
      {"type": "rectangle", "id": "door", "class": "door", "corner": [0.0, 2.66, 0.0], "edge_u": [1, 0, 0],
       "edge_v": [0, 0, 2.2]}
    ]})";
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kStepRoom), "step");
  std::mt19937 rng(11);
  int across = 0, plain_across = 0, weak = 0;
  double f1 = 0, plain_f1 = 0;
  constexpr int kTrials = 6;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Isometry3f T = trial == 0 ? Eigen::Isometry3f::Identity() : randomPose(rng, 3.0f);
    const Sweep s = simulate(scene, 0.03, T, 60 + trial);
    auto nameOf = [&](int face) {
      const auto g = std::find_if(s.planes.begin(), s.planes.end(), [&](const auto& q) { return q.id == face; });
      return g == s.planes.end() ? std::string() : g->name;
    };
    const auto wall =
      std::find_if(s.planes.begin(), s.planes.end(), [](const auto& g) { return g.name == "room/wall+y"; });
    ASSERT_NE(wall, s.planes.end());
    // Planes across the step: most of their points on the wall and the door, a fifth at least on each, and a
    // normal more than 10 deg off theirs.
    auto run = [&](const roomscan::GridPlaneParams& params, int& n_across, double& score) {
      GridPlaneSegmentation<roomscan::PointScan> seg;
      seg.setParams(params);
      seg.setInputCloud(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
      std::vector<Plane> planes;
      seg.extract(planes);
      weak += params.min_plane_gain > 0 ? static_cast<int>(seg.getStats().weak_regions) : 0;
      std::vector<int> labels(s.sweep.cloud.size(), -1);
      for (const auto& pl : planes) {
        int on_wall = 0, on_door = 0;
        for (auto i : pl.inliers) {
          labels[i] = pl.id;
          const std::string name = nameOf(s.sweep.faces[i]);
          on_wall += name == "room/wall+y";
          on_door += name == "door";
        }
        const auto n = static_cast<int>(pl.inliers.size());
        const float angle = std::acos(std::min(1.0f, std::abs(pl.normal.dot(wall->normal)))) / kDeg;
        n_across += 5 * (on_wall + on_door) >= 4 * n && 5 * on_wall >= n && 5 * on_door >= n && angle > 10.0f;
      }
      score += roomscan::SegComp().compare(labels, s.labels).f1 / kTrials;
    };
    roomscan::GridPlaneParams plain;
    plain.min_plane_gain = 0;
    run({}, across, f1);
    run(plain, plain_across, plain_f1);
  }
  std::printf("planes across the step: %d (without the gain test: %d); mean F1 %.3f (%.3f); weak regions %d\n", across,
              plain_across, f1, plain_f1, weak);
  EXPECT_EQ(across, 0);
  EXPECT_GE(plain_across, 2);
  EXPECT_GT(weak, 0);
  EXPECT_GT(f1, plain_f1);
}

TEST(GridPlaneSegmentation, EverySupportCellCountsOnceTowardsMinCells)
{
  // Coplanar pieces of a wall (split by a cupboard, a desk, a shadow) merge into one plane; they share the cells
  // along their borders, where both keep points. A shared cell supports the plane once: support_cells lists
  // distinct cells, and no plane stands on fewer than min_cells of them.
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(kRoom), "known");
  std::mt19937 rng(3);
  std::size_t planes_seen = 0;
  for (int trial = 0; trial < 4; ++trial)
    for (const double noise : {0.01, 0.03}) {
      const Sweep s = simulate(scene, noise, randomPose(rng, 5.0f), 300 + trial);
      roomscan::GridPlaneParams p;
      for (const auto& pl : extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud), p)) {
        std::vector<std::array<int, 3>> cells;
        for (const auto& k : pl.support_cells)
          cells.push_back({k.x(), k.y(), k.z()});
        std::sort(cells.begin(), cells.end());
        const auto distinct = std::unique(cells.begin(), cells.end()) - cells.begin();
        EXPECT_EQ(distinct, static_cast<long>(pl.support_cells.size()))
          << "trial " << trial << ", noise " << noise << ": plane " << pl.id;
        EXPECT_GE(distinct, p.min_cells);
        ++planes_seen;
      }
    }
  EXPECT_GT(planes_seen, 40u);
}

TEST(GridPlaneSegmentation, TheWallWhereTheScanLinesConvergeIsFoundAtThreeCentimetres)
{
  // The tilt axis of the scanner meets the wall +y at (-1, 2.5, 1.4): there the scan lines converge into a dense
  // blob only a few centimetres across, between the edge of the field of view (x = -1) and the side of a cupboard
  // (x = -0.7). At 3 cm noise no cell there defines a plane of its own; the cupboard's side must not take the
  // wall's points (and tilt towards the wall), and the wall must keep them.
  const char* room = R"({
    "name": "pole",
    "scanner": {"position": [-1.0, 0.3, 1.4], "yaw_deg": 0},
    "primitives": [
      {"type": "room", "id": "room", "center": [0, 0, 1.4], "size": [7, 5, 2.8]},
      {"type": "box", "id": "cupboard", "center": [-0.1, 2.2, 0.95], "size": [1.2, 0.6, 1.9], "class": "cupboard"}
    ]})";
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(room), "pole");
  for (const std::uint64_t seed : {1, 2, 3}) {
    const Sweep s = simulate(scene, 0.03, Eigen::Isometry3f::Identity(), seed);
    const auto planes = extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
    const auto wall =
      std::find_if(s.planes.begin(), s.planes.end(), [](const auto& g) { return g.name == "room/wall+y"; });
    const auto side =
      std::find_if(s.planes.begin(), s.planes.end(), [](const auto& g) { return g.name == "cupboard/-x"; });
    ASSERT_NE(wall, s.planes.end());
    ASSERT_NE(side, s.planes.end());
    const auto on_wall = std::count(s.sweep.faces.begin(), s.sweep.faces.end(), wall->id);
    long kept = 0; // wall points of the plane that holds most of them
    for (const auto& pl : planes) {
      long w = 0;
      for (auto i : pl.inliers)
        w += s.sweep.faces[i] == wall->id;
      if (w > kept)
        kept = w;
      const float to_side = std::acos(std::min(1.0f, std::abs(pl.normal.dot(side->normal)))) / kDeg;
      if (to_side < 20.0f) { // the cupboard's side plane: untilted, and not made of wall points
        EXPECT_LT(to_side, 3.0f) << "seed " << seed;
        EXPECT_LT(w, 0.25 * pl.inliers.size()) << "seed " << seed;
      }
    }
    EXPECT_GT(kept, 0.85 * on_wall) << "seed " << seed << ": " << kept << " of " << on_wall << " wall points";
  }
}

TEST(GridPlaneSegmentation, AThinSlabSeenAtGrazingIncidenceKeepsItsFrontFaceOutOfItsTop)
{
  // A table top 3 cm thick seen from 3.5 m (its top at about 80 deg incidence): range noise moves the points of the
  // top along the rays, nearly within the top, so the top is thin; its front face, all within 3 cm of the top
  // (inside the inlier band) and too narrow for a plane of its own at 1 cm noise, must not be taken into it
  // beyond the points the noise band of the top really covers. The floor and the walls, seen as obliquely at
  // their far ends, keep the points they have without the rule.
  const char* hall = R"({
    "name": "slab",
    "scanner": {"position": [-5.0, 0.3, 1.4], "yaw_deg": 0},
    "primitives": [
      {"type": "room", "id": "room", "center": [0, 0, 1.5], "size": [13, 7, 3]},
      {"type": "box", "id": "table", "center": [-1.5, 0.0, 0.735], "size": [0.8, 2.4, 0.03], "face_classes": {"+z": "table"}}
    ]})";
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(hall), "slab");
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    const Sweep s =
      simulate(scene, 0.01, trial == 0 ? Eigen::Isometry3f::Identity() : randomPose(rng, 3.0f), 40 + trial);
    auto id = planeIdsByName(s);
    ASSERT_TRUE(id.count("table/+z") && id.count("table/-x") && id.count("room/floor"));
    std::map<int, std::size_t> gt_points;
    for (int f : s.sweep.faces)
      ++gt_points[f];
    const auto cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud);
    // per face: its points in the plane that holds most of them, and that plane's share of the front face
    auto held = [&](const std::vector<Plane>& planes, std::map<int, std::size_t>& front_in) {
      std::map<int, std::size_t> best;
      for (const auto& pl : planes) {
        std::map<int, std::size_t> votes;
        for (auto i : pl.inliers)
          ++votes[s.sweep.faces[i]];
        for (const auto& [face, n] : votes)
          if (face >= 0 && n > best[face]) {
            best[face] = n;
            front_in[face] = votes[id["table/-x"]];
          }
      }
      return best;
    };
    roomscan::GridPlaneParams off;
    off.ray_noise_factor = 0;
    std::map<int, std::size_t> front_with, front_without;
    auto with = held(extract(cloud), front_with);
    auto without = held(extract(cloud, off), front_without);
    const int top = id["table/+z"], front = id["table/-x"];
    EXPECT_GT(with[top], 0.95 * gt_points[top]) << "trial " << trial;
    EXPECT_LT(front_with[top], 0.6 * gt_points[front])
      << "trial " << trial << ": the top holds " << front_with[top] << " of the " << gt_points[front]
      << " points of the front face (" << front_without[top] << " without the rule)";
    for (const char* name : {"room/floor", "room/ceiling", "room/wall+x", "room/wall-x", "room/wall+y", "room/wall-y"})
      if (id.count(name)) {
        EXPECT_GE(with[id[name]], 0.995 * without[id[name]]) << "trial " << trial << ": " << name;
      }
  }
}

TEST(GridPlaneSegmentation, AThinSlabSeenAtGrazingIncidenceIsFoundAtOneAndThreeCentimetres)
{
  // A table top 3 cm thick, 25 cm below the scanner and 3.5 m from it (86 deg incidence), at 3 cm range noise:
  // its points lie within 3 sigma |cos| (6 mm) of it and its front face within 3 cm, all inside the inlier band
  // (9 cm). With a 5 mm floor the ray bound keeps the top 1.2 cm of the front face in the top; with a 2 mm floor
  // at full tightness against the first plane (tilted and shifted towards the front face) it drops the top's own
  // points too (at 1 cm noise beyond kMaxRayDrop: the bound is switched off and the whole front face joins). The
  // bound must tighten as the plane moves onto the top: the plane holding most of the top's points holds at
  // least 80 % of them and is at least 80 % top (a correct detection), at 3 cm and at 1 cm.
  const char* hall = R"({
    "name": "slab3",
    "scanner": {"position": [-1.0, 0.5, 1.0], "yaw_deg": 0},
    "primitives": [
      {"type": "room", "id": "room", "center": [0, 0, 2.25], "size": [14, 12, 4.5]},
      {"type": "box", "id": "table", "center": [0.5, 4.0, 0.735], "size": [1.8, 0.8, 0.03], "face_classes": {"+z": "table"}}
    ]})";
  const auto scene = roomscan::Scene::fromJson(nlohmann::json::parse(hall), "slab3");
  std::mt19937 rng(11);
  for (int trial = 0; trial < 8; ++trial) {
    const double noise = trial < 6 ? 0.03 : 0.01;
    const Sweep s = simulate(scene, noise, randomPose(rng, 3.0f), 70 + trial);
    auto id = planeIdsByName(s);
    ASSERT_TRUE(id.count("table/+z") && id.count("table/-y"));
    const int top = id["table/+z"], front = id["table/-y"];
    const auto on_top = std::count(s.sweep.faces.begin(), s.sweep.faces.end(), top);
    const auto planes = extract(std::make_shared<pcl::PointCloud<roomscan::PointScan>>(s.sweep.cloud));
    long held = 0, front_held = 0, size = 0; // the plane that holds most of the top's points
    for (const auto& pl : planes) {
      long t = 0, f = 0;
      for (auto i : pl.inliers) {
        t += s.sweep.faces[i] == top;
        f += s.sweep.faces[i] == front;
      }
      if (t > held) {
        held = t;
        front_held = f;
        size = static_cast<long>(pl.inliers.size());
      }
    }
    EXPECT_GE(held, 0.8 * on_top) << "trial " << trial << ": " << held << " of the top's " << on_top << " points";
    EXPECT_GE(held, 0.8 * size) << "trial " << trial << ": " << held << " top points of the plane's " << size << " ("
                                << front_held << " of the front face)";
  }
}

namespace {

/** A depth camera's image (640 x 480, f = 525 px, at the origin looking along +z, y down) of a floor 1.2 m below
  * it and a wall whose normal is turned tilt_deg about y away from the optical axis, 5 m away on the axis. quantize:
  * depth on a Kinect's levels (1 / z on a lattice of step 2.85e-3 / m: levels 2.85e-3 * z^2 apart), then rounded to
  * millimetres as OpenNI stores it; uniform_step > 0 instead rounds depth to multiples of it (levels equally spaced:
  * no depth camera). on_wall[i] tells the wall's points from the floor's. */
pcl::PointCloud<pcl::PointXYZ>::Ptr
depthImageOfAWall(float tilt_deg, bool quantize, float uniform_step, std::vector<bool>& on_wall)
{
  constexpr double kStep = 2.85e-3, kF = 525.0, kDepth = 5.0, kFloor = 1.2;
  const Eigen::Vector3d n(std::sin(tilt_deg * kDeg), 0.0, std::cos(tilt_deg * kDeg));
  const double d = kDepth * n.z();
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(640, 480);
  on_wall.assign(cloud->size(), false);
  for (int r = 0; r < 480; ++r)
    for (int c = 0; c < 640; ++c) {
      const Eigen::Vector3d ray((c - 319.5) / kF, (r - 239.5) / kF, 1.0);
      double z = d / n.dot(ray);
      const bool wall = ray.y() * z < kFloor;
      if (!wall)
        z = kFloor / ray.y();
      if (quantize)
        z = std::round(1000.0 / (std::round(1.0 / z / kStep) * kStep)) / 1000.0;
      else if (uniform_step > 0)
        z = std::round(z / uniform_step) * uniform_step;
      (*cloud)(c, r).getVector3fMap() = (ray * z).cast<float>();
      on_wall[static_cast<std::size_t>(r) * 640 + c] = wall;
    }
  return cloud;
}

} // namespace

// The known answer: a wall 5 deg off facing the camera spans about seven depth levels, each a slab facing the camera
// exactly. Detected from the points alone, the quantization joins them into one plane with the wall's true normal.
TEST(GridPlaneSegmentation, AQuantizedDepthImageOfAnObliqueWallGivesOnePlaneWithItsTrueNormal)
{
  for (const float tilt : {5.0f, 10.0f}) {
    SCOPED_TRACE(tilt);
    std::vector<bool> on_wall;
    const auto cloud = depthImageOfAWall(tilt, true, 0, on_wall);
    const auto wall_points = static_cast<double>(std::count(on_wall.begin(), on_wall.end(), true));
    const Eigen::Vector3f truth(std::sin(tilt * kDeg), 0.0f, std::cos(tilt * kDeg));
    GridPlaneSegmentation<pcl::PointXYZ> seg;
    seg.setInputCloud(cloud);
    std::vector<Plane> planes;
    // The largest plane facing the camera, and how many of its points are the wall's.
    auto wallPlane = [&](std::size_t& of_wall) -> const Plane* {
      const Plane* best = nullptr;
      for (const auto& pl : planes)
        if (std::abs(pl.normal.z()) > 0.9f && (!best || pl.inliers.size() > best->inliers.size()))
          best = &pl;
      of_wall = 0;
      if (best)
        for (const auto i : best->inliers)
          of_wall += on_wall[static_cast<std::size_t>(i)] ? 1 : 0;
      return best;
    };
    seg.extract(planes);
    EXPECT_EQ(seg.getStats().depth_axis, 2);
    EXPECT_NEAR(seg.getStats().depth_step, 2.85e-3f, 0.1e-3f);
    std::size_t of_wall = 0;
    const Plane* wall = wallPlane(of_wall);
    ASSERT_NE(wall, nullptr);
    EXPECT_GE(static_cast<double>(of_wall), 0.95 * wall_points) << planes.size() << " planes";
    EXPECT_GE(static_cast<double>(of_wall), 0.99 * static_cast<double>(wall->inliers.size()));
    EXPECT_LT(std::acos(std::min(1.0f, std::abs(wall->normal.dot(truth)))) / kDeg, 1.0f);

    // Without the quantization model the wall falls apart into slabs facing the camera (what the test guards).
    seg.setDepthQuantization(false);
    seg.extract(planes);
    wall = wallPlane(of_wall);
    ASSERT_NE(wall, nullptr);
    EXPECT_LT(static_cast<double>(of_wall), 0.8 * wall_points);
  }
}

// Only depths on a lattice of 1 / depth count: continuous depths and depths rounded to a fixed step (coordinates
// printed with few decimals) show no depth camera, and the extraction is then the same as with the model off.
TEST(GridPlaneSegmentation, NoDepthQuantizationInContinuousOrUniformlyRoundedDepths)
{
  for (const float uniform : {0.0f, 0.001f, 0.02f, 0.05f}) {
    SCOPED_TRACE(uniform);
    std::vector<bool> on_wall;
    const auto cloud = depthImageOfAWall(20.0f, false, uniform, on_wall);
    GridPlaneSegmentation<pcl::PointXYZ> seg;
    seg.setInputCloud(cloud);
    std::vector<Plane> planes;
    seg.extract(planes);
    EXPECT_EQ(seg.getStats().depth_axis, -1);
    EXPECT_EQ(seg.getStats().depth_step, 0.0f);
    EXPECT_EQ(seg.getStats().slab_merges, 0u);
  }
}
