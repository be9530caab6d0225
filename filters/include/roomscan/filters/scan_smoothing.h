// SPDX-License-Identifier: BSD-3-Clause
// ScanSmoothing: edge-aware window average of the ranges along each scan line of an organized sweep.
#pragma once

#include <pcl/filters/filter.h>
#include <pcl/point_cloud.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace roomscan {

/** \brief Parameters of ScanSmoothing and smoothScanLine(); the single source of their defaults. */
struct ScanSmoothingParams
{
  /** \brief Beams in the window centred on each point [beams]; odd, >= 1. 1 leaves every point in place. */
  int window_size = 5;
  /** \brief Neighbours whose range differs from the centre's by more than this are left out of the mean [m];
    * >= 0. `std::numeric_limits<float>::infinity()` turns edge awareness off (with symmetric_window = false
    * this is exactly the paper's plain window average), 0 keeps only neighbours of exactly the same range.
    */
  float max_range_jump = 0.05f;
  /** \brief Part of the jump threshold that grows with the centre range r [m per m]; >= 0. The threshold is
    * `max_range_jump + relative_range_jump * r`; 0 (default) makes it absolute.
    */
  float relative_range_jump = 0.0f;
  /** \brief Use neighbours in pairs: the beams at offsets -k and +k count only when both are usable (inside
    * the line, valid, within the jump). A surface seen at an angle is a range ramp along the line; a one-sided
    * window (at a line end, a hole or a depth edge) would pull its points towards one side by up to half the
    * range step per beam (1.3 cm at 3 m and 45 deg incidence), whereas a symmetric window leaves a ramp where it is.
    * false: every usable neighbour counts.
    */
  bool symmetric_window = true;
  /** \brief PointScan only: height of the mirror centre above the tilt axis along the untilted z axis [m]
    * (`mirror_offset` of the tilt unit, see shared/protocol/TILT_UNIT.md); finite. The stored `range` is
    * measured from the mirror centre, so a point moves along the ray from there. Other point types ignore it.
    */
  float mirror_offset = 0.0f;
  /** \brief Accept a cloud of height 1 as one scan line whatever its point type. By default such a cloud is
    * taken as unorganized and rejected, except a PointScan cloud whose points all have the same `line`.
    */
  bool single_row_is_scan_line = false;

  /** \brief Throws std::invalid_argument naming the first invalid field, its value and the valid range. */
  void validate() const;
};

/** \brief The PCL-free core: smooths one scan line of ranges.
  *
  * A neighbour j of beam i is usable when |j - i| <= window_size / 2, j is inside the line, `ranges[j]` is
  * finite and |ranges[j] - ranges[i]| <= max_range_jump + relative_range_jump * ranges[i]. For each finite
  * `ranges[i]`, `smoothed[i]` is the mean of ranges[i] and its usable neighbours; with symmetric_window, a
  * neighbour at offset k counts only if the one at -k is usable too. Non-finite entries (no return) are
  * copied unchanged and never used as neighbours. Cost O(count * window_size).
  * \param[in] ranges the ranges of one scan line, beam by beam [m]
  * \param[in] count number of beams
  * \param[in] params window and jump parameters (not validated here; call params.validate() first)
  * \param[out] smoothed count values; must not overlap ranges
  */
void smoothScanLine(const float* ranges, std::size_t count, const ScanSmoothingParams& params, float* smoothed);

namespace detail {

/** \brief Sine and cosine of count tilt angles [rad], for mirror centres. Exact (std::sin, std::cos) at the
  * first finite tilt, a Taylor expansion about it for tilts within 0.1 rad (error < 1e-12, plus float rounding),
  * std::sin and std::cos for the others; NaN gives NaN. The tilts of one scan line differ by far less than
  * 0.1 rad, so the vectorized expansion does nearly all the work. Defined in the library.
  */
void sinCosTilts(const float* tilt, std::size_t count, float* sin_tilt, float* cos_tilt);

/** \brief Scratch buffers for one scan line, structure of arrays. */
struct ScanLineBuffers
{
  std::vector<float> ray_x, ray_y, ray_z;      ///< point minus ray start [m]
  std::vector<float> length;                   ///< |ray| [m], then the factor to move the point by
  std::vector<float> range, smoothed;          ///< range before and after smoothing [m], NaN if not smoothed
  std::vector<float> stored_range;             ///< PointScan: the range field, then the one to write back [m]
  std::vector<float> tilt, sin_tilt, cos_tilt; ///< PointScan: tilt [rad], its sine and cosine

  void resize(std::size_t width)
  {
    for (auto* v : {&ray_x, &ray_y, &ray_z, &length, &range, &smoothed, &stored_range, &tilt, &sin_tilt, &cos_tilt})
      v->resize(width);
  }
};

} // namespace detail

