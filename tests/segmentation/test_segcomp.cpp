// SPDX-License-Identifier: BSD-3-Clause
// SegComp on hand-made labelings whose scores are known.
#include <roomscan/segmentation/segcomp.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

using roomscan::SegComp;

namespace {

/** n copies of label. */
std::vector<int>
run(int label, int n)
{
  return std::vector<int>(static_cast<std::size_t>(n), label);
}

std::vector<int>
concat(std::initializer_list<std::vector<int>> parts)
{
  std::vector<int> out;
  for (const auto& p : parts)
    out.insert(out.end(), p.begin(), p.end());
  return out;
}

SegComp::Result
score(const std::vector<int>& predicted, const std::vector<int>& gt, double tolerance = 0.8)
{
  SegComp::Params p;
  p.tolerance = tolerance;
  return SegComp(p).compare(predicted, gt);
}

void
expectCounts(const SegComp::Result& r, std::size_t correct, std::size_t over, std::size_t under, std::size_t missed,
             std::size_t noise, std::size_t dont_care = 0)
{
  EXPECT_EQ(r.correct.size(), correct);
  EXPECT_EQ(r.over.size(), over);
  EXPECT_EQ(r.under.size(), under);
  EXPECT_EQ(r.missed.size(), missed);
  EXPECT_EQ(r.noise.size(), noise);
  EXPECT_EQ(r.dont_care.size(), dont_care);
}

} // namespace

TEST(SegComp, PerfectSegmentationUnderOtherLabelNames)
{
  const auto gt = concat({run(0, 4), run(1, 3), run(2, 3)});
  const auto pred = concat({run(5, 4), run(7, 3), run(3, 3)});
  const auto r = score(pred, gt);
  expectCounts(r, 3, 0, 0, 0, 0);
  EXPECT_EQ(r.ground_truth_regions, 3u);
  EXPECT_EQ(r.detected_regions, 3u);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.f1, 1.0);
  EXPECT_EQ(r.correct[0].ground_truth, 0);
  EXPECT_EQ(r.correct[0].detected, 5);
  EXPECT_EQ(r.correct[0].overlap, 4u);
  EXPECT_EQ(r.correct[2].detected, 3);
  EXPECT_TRUE(std::isnan(r.mean_angle_deg)); // no normals given
  EXPECT_EQ(r.angle_pairs, 0u);
}

TEST(SegComp, UnassignedPointsWithinToleranceStillCorrect)
{
  // 9 of 10 points found: 0.9 >= 0.8 of the ground truth, 1.0 of the detection.
  const auto gt = run(0, 10);
  const auto pred = concat({run(1, 9), run(-1, 1)});
  expectCounts(score(pred, gt), 1, 0, 0, 0, 0);
  // 7 of 10 are not enough; one detected region alone is no over-segmentation either.
  const auto pred7 = concat({run(1, 7), run(-1, 3)});
  const auto r = score(pred7, gt);
  expectCounts(r, 0, 0, 0, 1, 1);
  EXPECT_EQ(r.missed, std::vector<int>{0});
  EXPECT_EQ(r.noise, std::vector<int>{1});
  EXPECT_DOUBLE_EQ(r.f1, 0.0);
}

TEST(SegComp, OneOverSegmentedRegion)
{
  const auto gt = concat({run(0, 10), run(1, 6)});
  const auto pred = concat({run(1, 5), run(2, 5), run(3, 6)});
  const auto r = score(pred, gt);
  expectCounts(r, 1, 1, 0, 0, 0);
  EXPECT_EQ(r.over[0].ground_truth, 0);
  EXPECT_EQ(r.over[0].detected, (std::vector<int>{1, 2}));
  EXPECT_EQ(r.detected_regions, 3u);
  EXPECT_NEAR(r.precision, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.recall, 0.5, 1e-12);
  EXPECT_NEAR(r.f1, 0.4, 1e-12);
}

