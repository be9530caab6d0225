// SPDX-License-Identifier: BSD-3-Clause
// A depth camera's quantization, detected from the points. A structured-light camera (Kinect, Xtion) measures
// disparity in fixed sub-pixel steps, so 1/depth lies on a lattice: depths take discrete levels whose spacing grows
// as depth^2 (about 2.85e-3 * z^2 m for a Kinect: 7 cm at 5 m). A slightly oblique wall then becomes slabs parallel
// to the image plane, one level each, which no noise estimate from inside a cell sees.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace roomscan {
namespace grid_plane {

/** The quantization of depth along one axis of the points' frame, when they show one. */
struct DepthQuantization
{
  int axis = -1;   ///< the depth axis (0, 1, 2 for x, y, z), -1 when none was found
  float step = 0;  ///< the lattice step of 1 / depth [1/m]: neighbouring levels at depth z lie step * z^2 apart
  float share = 0; ///< the share of the gaps between neighbouring levels that sit on the lattice, in [0, 1]

  bool found() const { return axis >= 0; }
  /** The distance between neighbouring depth levels at depth z [m]. */
  float levelSpacing(float depth) const { return step * depth * depth; }
};

/** Looks for depth levels on a lattice of 1 / depth along the x, y and z axes, depth measured from viewpoint. A cheap
  * first look (a few hundred points, exact repeats of a coordinate) rules out continuous data such as a laser
  * scanner's; only data whose coordinates repeat is examined further. Depths rounded to millimetres (as OpenNI
  * stores them) still count; levels equally spaced in depth (coordinates printed with few decimals) do not.
  * \param[in] points the points (any order)
  * \param[in] viewpoint the sensor origin, in the same frame */
DepthQuantization detectDepthQuantization(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& viewpoint);

} // namespace grid_plane
} // namespace roomscan
