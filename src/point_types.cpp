// SPDX-License-Identifier: BSD-3-Clause
// PCL's base templates instantiated once for roomscan::PointScan, so every module can derive from them.
#include <roomscan/point_types.h>

#include <pcl/impl/pcl_base.hpp>

template class pcl::PCLBase<roomscan::PointScan>;