TEST(SegComp, OneUnderSegmentedRegion)
{
  const auto gt = concat({run(0, 5), run(1, 5), run(2, 4)});
  const auto pred = concat({run(0, 10), run(1, 4)});
  const auto r = score(pred, gt);
  expectCounts(r, 1, 0, 1, 0, 0);
  EXPECT_EQ(r.under[0].detected, 0);
  EXPECT_EQ(r.under[0].ground_truth, (std::vector<int>{0, 1}));
  EXPECT_NEAR(r.precision, 0.5, 1e-12);
  EXPECT_NEAR(r.recall, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.f1, 0.4, 1e-12);
}

TEST(SegComp, MissedAndNoiseRegions)
{
  // gt 0: found (9 of 10) plus a 1-point sliver elsewhere = noise (its region is already used).
  // gt 1: nothing detected = missed. Detected 4 lies on gt 2, covering only half of it: gt 2 missed, 4 noise.
  const auto gt = concat({run(0, 10), run(1, 8), run(2, 8)});
  const auto pred = concat({run(3, 9), run(9, 1), run(-1, 8), run(4, 4), run(-1, 4)});
  const auto r = score(pred, gt);
  expectCounts(r, 1, 0, 0, 2, 2);
  EXPECT_EQ(r.missed, (std::vector<int>{1, 2}));
  EXPECT_EQ(r.noise, (std::vector<int>{4, 9}));
  EXPECT_NEAR(r.precision, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.recall, 1.0 / 3.0, 1e-12);
}

TEST(SegComp, DontCareRegionsAreNeitherDetectionNorNoise)
{
  // gt: region 0 (6 points), clutter (-1, 14 points), region 1 (6 points).
  const auto gt = concat({run(0, 6), run(-1, 14), run(1, 6)});
  // pred 5 and 6 lie entirely on clutter -> don't care; pred 7 is region 1 plus 4 clutter points (40 %) -> a
  // detection, and its clutter points do not count against it.
  const auto pred = concat({run(8, 6), run(5, 6), run(6, 4), run(7, 4), run(7, 6)});
  const auto r = score(pred, gt);
  expectCounts(r, 2, 0, 0, 0, 0, 2);
  EXPECT_EQ(r.dont_care, (std::vector<int>{5, 6}));
  EXPECT_EQ(r.detected_regions, 2u);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.f1, 1.0);
}

TEST(SegComp, DontCareThresholdIsInclusiveAtHalf)
{
  // gt region 0 (4 points) then 4 clutter points; region 1 of 8 points elsewhere.
  const auto gt = concat({run(0, 4), run(-1, 4), run(1, 8)});
  // pred 2 spans region 0 and the clutter: exactly 50 % on -1 -> don't care, so gt 0 is missed.
  const auto r = score(concat({run(2, 8), run(3, 8)}), gt);
  expectCounts(r, 1, 0, 0, 1, 0, 1);
  EXPECT_EQ(r.missed, std::vector<int>{0});
  // One clutter point fewer in the region (3 of 7 = 43 %): a correct detection of gt 0.
  const auto r2 = score(concat({run(2, 7), run(-1, 1), run(3, 8)}), gt);
  expectCounts(r2, 2, 0, 0, 0, 0, 0);
}

TEST(SegComp, ToleranceEdgeCases)
{
  // Detected 0 holds 8 of gt 0's 10 points plus 2 of gt 1: overlap exactly 0.8 of both.
  const auto gt = concat({run(0, 10), run(1, 10)});
  const auto pred = concat({run(0, 8), run(1, 2), run(0, 2), run(1, 8)});
  expectCounts(score(pred, gt, 0.8), 2, 0, 0, 0, 0);
  expectCounts(score(pred, gt, 0.81), 0, 0, 0, 2, 2);
  expectCounts(score(pred, gt, 0.51), 2, 0, 0, 0, 0);
  // T = 1 demands a perfect match.
  expectCounts(score(pred, gt, 1.0), 0, 0, 0, 2, 2);
  expectCounts(score(gt, gt, 1.0), 2, 0, 0, 0, 0);
  // Over-segmentation needs the parts to cover T of the region: 4 + 4 of 10 does, 4 + 3 does not.
  expectCounts(score(concat({run(1, 4), run(2, 4), run(-1, 2)}), run(0, 10), 0.8), 0, 1, 0, 0, 0);
  expectCounts(score(concat({run(1, 4), run(2, 3), run(-1, 3)}), run(0, 10), 0.8), 0, 0, 0, 1, 2);
  // ... and each part to lie T inside it.
  const auto gt3 = concat({run(0, 10), run(1, 2)});
  // Part 2 = 5 points of region 0 + region 1: 5/7 = 0.71 inside region 0.
  const auto parts = concat({run(1, 5), run(2, 5), run(2, 2)});
  expectCounts(score(parts, gt3, 0.8), 0, 0, 0, 2, 2);
  expectCounts(score(parts, gt3, 0.7), 0, 1, 0, 1, 0);
}

