// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiation of PlaneRegistration for scan-line point types.
#include <roomscan/instantiate.h>
#include <roomscan/point_types.h>
#include <roomscan/registration/impl/plane_registration_pcl.hpp>
#include <roomscan/registration/plane_registration_pcl.h>

#include <pcl/impl/pcl_base.hpp>            // PCLBase for roomscan::PointScan
#include <pcl/kdtree/impl/kdtree_flann.hpp> // pcl::Registration's kd-tree for roomscan::PointScan
#include <pcl/search/impl/kdtree.hpp>
#include <pcl/search/impl/search.hpp>

ROOMSCAN_INSTANTIATE(PlaneRegistration, ROOMSCAN_SCAN_POINT_TYPES)

// PCL precompiles its search classes for its own point types only; pcl::Registration::align (inline, so compiled in
// the user's code) calls them for roomscan::PointScan too.
template class pcl::KdTreeFLANN<roomscan::PointScan>;
template class pcl::search::KdTree<roomscan::PointScan>;
