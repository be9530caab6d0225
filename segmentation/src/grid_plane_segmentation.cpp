// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiation of GridPlaneSegmentation for roomscan's point types.
#include <roomscan/instantiate.h>
#include <roomscan/point_types.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/impl/grid_plane_segmentation.hpp>

#include <pcl/impl/pcl_base.hpp> // PCLBase for roomscan::PointScan

ROOMSCAN_INSTANTIATE(GridPlaneSegmentation, ROOMSCAN_XYZ_POINT_TYPES)