TEST(SegComp, CorrectDetectionTakesPrecedence)
{
  // Detected 1 holds 8 of gt 0's 10 points and gt 1 (2 points): correct at T = 0.8. The two remaining points
  // of gt 0 form detected 2, which could make an over-segmentation {1, 2}; region 1 is already used, so 2 is
  // noise and gt 1 (inside detected 1) is missed.
  const auto gt = concat({run(0, 8), run(0, 2), run(1, 2)});
  const auto pred = concat({run(1, 8), run(2, 2), run(1, 2)});
  const auto r = score(pred, gt);
  expectCounts(r, 1, 0, 0, 1, 1);
  EXPECT_EQ(r.correct[0].ground_truth, 0);
  EXPECT_EQ(r.correct[0].detected, 1);
  EXPECT_EQ(r.noise, std::vector<int>{2});
  EXPECT_EQ(r.missed, std::vector<int>{1});
}

TEST(SegComp, EmptyInputs)
{
  const auto r = score({}, {});
  expectCounts(r, 0, 0, 0, 0, 0);
  EXPECT_EQ(r.ground_truth_regions, 0u);
  EXPECT_EQ(r.detected_regions, 0u);
  EXPECT_DOUBLE_EQ(r.f1, 1.0); // nothing to find, nothing found
  const auto none = score(run(-1, 5), run(-1, 5));
  EXPECT_DOUBLE_EQ(none.f1, 1.0);
  // Nothing detected: no false detection, everything missed.
  const auto blind = score(run(-1, 6), concat({run(0, 3), run(1, 3)}));
  expectCounts(blind, 0, 0, 0, 2, 0);
  EXPECT_DOUBLE_EQ(blind.precision, 1.0);
  EXPECT_DOUBLE_EQ(blind.recall, 0.0);
  EXPECT_DOUBLE_EQ(blind.f1, 0.0);
  // Detections where the ground truth has no region at all are don't care.
  const auto clutter = score(run(4, 6), run(-1, 6));
  expectCounts(clutter, 0, 0, 0, 0, 0, 1);
}

TEST(SegComp, InvalidInputsThrow)
{
  EXPECT_THROW(SegComp().compare({0, 0, 1}, {0, 0}), std::invalid_argument);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.resize(3);
  EXPECT_THROW(SegComp().compare(cloud, {0, 0}, {0, 0}), std::invalid_argument);
  EXPECT_THROW(roomscan::fitRegionNormals(cloud, {0}), std::invalid_argument);
  SegComp::Params p;
  for (double t : {0.5, 0.0, -1.0, 1.01, std::nan("")}) {
    p.tolerance = t;
    EXPECT_THROW(p.validate(), std::invalid_argument) << t;
    EXPECT_THROW(SegComp{p}, std::invalid_argument) << t;
  }
  p.tolerance = 0.8;
  p.dont_care_fraction = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  SegComp s;
  EXPECT_THROW(s.setTolerance(0.3), std::invalid_argument);
  EXPECT_DOUBLE_EQ(s.getTolerance(), 0.8); // unchanged after a rejected value
  try {
    s.setTolerance(2.0);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::SegComp::tolerance"), std::string::npos) << e.what();
  }
}

