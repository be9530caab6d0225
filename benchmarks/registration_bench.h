// SPDX-License-Identifier: BSD-3-Clause
// roomscan_bench --registration: PlaneRegistration against PCL's GICP, ICP with normals and NDT on the consecutive
// pairs of simulated random walks (issue 19, item 5), and on PCL's NDT-tutorial pair of real scans.
#pragma once

#include "registration_peers.h"

#include <string>

namespace roomscan {
namespace bench {

/** \brief Options of the registration mode. */
struct RegistrationBenchOptions
{
  int peer_pairs = 6;  ///< pairs per scene and noise level the PCL peers run on (roomscan runs all) [pairs]
  int stops = 12;      ///< stops of each random walk: stops - 1 consecutive pairs [stops]
  std::string out_dir; ///< when not empty: the aligned pcl_rooms pair is written there (PCD + labels)
  std::string data_dir = "../shared/data"; ///< holds pcl_rooms/room_scan1.pcd and room_scan2.pcd
  PeerParams peer;      ///< the PCL peers' settings on the simulated pairs (--registration-ndt changes NDT's)
  bool verbose = false; ///< one line per roomscan pair: errors, matches, reason (--registration-verbose)
};

/** \brief Parses the registration options among argv (--registration, --registration-pairs N, --registration-out
  * DIR, --registration-data DIR, --registration-ndt RES STEP EPS ITER, --registration-verbose) and runs the mode.
  * \return the process exit code (2 for a bad option) */
int registrationMain(int argc, char** argv);

/** \brief Runs the mode with o, printing the table and the pcl_rooms result to stdout. \return exit code */
int runRegistrationBench(const RegistrationBenchOptions& o);

} // namespace bench
} // namespace roomscan
