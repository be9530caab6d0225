// SPDX-License-Identifier: BSD-3-Clause
// Auto up (PlaneClassifier::setAutoUp) on simulated sweeps turned to random orientations: floor, ceiling and walls
// must come out right from the planes alone, or unknown when the planes do not tell up; never as another class, and
// an up given as known is the true one.
#include "up_evaluation.h"

#include <gtest/gtest.h>

#include <cstdio>

TEST(AutoUp, FloorCeilingAndWallsAtRandomSensorOrientations)
{
  const auto counts = roomscan::evaluation::evaluateAutoUp(6, 7);
  roomscan::evaluation::UpCounts all;
  for (const auto& [scene, c] : counts) {
    std::printf("%-9s sweeps %3d faces %4d right %4d unknown %3d wrong %3d | axis unknown %d, sign unknown %d, "
                "up off %d\n",
                scene.c_str(), c.sweeps, c.faces, c.right, c.unknown, c.wrong, c.axis_unknown, c.sign_unknown,
                c.up_off);
    all.faces += c.faces;
    all.right += c.right;
    all.unknown += c.unknown;
    all.wrong += c.wrong;
    all.up_off += c.up_off;
    // The office and the hall have furniture and doors that tell up; in the corridor (a 2.2 x 2.6 m tube) the
    // walls read as floor and ceiling as well as the real ones unless the scanner nods about the cross axis, and
    // then it says unknown (the README's table: 62 of 74 right, 12 unknown).
    EXPECT_GE(static_cast<double>(c.right) / c.faces, scene == "corridor" ? 0.8 : 0.98) << scene;
  }
  ASSERT_GT(all.faces, 200);
  const double right = static_cast<double>(all.right) / all.faces;
  std::printf("all: %.3f right, %.3f unknown, %.3f wrong\n", right, double(all.unknown) / all.faces,
              double(all.wrong) / all.faces);
  EXPECT_GE(right, 0.95); // the target
  EXPECT_EQ(all.wrong, 0) << "a floor, ceiling or wall given another class";
  EXPECT_EQ(all.up_off, 0) << "an up direction given as known must be the true one";
}