TEST(SegComp, MeanAngleOfCorrectPairs)
{
  const auto gt = concat({run(0, 5), run(1, 5), run(2, 5)});
  const auto pred = concat({run(10, 5), run(11, 5), run(12, 5)});
  const float a = 4.0f * static_cast<float>(M_PI) / 180.0f;
  SegComp::RegionNormals gt_n{{0, {0, 0, 1}}, {1, {1, 0, 0}}, {2, {0, 1, 0}}};
  // 10: 4 deg off; 11: flipped (0 deg); 12: no normal.
  SegComp::RegionNormals pred_n{{10, {0, std::sin(a), std::cos(a)}}, {11, {-2, 0, 0}}};
  const auto r = SegComp().compare(pred, gt, pred_n, gt_n);
  ASSERT_EQ(r.correct.size(), 3u);
  EXPECT_EQ(r.angle_pairs, 2u);
  EXPECT_NEAR(r.correct[0].angle_deg, 4.0, 1e-4);
  EXPECT_NEAR(r.correct[1].angle_deg, 0.0, 1e-4);
  EXPECT_TRUE(std::isnan(r.correct[2].angle_deg));
  EXPECT_NEAR(r.mean_angle_deg, 2.0, 1e-4);
}

TEST(SegComp, PcaNormalsFromTheCloud)
{
  // Floor z = 0 (gt 0) and a wall tilted 3 deg from x = 2 (gt 1), far from the origin.
  const Eigen::Vector3f offset(1000.0f, -2000.0f, 10.0f); // float clouds: 1e6 m would quantise to 6 cm
  const float tilt = 3.0f * static_cast<float>(M_PI) / 180.0f;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::vector<int> gt;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector3f f = offset + Eigen::Vector3f(0.1f * i, 0.1f * j, 0.0f);
      cloud.push_back(pcl::PointXYZ(f.x(), f.y(), f.z()));
      gt.push_back(0);
      const float z = 0.1f * j;
      const Eigen::Vector3f w = offset + Eigen::Vector3f(2.0f + z * std::tan(tilt), 0.1f * i, z);
      cloud.push_back(pcl::PointXYZ(w.x(), w.y(), w.z()));
      gt.push_back(1);
    }
  cloud.push_back(pcl::PointXYZ(NAN, NAN, NAN)); // ignored by the fit
  gt.push_back(1);
  const auto normals = roomscan::fitRegionNormals(cloud, gt);
  ASSERT_EQ(normals.size(), 2u);
  EXPECT_NEAR(std::abs(normals.at(0).z()), 1.0f, 1e-4f);
  const Eigen::Vector3f wall_n(std::cos(tilt), 0.0f, -std::sin(tilt));
  EXPECT_NEAR(std::abs(normals.at(1).dot(wall_n)), 1.0f, 1e-4f);

  // The prediction calls the tilted wall's points plane 1 and the floor 0: both correct, angles from PCA.
  const auto r = SegComp().compare(cloud, gt, gt);
  EXPECT_EQ(r.correct.size(), 2u);
  EXPECT_EQ(r.angle_pairs, 2u);
  EXPECT_NEAR(r.mean_angle_deg, 0.0, 1e-3);

  // Collinear or too small regions get no normal.
  pcl::PointCloud<pcl::PointXYZ> line;
  for (int i = 0; i < 5; ++i)
    line.push_back(pcl::PointXYZ(0.1f * i, 0.2f * i, 0.0f));
  line.push_back(pcl::PointXYZ(0, 0, 0));
  line.push_back(pcl::PointXYZ(1, 0, 0));
  EXPECT_TRUE(roomscan::fitRegionNormals(line, {0, 0, 0, 0, 0, 1, 1}).empty());
}

