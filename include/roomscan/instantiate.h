// SPDX-License-Identifier: BSD-3-Clause
// roomscan's explicit-instantiation macros and its deliberate lists of point types.
#pragma once

#include <boost/preprocessor/cat.hpp>
#include <boost/preprocessor/seq/for_each.hpp>

/** \brief Point types every roomscan algorithm on x, y, z is instantiated for. */
#define ROOMSCAN_XYZ_POINT_TYPES (pcl::PointXYZ)(pcl::PointXYZI)(pcl::PointXYZRGB)(roomscan::PointScan)

/** \brief Point types of scan-line data (organized sweeps). */
#define ROOMSCAN_SCAN_POINT_TYPES (pcl::PointXYZ)(pcl::PointXYZI)(roomscan::PointScan)

#define ROOMSCAN_INSTANTIATE_IMPL(r, TEMPLATE, POINT_TYPE) BOOST_PP_CAT(ROOMSCAN_INSTANTIATE_, TEMPLATE)(POINT_TYPE)

/** \brief Instantiates TEMPLATE for every type of the sequence POINT_TYPES.
  *
  * For a template `Foo` define `ROOMSCAN_INSTANTIATE_Foo(T)` as its explicit instantiation, then
  * write `ROOMSCAN_INSTANTIATE(Foo, ROOMSCAN_XYZ_POINT_TYPES)` in the module's .cpp.
  */
#define ROOMSCAN_INSTANTIATE(TEMPLATE, POINT_TYPES)                                                                    \
  BOOST_PP_SEQ_FOR_EACH(ROOMSCAN_INSTANTIATE_IMPL, TEMPLATE, POINT_TYPES)
