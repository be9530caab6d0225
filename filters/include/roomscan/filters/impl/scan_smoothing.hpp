// SPDX-License-Identifier: BSD-3-Clause
// Template body of ScanSmoothing: adapts a PCL cloud to the scan-line core smoothScanLine().
#pragma once

#include <roomscan/filters/scan_smoothing.h>
#include <roomscan/point_types.h>

#include <pcl/console/print.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>

namespace roomscan {

template<typename PointT>
ScanSmoothing<PointT>::ScanSmoothing(const Params& params)
{
  filter_name_ = "ScanSmoothing";
  setParams(params);
}

template<typename PointT>
void
ScanSmoothing<PointT>::setParams(const Params& params)
{
  params.validate();
  params_ = params;
}

template<typename PointT>
template<typename T>
void
ScanSmoothing<PointT>::set(T Params::*field, T value)
{
  Params p = params_; // validated as a whole, so a refused value leaves the filter unchanged
  p.*field = value;
  setParams(p);
}

template<typename PointT>
void
ScanSmoothing<PointT>::setWindowSize(int window_size)
{
  set(&Params::window_size, window_size);
}

template<typename PointT>
void
ScanSmoothing<PointT>::setMaxRangeJump(float max_range_jump)
{
  set(&Params::max_range_jump, max_range_jump);
}

template<typename PointT>
void
ScanSmoothing<PointT>::setRelativeRangeJump(float relative_range_jump)
{
  set(&Params::relative_range_jump, relative_range_jump);
}

template<typename PointT>
void
ScanSmoothing<PointT>::setMirrorOffset(float mirror_offset)
{
  set(&Params::mirror_offset, mirror_offset);
}

template<typename PointT>
bool
ScanSmoothing<PointT>::hasScanLines() const
{
  const PointCloud& in = *input_;
  if (in.height > 1 || params_.single_row_is_scan_line)
    return true;
  if constexpr (std::is_same_v<PointT, PointScan>) {
    bool one_line = true;
    for (const auto& p : in.points)
      one_line = one_line && p.line == in.points.front().line;
    if (one_line)
      return true;
    PCL_ERROR("[roomscan::ScanSmoothing::applyFilter] input is unorganized (%u x 1) and holds several scan lines; "
              "organize it (width = beams, height = lines) before smoothing\n",
              in.width);
  } else {
    PCL_ERROR("[roomscan::ScanSmoothing::applyFilter] input is unorganized (%u x 1): it has no scan lines to "
              "smooth along (need width = beams, height = lines; or set single_row_is_scan_line)\n",
              in.width);
  }
  return false;
}

template<typename PointT>
void
ScanSmoothing<PointT>::applyFilter(PointCloud& output)
{
  const PointCloud& in = *input_;
  if (in.empty()) {
    PCL_WARN("[roomscan::ScanSmoothing::applyFilter] input cloud is empty\n");
    output.clear();
    output.is_dense = true;
    return;
  }
  if (!hasScanLines()) {
    output.clear();
    output.is_dense = true;
    return;
  }

  const std::size_t n = in.size();
  // Every field is copied; x, y, z (and range) are then changed line by line, while the line is in the cache.
  output.clear();
  output.points.reserve(n);
  const bool all = this->fake_indices_; // no setIndices(): every point takes part
  if (!all) {
    active_.assign(n, 0);
    for (const auto i : *indices_)
      if (i >= 0 && static_cast<std::size_t>(i) < n)
        active_[static_cast<std::size_t>(i)] = 1;
  }

  const Eigen::Vector3f origin = in.sensor_origin_.template head<3>();
  const Eigen::Matrix3f rotation = in.sensor_orientation_.toRotationMatrix();
  const float mirror_offset = params_.mirror_offset;
  const bool mirror_centre = std::is_same_v<PointT, PointScan> && mirror_offset != 0.0f;
  // v > 0 and finite; false for NaN.
  const auto positive = [](float v) { return v > 0.0f && v <= std::numeric_limits<float>::max(); };

  // Line by line in structure-of-arrays buffers: they stay in the L1 cache and the loops vectorize.
  const std::size_t width = in.height > 1 ? in.width : n;
  auto& b = line_;
  b.resize(width);
  for (std::size_t row = 0; row < n; row += width) {
    const PointT* p = &in[row];
    for (std::size_t c = 0; c < width; ++c) {
      b.ray_x[c] = p[c].x;
      b.ray_y[c] = p[c].y;
      b.ray_z[c] = p[c].z;
    }
    // Ray start: the mirror centre origin + rotation * R(tilt) * (0, 0, mirror_offset) (TILT_UNIT.md), or the
    // sensor origin.
    if constexpr (std::is_same_v<PointT, PointScan>) {
      for (std::size_t c = 0; c < width; ++c) {
        b.stored_range[c] = p[c].range;
        b.tilt[c] = p[c].tilt;
      }
      if (mirror_centre) {
        detail::sinCosTilts(b.tilt.data(), width, b.sin_tilt.data(), b.cos_tilt.data());
        for (std::size_t c = 0; c < width; ++c) {
          const float cx = -mirror_offset * b.sin_tilt[c], cz = mirror_offset * b.cos_tilt[c];
          b.ray_x[c] -= origin.x() + rotation(0, 0) * cx + rotation(0, 2) * cz;
          b.ray_y[c] -= origin.y() + rotation(1, 0) * cx + rotation(1, 2) * cz;
          b.ray_z[c] -= origin.z() + rotation(2, 0) * cx + rotation(2, 2) * cz;
        }
      }
    }
    if (!mirror_centre)
      for (std::size_t c = 0; c < width; ++c) {
        b.ray_x[c] -= origin.x();
        b.ray_y[c] -= origin.y();
        b.ray_z[c] -= origin.z();
      }
    {
      // Eigen's array sqrt vectorizes; std::sqrt in a loop does not (errno).
      using Line = Eigen::Map<Eigen::ArrayXf>;
      const auto w = static_cast<Eigen::Index>(width);
      const Line x(b.ray_x.data(), w), y(b.ray_y.data(), w), z(b.ray_z.data(), w);
      Line(b.length.data(), w) = (x * x + y * y + z * z).sqrt();
    }
    // A point takes part when its ray has a length (not NaN: no return or no tilt; not 0: no direction) and,
    // for PointScan, a positive finite stored range.
    constexpr float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t c = 0; c < width; ++c) {
      float r = b.length[c];
      if constexpr (std::is_same_v<PointT, PointScan>)
        r = positive(b.stored_range[c]) ? b.stored_range[c] : nan;
      b.range[c] = positive(b.length[c]) ? r : nan;
    }
    if (!all)
      for (std::size_t c = 0; c < width; ++c)
        if (!active_[row + c])
          b.range[c] = nan;

    smoothScanLine(b.range.data(), width, params_, b.smoothed.data());

    // Move along the ray: p += (p - start) * (new - old) / |p - start|. Points not smoothed (NaN factor) or
    // not moved get a zero step, so the loop over the points has no branch. (Two loops, so that both vectorize.)
    for (std::size_t c = 0; c < width; ++c) {
      const float k = (b.smoothed[c] - b.range[c]) / b.length[c];
      b.length[c] = std::abs(k) > 0.0f ? k : 0.0f;
    }
    constexpr float max = std::numeric_limits<float>::max();
    for (std::size_t c = 0; c < width; ++c) {
      // The factor is finite; a non-finite ray component (no return, no tilt) becomes 0, so the step is 0.
      const float k = b.length[c], x = b.ray_x[c], y = b.ray_y[c], z = b.ray_z[c];
      b.ray_x[c] = (std::abs(x) <= max ? x : 0.0f) * k;
      b.ray_y[c] = (std::abs(y) <= max ? y : 0.0f) * k;
      b.ray_z[c] = (std::abs(z) <= max ? z : 0.0f) * k;
    }
    if constexpr (std::is_same_v<PointT, PointScan>)
      for (std::size_t c = 0; c < width; ++c) {
        const float before = b.stored_range[c], after = b.smoothed[c];
        b.stored_range[c] = std::abs(b.length[c]) > 0.0f ? after : before;
      }
    output.points.insert(output.points.end(), p, p + width);
    PointT* q = &output[row];
    for (std::size_t c = 0; c < width; ++c) {
      q[c].x += b.ray_x[c];
      q[c].y += b.ray_y[c];
      q[c].z += b.ray_z[c];
      if constexpr (std::is_same_v<PointT, PointScan>)
        q[c].range = b.stored_range[c];
    }
  }
  output.width = in.width;
  output.height = in.height;
  output.is_dense = in.is_dense;
}

} // namespace roomscan

#define ROOMSCAN_INSTANTIATE_ScanSmoothing(T) template class roomscan::ScanSmoothing<T>;
