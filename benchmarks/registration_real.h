// SPDX-License-Identifier: BSD-3-Clause
// The real pair of the registration bench: PCL's NDT-tutorial scans (pcl_rooms), roomscan against NDT and GICP.
#pragma once

#include <string>

namespace roomscan {
namespace bench {

/** \brief Registers data_dir/pcl_rooms/room_scan2.pcd (source) to room_scan1.pcd (target) from the tutorial's
  * guess with roomscan, PCL NDT (the tutorial's settings) and PCL GICP, and prints the poses, their differences
  * and the rms residual of roomscan's matched planes; when roomscan's defaults refuse the pair, also its answer
  * with min_explained = 0.5. Prints a note and returns 0 when the scans are absent. When out_dir is not empty,
  * writes out_dir/pcl_rooms_aligned.pcd (both scans in the target frame, floor and ceiling cut off, the source
  * moved by roomscan's converged pose, else GICP's) and out_dir/pcl_rooms_aligned.labels.txt (0 = target,
  * 1 = source), for `roomscan render --labels`.
  * \return 0, or 1 when a file cannot be read or written */
int runPclRooms(const std::string& data_dir, const std::string& out_dir);

} // namespace bench
} // namespace roomscan
