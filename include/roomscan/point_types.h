// SPDX-License-Identifier: BSD-3-Clause
// roomscan's point type for tilting-laser sweeps, registered with PCL.
#pragma once

#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <cstdint>

namespace roomscan {

/** \brief One return of a tilting 2D laser scanner.
  *
  * A sweep is an organized cloud of these: row = scan line (one LMS measurement), column = beam.
  * A beam without return is a point whose x, y, z and range are NaN (tilt, beam and line are kept),
  * so the cloud stays organized.
  */
struct EIGEN_ALIGN16 PointScan
{
  PCL_ADD_POINT4D;    ///< x, y, z [m] in the scanner frame (x forward, y left, z up)
  float range;        ///< measured distance from the mirror centre [m]; NaN for no return
  float tilt;         ///< tilt angle of the scan plane when this beam fired [rad], positive = nose up
  std::uint16_t beam; ///< beam index within the scan line (0 = rightmost)
  std::uint32_t line; ///< scan line (measurement) index within the sweep
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

} // namespace roomscan

POINT_CLOUD_REGISTER_POINT_STRUCT(roomscan::PointScan,
                                  (float, x, x)(float, y, y)(float, z, z)(float, range, range)(float, tilt, tilt)(
                                    std::uint16_t, beam, beam)(std::uint32_t, line, line))
