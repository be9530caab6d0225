// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiation of CylinderSegmentation for roomscan's point types.
#include <roomscan/instantiate.h>
#include <roomscan/point_types.h>
#include <roomscan/segmentation/cylinder_segmentation.h>
#include <roomscan/segmentation/impl/cylinder_segmentation.hpp>

#include <pcl/impl/pcl_base.hpp> // PCLBase for roomscan::PointScan

ROOMSCAN_INSTANTIATE(CylinderSegmentation, ROOMSCAN_XYZ_POINT_TYPES)