TEST(SegComp, HugeAndSparseLabelsScoreLikeSmallOnes)
{
  const auto gt = concat({run(0, 10), run(1, 6), run(2, 5), run(-1, 3)});
  const auto pred = concat({run(0, 5), run(1, 5), run(2, 6), run(3, 5), run(4, 3)});
  auto gt_big = gt, pred_big = pred;
  for (int& l : gt_big)
    if (l >= 0)
      l = 2'000'000'000 - l * 1'000'000;
  for (int& l : pred_big)
    if (l >= 0)
      l = 1'500'000'000 + l * 7;
  const auto a = score(pred, gt), b = score(pred_big, gt_big);
  expectCounts(a, 2, 1, 0, 0, 0, 1);
  expectCounts(b, 2, 1, 0, 0, 0, 1);
  EXPECT_DOUBLE_EQ(a.f1, b.f1);
  EXPECT_EQ(b.over[0].detected, (std::vector<int>{1'500'000'000, 1'500'000'007}));
  // Thousands of regions (a sparse overlap table): one point each, identical labelings.
  std::vector<int> many(3000);
  for (int i = 0; i < 3000; ++i)
    many[i] = 5 * i;
  const auto c = score(many, many);
  EXPECT_EQ(c.correct.size(), 3000u);
  EXPECT_DOUBLE_EQ(c.f1, 1.0);
}

TEST(SegComp, EveryRegionLandsInExactlyOneCategory)
{
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 300);
    const int gt_regions = 1 + static_cast<int>(rng() % 8), pred_regions = 1 + static_cast<int>(rng() % 10);
    std::vector<int> gt(n), pred(n);
    // Blocky labelings (runs) so that regions overlap a lot, with noise.
    int g = 0, p = 0;
    for (int i = 0; i < n; ++i) {
      if (rng() % 20 == 0)
        g = static_cast<int>(rng() % (gt_regions + 1)) - 1;
      if (rng() % 15 == 0)
        p = static_cast<int>(rng() % (pred_regions + 1)) - 1;
      gt[i] = g;
      pred[i] = rng() % 30 == 0 ? static_cast<int>(rng() % pred_regions) : p;
    }
    const double t = 0.51 + 0.49 * static_cast<double>(rng() % 100) / 99.0;
    const auto r = score(pred, gt, t);
    std::multiset<int> gt_used, pred_used;
    for (const auto& c : r.correct) {
      gt_used.insert(c.ground_truth);
      pred_used.insert(c.detected);
    }
    for (const auto& o : r.over) {
      gt_used.insert(o.ground_truth);
      pred_used.insert(o.detected.begin(), o.detected.end());
      EXPECT_GE(o.detected.size(), 2u);
    }
    for (const auto& u : r.under) {
      pred_used.insert(u.detected);
      gt_used.insert(u.ground_truth.begin(), u.ground_truth.end());
      EXPECT_GE(u.ground_truth.size(), 2u);
    }
    gt_used.insert(r.missed.begin(), r.missed.end());
    pred_used.insert(r.noise.begin(), r.noise.end());
    pred_used.insert(r.dont_care.begin(), r.dont_care.end());
    const std::set<int> gt_all(gt.begin(), gt.end()), pred_all(pred.begin(), pred.end());
    std::multiset<int> gt_expect, pred_expect;
    for (int l : gt_all)
      if (l >= 0)
        gt_expect.insert(l);
    for (int l : pred_all)
      if (l >= 0)
        pred_expect.insert(l);
    ASSERT_EQ(gt_used, gt_expect) << "trial " << trial;
    ASSERT_EQ(pred_used, pred_expect) << "trial " << trial;
    EXPECT_EQ(r.detected_regions + r.dont_care.size(), pred_expect.size());
    EXPECT_GE(r.f1, 0.0);
    EXPECT_LE(r.f1, 1.0);
  }
}

TEST(SegComp, JsonCarriesCountsAndScores)
{
  const auto r = score(concat({run(1, 5), run(2, 5), run(3, 6)}), concat({run(0, 10), run(1, 6)}));
  const nlohmann::json j = roomscan::toJson(r);
  EXPECT_EQ(j.at("counts").at("correct").get<int>(), 1);
  EXPECT_EQ(j.at("counts").at("over_segmented").get<int>(), 1);
  EXPECT_EQ(j.at("over_segmented")[0].at("detected"), nlohmann::json({1, 2}));
  EXPECT_NEAR(j.at("f1").get<double>(), 0.4, 1e-12);
  EXPECT_TRUE(j.at("mean_angle_deg").is_null());
}
