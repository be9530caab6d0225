// SPDX-License-Identifier: BSD-3-Clause
// roomscan_bench --map: PlaneMap on seeded simulated paths of the three built-in scenes (issue 20, item 4), against a
// chain of PCL GICP registrations (each sweep to the previous, composed).
#pragma once

namespace roomscan {
namespace bench {

/** \brief Parses --map-stops N and --map-seed S among argv and runs the mode: one table row per scene, noise and
  * guess (odometry / none): sweeps mapped, ATE (RMS position error) [mm], largest rotation error [deg], SegComp F1 of
  * all sweeps' points together against the scene's faces, median time per sweep (extraction included) [ms]; the GICP
  * chain's ATE and time per sweep beside it (from the odometry guess). \return the process exit code */
int mapMain(int argc, char** argv);

} // namespace bench
} // namespace roomscan
