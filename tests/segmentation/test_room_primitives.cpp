// SPDX-License-Identifier: BSD-3-Clause
// End to end: simulated sweeps of the built-in scenes -> GridPlaneSegmentation -> PlaneClassifier, scored
// against the classes the scene files give every face. Prints the confusion table the README shows, and holds
// every class to its diagonal.
#include "up_evaluation.h"

#include <roomscan/sim/virtual_tilt_scanner.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>

namespace {

constexpr int kClasses = 9; // PlaneClass values

} // namespace

TEST(RoomPrimitives, ClassifiesFloorCeilingWallsTablesAndCupboardsOfTheBuiltInScenes)
{
  std::array<std::array<int, kClasses>, kClasses> confusion{}; // [truth][predicted]
  std::map<std::string, roomscan::Scene> scenes;
  for (const auto& pose : roomscan::evaluation::classifierPoses()) {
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
      const int face = roomscan::evaluation::majorityFace(pl, labels);
      if (face < 0)
        continue; // a plane mostly on no significant planar face (a pillar, clutter): not scored
      const roomscan::GroundTruthPlane& truth = *by_id.at(face);
      ++confusion[static_cast<int>(truth.label)][static_cast<int>(pl.label)];
      if (truth.label != pl.label)
        std::printf("  %s: %s (%zu cells, z %.2f..%.2f, area %.2f) taken for %s\n", where.c_str(), truth.name.c_str(),
                    pl.support_cells.size(), pl.box_min.z(), pl.box_max.z(), pl.area(),
                    roomscan::toString(pl.label).c_str());
      if (roomscan::evaluation::structuralFaceToTell(truth, pl, classifier.getParams())) {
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
