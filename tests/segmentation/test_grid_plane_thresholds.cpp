// SPDX-License-Identifier: BSD-3-Clause
// Known answers at the thresholds that decide what is a plane: a surface of exactly min_cells cells, cells of
// exactly min_points_per_cell points. The answer must flip exactly there, so that a >= turned into > fails.
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/** A flat, noise-free patch at z = 0.5 m over cols x 2 cells of 0.2 m (x in [-0.1 cols, 0.1 cols], y in [-0.2, 0.2]),
  * `per_cell` points in every cell, none closer than 2 cm to a cell border. Symmetric about x = y = 0, so that the
  * segmenter's grid (a corner at the points' mean) has its borders where the patch's cells have theirs. */
Cloud::Ptr
patch(int cols, int per_cell)
{
  static const float kU[5] = {0.02f, 0.06f, 0.10f, 0.14f, 0.18f}; // offsets within a cell along x
  static const float kV[4] = {0.03f, 0.17f, 0.08f, 0.12f};        // ... and along y (the first two far apart)
  auto cloud = std::make_shared<Cloud>();
  for (int cx = 0; cx < cols; ++cx)
    for (int cy = 0; cy < 2; ++cy)
      for (int k = 0; k < per_cell; ++k) {
        const float x = -0.1f * static_cast<float>(cols) + 0.2f * static_cast<float>(cx) + kU[k % 5];
        const float y = -0.2f + 0.2f * static_cast<float>(cy) + kV[(k / 5) % 4];
        cloud->push_back(pcl::PointXYZ(x, y, 0.5f));
      }
  return cloud;
}

struct Result
{
  std::vector<roomscan::Plane> planes;
  roomscan::GridPlaneStats stats;
};

Result
extract(const Cloud::Ptr& cloud, int min_cells, int min_points_per_cell)
{
  roomscan::GridPlaneSegmentation<pcl::PointXYZ> seg;
  seg.setMinCells(min_cells);
  seg.setMinPointsPerCell(min_points_per_cell);
  seg.setInputCloud(cloud);
  Result r;
  seg.extract(r.planes);
  r.stats = seg.getStats();
  return r;
}

TEST(GridPlaneThresholds, ASurfaceOfExactlyMinCellsCellsIsAPlaneAndOneCellLessIsNot)
{
  const Cloud::Ptr cloud = patch(10, 10); // 20 cells of 10 points
  const Result at = extract(cloud, 20, 10);
  ASSERT_EQ(at.stats.cells, 20u);
  EXPECT_EQ(at.stats.planar_cells, 20u);
  ASSERT_EQ(at.planes.size(), 1u);
  EXPECT_EQ(at.planes[0].inliers.size(), 200u);
  EXPECT_EQ(at.planes[0].support_cells.size(), 20u);
  EXPECT_NEAR(at.planes[0].normal.z(), -1.0f, 1e-6f); // facing the sensor at the origin
  EXPECT_NEAR(at.planes[0].d, -0.5f, 1e-6f);
  EXPECT_EQ(extract(cloud, 19, 10).planes.size(), 1u);
  EXPECT_TRUE(extract(cloud, 21, 10).planes.empty()) << "20 cells pass min_cells = 21";
}

TEST(GridPlaneThresholds, ACellOfExactlyMinPointsPerCellPointsGetsAPlaneAndOnePointLessDoesNot)
{
  const Cloud::Ptr cloud = patch(10, 12); // 20 cells of 12 points
  const Result at = extract(cloud, 10, 12);
  EXPECT_EQ(at.stats.planar_cells, 20u);
  ASSERT_EQ(at.planes.size(), 1u);
  EXPECT_EQ(at.planes[0].inliers.size(), 240u);
  const Result above = extract(cloud, 10, 13);
  EXPECT_EQ(above.stats.planar_cells, 0u) << "cells of 12 points fitted with min_points_per_cell = 13";
  EXPECT_TRUE(above.planes.empty());
}

} // namespace