/** \brief Smooths an organized sweep along its scan lines, moving each point along its own ray.
  *
  * The input is organized as the grabber and the simulator produce it: row = scan line, column = beam,
  * NaN = no return. Each valid point is moved along its ray to the range smoothScanLine() gives for it
  * (Wettach & Berns smooth "neighbouring samples locally within each scan with a windowing average
  * filter"); its direction never changes. By default the filter is edge-aware (see
  * ScanSmoothingParams::max_range_jump), so depth discontinuities stay sharp and no mixed points appear.
  *
  * Range and ray per point type:
  * - roomscan::PointScan: the stored `range`, measured from the mirror centre
  *   `sensor_origin_ + sensor_orientation_ * R(tilt) * (0, 0, mirror_offset)`; the output's `range` is the
  *   smoothed one. A point needs finite x, y, z, a finite `range` > 0 (and a finite `tilt` when mirror_offset != 0)
  *   to be smoothed.
  * - other types (pcl::PointXYZ, pcl::PointXYZI): the distance to the cloud's `sensor_origin_`; the tilt
  *   axis offset of the mirror is ignored (the ray starts at the sensor origin). Points at the origin are
  *   left alone.
  *
  * Output: same width and height as the input; invalid points (NaN) are copied unchanged, as are all fields
  * other than x, y, z (and `range` for PointScan); `is_dense`, header and sensor pose are kept. In-place
  * use (`setInputCloud(cloud); filter(*cloud);`) works.
  *
  * Indices (setIndices()): only the indexed points are smoothed and used as neighbours; the others are
  * copied unchanged, so the output stays organized.
  *
  * Unorganized input (height 1) has no scan lines: the filter reports PCL_ERROR and returns an empty cloud.
  * A height-1 PointScan cloud whose points share one `line` is one scan line and is smoothed; a PointScan
  * cloud with several lines in one row is not re-organized from its beam/line fields, since the output must
  * keep the input's layout (organize it first: width = beams, height = lines). Set
  * ScanSmoothingParams::single_row_is_scan_line to smooth any height-1 cloud as one scan line.
  *
  * Parameters are validated by every setter (std::invalid_argument). The filter keeps scratch buffers, so
  * one instance must not run filter() from two threads at once; it starts no threads itself.
  * \ingroup filters
  */
template<typename PointT>
class ScanSmoothing : public pcl::Filter<PointT>
{
public:
  using Ptr = std::shared_ptr<ScanSmoothing<PointT>>;
  using ConstPtr = std::shared_ptr<const ScanSmoothing<PointT>>;
  using PointCloud = typename pcl::Filter<PointT>::PointCloud;
  using Params = ScanSmoothingParams;

  /** \brief Filter with default parameters. */
  ScanSmoothing() : ScanSmoothing(Params{}) {}

  /** \brief Filter with the given parameters. \throws std::invalid_argument when params are invalid */
  explicit ScanSmoothing(const Params& params);

  /** \brief Sets all parameters at once. \throws std::invalid_argument when params are invalid */
  void setParams(const Params& params);

  /** \brief The current parameters. */
  const Params& getParams() const { return params_; }

  /** \brief Window length [beams], odd, >= 1. \throws std::invalid_argument */
  void setWindowSize(int window_size);

  /** \brief Window length [beams]. */
  int getWindowSize() const { return params_.window_size; }

  /** \brief Absolute jump threshold [m], >= 0 or +inf (plain average). \throws std::invalid_argument */
  void setMaxRangeJump(float max_range_jump);

  /** \brief Absolute jump threshold [m]. */
  float getMaxRangeJump() const { return params_.max_range_jump; }

  /** \brief Range-proportional jump threshold [m per m], >= 0. \throws std::invalid_argument */
  void setRelativeRangeJump(float relative_range_jump);

  /** \brief Range-proportional jump threshold [m per m]. */
  float getRelativeRangeJump() const { return params_.relative_range_jump; }

  /** \brief Mirror centre above the tilt axis [m] (PointScan only). \throws std::invalid_argument */
  void setMirrorOffset(float mirror_offset);

  /** \brief Mirror centre above the tilt axis [m]. */
  float getMirrorOffset() const { return params_.mirror_offset; }

protected:
  using pcl::Filter<PointT>::filter_name_;
  using pcl::Filter<PointT>::input_;
  using pcl::Filter<PointT>::indices_;

  /** \brief Smooths input_ into output (see the class description). */
  void applyFilter(PointCloud& output) override;

  /** \brief Whether the input has scan lines (organized, or a single line); reports PCL_ERROR if not. */
  bool hasScanLines() const;

private:
  /** \brief Sets one field through setParams(). */
  template<typename T>
  void set(T Params::*field, T value);

  Params params_;
  detail::ScanLineBuffers line_;     ///< one scan line at a time
  std::vector<std::uint8_t> active_; ///< per point: 1 when in indices_
};

} // namespace roomscan

#ifdef PCL_NO_PRECOMPILE
#include <roomscan/filters/impl/scan_smoothing.hpp>
#endif
