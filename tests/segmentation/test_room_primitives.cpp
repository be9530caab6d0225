// SPDX-License-Identifier: BSD-3-Clause
// End to end: simulated sweeps of the built-in scenes -> GridPlaneSegmentation -> PlaneClassifier, scored
// against the classes the scene files give every face. Prints the confusion table the README shows, and holds
// every class to its diagonal.
#include <roomscan/sim/virtual_tilt_scanner.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>

namespace {

struct Pose
{
  const char* scene;
  Eigen::Vector3d position;
  double yaw_deg;
};

const Pose kPoses[] = {
  {"office", {-1.5, 0.5, 1.4}, 0.0},    {"office", {0.3, -0.6, 1.2}, 25.0},   {"office", {-2.5, -1.0, 1.0}, -20.0},
  {"corridor", {-8.0, -0.2, 1.0}, 0.0}, {"corridor", {0.0, 0.0, 1.2}, 180.0}, {"corridor", {4.0, -0.3, 1.0}, 170.0},
  {"hall", {-1.0, 0.5, 1.0}, 0.0},      {"hall", {0.0, -2.0, 1.2}, 45.0},     {"hall", {-4.0, 2.0, 1.4}, -30.0},
};

constexpr int kClasses = 9; // PlaneClass values

} // namespace

TEST(RoomPrimitives, ClassifiesFloorCeilingWallsTablesAndCupboardsOfTheBuiltInScenes)
{
  std::array<std::array<int, kClasses>, kClasses> confusion{}; // [truth][predicted]
  std::map<std::string, roomscan::Scene> scenes;
  for (const auto& pose : kPoses) {
    if (!scenes.count(pose.scene))
      scenes.emplace(pose.scene, roomscan::Scene::load(pose.scene));
    const roomscan::Scene& scene = scenes.at(pose.scene);
    roomscan::VirtualTiltScanner::Params p;
    p.position = pose.position;
    p.yaw_deg = pose.yaw_deg;
    p.noise_sigma = 0.01;
    const roomscan::VirtualTiltScanner sim(scene, p);
    const auto sweep = sim.simulate(1)[0];
    std::vector<int> labels;
    std::vector<roomscan::GroundTruthPlane> gt;
    sim.groundTruth(sweep, labels, gt);
    auto cloud = std::make_shared<pcl::PointCloud<roomscan::PointScan>>(sweep.cloud);
    roomscan::GridPlaneSegmentation<roomscan::PointScan> seg;
    seg.setInputCloud(cloud);
    std::vector<roomscan::Plane> planes;
    seg.extract(planes);
    roomscan::PlaneClassifier classifier;
    classifier.classify(planes);
    const std::string where = std::string(pose.scene) + " at (" + std::to_string(pose.position.x()) + ", " +
                              std::to_string(pose.position.y()) + ")";
    std::map<int, const roomscan::GroundTruthPlane*> by_id;
    for (const auto& g : gt)
      by_id[g.id] = &g;
    for (const auto& pl : planes) {
      std::map<int, int> votes;
      for (auto i : pl.inliers)
        ++votes[labels[i]];
      const auto best =
        std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
      if (best == votes.end() || best->first < 0)
        continue; // a plane mostly on no significant planar face (a pillar, clutter): not scored
      const roomscan::GroundTruthPlane& truth = *by_id.at(best->first);
      ++confusion[static_cast<int>(truth.label)][static_cast<int>(pl.label)];
      if (truth.label != pl.label)
        std::printf("  %s: %s (%zu cells, z %.2f..%.2f, area %.2f) taken for %s\n", where.c_str(), truth.name.c_str(),
                    pl.support_cells.size(), pl.box_min.z(), pl.box_max.z(), pl.area(),
                    roomscan::toString(pl.label).c_str());
      if ((truth.label == roomscan::PlaneClass::floor || truth.label == roomscan::PlaneClass::ceiling ||
           truth.label == roomscan::PlaneClass::wall) &&
          truth.cells >= 10 && pl.support_cells.size() >= 10 &&
          (truth.label != roomscan::PlaneClass::wall || pl.area() >= classifier.getParams().wall_min_area)) {
        // (a wall piece smaller than wall_min_area, e.g. seen only above a cupboard, is not told from furniture)
        EXPECT_EQ(pl.label, truth.label) << where << ": " << truth.name << " (" << pl.support_cells.size()
                                         << " cells) taken for " << roomscan::toString(pl.label);
      }
    }
  }
  // The confusion table (rows: truth, columns: predicted), for the README.
  const char* names[kClasses] = {"unknown", "floor", "ceiling", "wall", "door", "table", "cupboard", "window", "other"};
  std::string table = "| truth \\ predicted |";
  for (int c = 1; c < kClasses; ++c)
    table += std::string(" ") + names[c] + " |";
  table += "\n|---|";
  for (int c = 1; c < kClasses; ++c)
    table += "---|";
  table += "\n";
  for (int t = 1; t < kClasses; ++t) {
    table += std::string("| ") + names[t] + " |";
    for (int c = 1; c < kClasses; ++c)
      table += " " + std::to_string(confusion[t][c]) + " |";
    table += "\n";
  }
  std::printf("%s", table.c_str());
  std::ofstream(std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/confusion.md") << table;
  // Every class is held to the diagonal of the table as it stood when these floors were set (the README shows that
  // table), and the confusions to their number then: a class that vanishes, or one more plane taken for another
  // class, fails. When the classifier improves, raise the floors to the new diagonal in the same commit.
  const int kDiagonalFloor[kClasses] = {0,
                                        /*floor*/ 9,
                                        /*ceiling*/ 9,
                                        /*wall*/ 25,
                                        /*door*/ 3,
                                        /*table*/ 12,
                                        /*cupboard*/ 20,
                                        /*window*/ 3,
                                        /*other*/ 12};
  constexpr int kMaxConfusions = 8;
  int confusions = 0;
  for (int t = 1; t < kClasses; ++t) {
    EXPECT_GE(confusion[t][t], kDiagonalFloor[t]) << names[t] << " planes classified as " << names[t];
    for (int c = 0; c < kClasses; ++c)
      confusions += c != t ? confusion[t][c] : 0;
  }
  EXPECT_LE(confusions, kMaxConfusions) << "planes classified as another class than their face's";
}
