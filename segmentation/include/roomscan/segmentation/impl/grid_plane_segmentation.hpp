// SPDX-License-Identifier: BSD-3-Clause
// Template body of GridPlaneSegmentation: adapts input_/indices_ to the core (grid_plane_core.h), which knows no
// point types.
#pragma once

#include <roomscan/segmentation/grid_plane_segmentation.h>
#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <type_traits>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace roomscan {

/** \brief The indices in streams of a fixed length (not by thread count, so that the sums and the cell numbers are
  * the same at any thread count), handled one stream per thread; of their points only the finite ones, and after
  * clipTo() only those of them within a box. */
template<typename PointT>
class GridPlaneSegmentation<PointT>::PointStreams
{
public:
  /// A point's x, y, z as the kernels hold it (one SSE register, loaded at once from PCL_ADD_POINT4D's packed floats).
  using Xyz = kernels::simd::Xyz;
  static constexpr std::size_t kLength = std::size_t(1) << 16; ///< indices per stream

  PointStreams(const pcl::PointCloud<PointT>& cloud, const pcl::Indices& indices)
    : cloud_(cloud.points.data()),
      index_(indices.data()),
      index_count_(indices.size()),
      stream_count_(static_cast<int>(std::max<std::size_t>(1, (index_count_ + kLength - 1) / kLength)))
  {}

  int streamCount() const { return stream_count_; }
  std::size_t indexCount() const { return index_count_; }

  /// From now on only the points within [lo, hi] on every axis.
  void clipTo(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi)
  {
    clip_ = true;
    lo_ = lo;
    hi_ = hi;
  }

  /// f(index, x y z) for every point of stream j that is finite (and within the box after clipTo()), in order.
  template<typename F>
  void forFinite(int j, F&& f) const
  {
    namespace simd = kernels::simd;
    if (clip_) {
      const Eigen::Vector3f lo = lo_, hi = hi_;
      auto finite_in_box = [&lo, &hi](const Xyz& v) { return simd::isFinite(v) && simd::inBox(v, lo, hi); };
      forEach(j, finite_in_box, f);
    } else {
      auto finite = [](const Xyz& v) { return simd::isFinite(v); };
      forEach(j, finite, f);
    }
  }

private:
  /// f(index, x y z) for every point of stream j that keep(x y z) accepts, in order.
  template<typename Keep, typename F>
  void forEach(int j, Keep&& keep, F&& f) const
  {
    // (Raw pointers in locals: the compiler cannot know that the writes of f leave the indices and the cloud alone,
    // and would load them again for every point.)
    const pcl::index_t* const index = index_;
    const PointT* const cloud = cloud_;
    const std::size_t end = std::min(index_count_, (j + 1) * kLength);
    for (std::size_t q = j * kLength; q < end; ++q) {
      const pcl::index_t i = index[q];
      const Xyz v = kernels::simd::loadXyz(cloud[i]);
      if (keep(v))
        f(i, v);
    }
  }

  const PointT* cloud_;
  const pcl::index_t* index_;
  std::size_t index_count_;
  int stream_count_;
  bool clip_ = false;
  Eigen::Vector3f lo_, hi_;
};

/** \brief Per stream of a PointStreams, what its points give the robust centre and the mean. */
template<typename PointT>
struct GridPlaneSegmentation<PointT>::StreamSums
{
  explicit StreamSums(int streams)
    : sums(streams, Eigen::Vector3d::Zero()), first(streams + 1, 0), lows(streams), highs(streams), samples(streams)
  {}

  std::vector<Eigen::Vector3d> sums; ///< of the points' coordinates, in double [m]
  std::vector<int> first; ///< the point count of stream j at [j + 1]; summed up: each stream's first position
  std::vector<Eigen::Vector3f> lows, highs;          ///< the points' bounds [m]
  std::vector<std::vector<Eigen::Vector3f>> samples; ///< a sample of the points for the robust centre [m]
};

template<typename PointT>
void
GridPlaneSegmentation<PointT>::extract(std::vector<Plane>& planes)
{
  planes.clear();
  timing_ = GridPlaneTiming{};
  stats_ = GridPlaneStats{};
  if (!initCompute()) {
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] No input cloud given.\n");
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
#ifdef _OPENMP
  const int threads = params_.threads > 0 ? params_.threads : omp_get_max_threads();
#else
  const int threads = 1;
#endif
  PointStreams streams(*input_, *indices_);
  StreamSums per_stream = sumStreams(streams, threads);
  const int finite_count = std::accumulate(per_stream.first.begin(), per_stream.first.end(), 0);
  clipToRobustCentre(streams, per_stream, threads);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : per_stream.sums)
    mean += v;
  std::vector<int>& first = per_stream.first;
  std::partial_sum(first.begin(), first.end(), first.begin());
  const auto n = static_cast<std::size_t>(first.back());
  const auto out_of_range = static_cast<std::size_t>(finite_count) - n;
  stats_.out_of_range_points = out_of_range;
  if (out_of_range > 0)
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] %zu points farther than %g m from the cloud's centre: "
             "ignored.\n",
             out_of_range, static_cast<double>(gridReach(params_.cell_size)));
  if (n < static_cast<std::size_t>(params_.min_points_per_cell)) {
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] %zu finite points: fewer than a cell needs (%d); no plane.\n",
             n, params_.min_points_per_cell);
    deinitCompute();
    return;
  }
  mean /= static_cast<double>(n);
  // The frame of the core: its origin is the mean rounded to float, so that centring is one float subtraction per
  // coordinate (rounded once, as the difference in double would be when cast; the rounding of the origin only
  // moves the frame).
  const Eigen::Vector3f origin = mean.cast<float>();
  reserveBuffers(n);
  GridCells grid(params_.cell_size, n, streams.streamCount());
  keyByCell(streams, first, origin, grid, threads);
  writeInCellOrder(streams, first, origin, threads);
  const double grid_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const Eigen::Vector3f viewpoint =
    (input_->sensor_origin_.template head<3>().template cast<double>() - origin.cast<double>()).template cast<float>();
  extractGridPlanes(points_, grid, viewpoint, params_, planes, &timing_, &stats_, &workspace_);
  stats_.out_of_range_points = out_of_range;
  timing_.grid += grid_ms;
  timing_.total += grid_ms;
  toCloudFrame(planes, origin);
  toCloudIndices(planes, threads);
  if (planes.empty())
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] No plane found in %zu points.\n", n);
  deinitCompute();
}

/** The finite points per stream: their count, sum and bounds, and every sample_stride-th of them as a sample for
  * the robust centre (strided by the index count: the same at any thread count). */
template<typename PointT>
typename GridPlaneSegmentation<PointT>::StreamSums
GridPlaneSegmentation<PointT>::sumStreams(const PointStreams& streams, int threads) const
{
  namespace simd = kernels::simd;
  using Xyz = typename PointStreams::Xyz;
  const int stream_count = streams.streamCount();
  StreamSums s(stream_count);
  const std::size_t sample_stride = std::max<std::size_t>(1, streams.indexCount() / 4096);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < stream_count; ++j) {
    int count = 0; // (sums are local: the streams' slots share cache lines)
    std::size_t until_sample = 1;
    simd::PointSum sum;
    simd::PointBounds bounds;
    std::vector<Eigen::Vector3f>& samples = s.samples[j];
    streams.forFinite(j, [&](pcl::index_t, const Xyz& v) {
      sum.add(v);
      bounds.add(v);
      ++count;
      if (--until_sample == 0) {
        until_sample = sample_stride;
        samples.emplace_back();
        simd::centreTo(v, Eigen::Vector3f::Zero(), samples.back().data()); // (v - 0: v itself)
      }
    });
    s.sums[j] = sum.value();
    s.first[j + 1] = count;
    s.lows[j] = bounds.min();
    s.highs[j] = bounds.max();
  }
  return s;
}

/** A few points with absurd coordinates must not move the mean (the core's frame) away from all others: the streams
  * holding points beyond the reach of the robust centre are counted and summed again without them, and from then on
  * streams gives only the points within reach. On any other cloud nothing is recomputed, and the mean is the same
  * sum as ever. */
template<typename PointT>
void
GridPlaneSegmentation<PointT>::clipToRobustCentre(PointStreams& streams, StreamSums& per_stream, int threads) const
{
  using Xyz = typename PointStreams::Xyz;
  const detail::CentreReach reach =
    detail::centreReach(per_stream.samples, per_stream.lows, per_stream.highs, params_.cell_size);
  if (reach.streams_beyond.empty())
    return;
  streams.clipTo(reach.lo, reach.hi);
  const int beyond_count = static_cast<int>(reach.streams_beyond.size());
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int b = 0; b < beyond_count; ++b) {
    const int j = reach.streams_beyond[b];
    int count = 0;
    kernels::simd::PointSum sum;
    streams.forFinite(j, [&](pcl::index_t, const Xyz& v) {
      sum.add(v);
      ++count;
    });
    per_stream.sums[j] = sum.value();
    per_stream.first[j + 1] = count;
  }
}

/** The segmenter's buffers, sized once for the cloud (the labels at the end need one per input point) and mapped at
  * once: a first call otherwise pays a page fault per 4 KiB of them. */
template<typename PointT>
void
GridPlaneSegmentation<PointT>::reserveBuffers(std::size_t point_count)
{
  detail::reserveMapped(workspace_.cell_of, input_->size());
  detail::reserveMapped(points_, point_count);
  detail::reserveMapped(source_, point_count);
}

/** The core takes the points centred and grouped by grid cell. Their cells first (into workspace_.cell_of, then
  * replaced by their positions in cell order), from the centred coordinates in batches; writeInCellOrder() then
  * moves them there. No second copy of the cloud is made and the points are not permuted in place (random access). */
template<typename PointT>
void
GridPlaneSegmentation<PointT>::keyByCell(const PointStreams& streams, const std::vector<int>& first,
                                         const Eigen::Vector3f& origin, GridCells& grid, int threads)
{
  using Xyz = typename PointStreams::Xyz;
  std::vector<int>& pos = workspace_.cell_of;
  pos.resize(static_cast<std::size_t>(first.back()));
  const int stream_count = streams.streamCount();
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < stream_count; ++j) {
    constexpr int kBatch = 1024;
    Eigen::Vector3f batch[kBatch];
    int filled = 0, done = first[j];
    const Eigen::Vector3f ref = origin; // (a local: the writes to batch cannot change it)
    streams.forFinite(j, [&](pcl::index_t, const Xyz& v) {
      kernels::simd::centreTo(v, ref, batch[filled++].data());
      if (filled == kBatch) {
        grid.assign(j, batch, filled, pos.data() + done);
        done += filled;
        filled = 0;
      }
    });
    grid.assign(j, batch, filled, pos.data() + done);
  }
  grid.order(pos.data(), first, threads);
}

/** Every point centred again (the same arithmetic as in keyByCell()) and written once, at its position in cell order,
  * into points_, and its index into the cloud into source_. */
template<typename PointT>
void
GridPlaneSegmentation<PointT>::writeInCellOrder(const PointStreams& streams, const std::vector<int>& first,
                                                const Eigen::Vector3f& origin, int threads)
{
  using Xyz = typename PointStreams::Xyz;
  const auto point_count = static_cast<std::size_t>(first.back());
  points_.resize(point_count);
  source_.resize(point_count);
  const std::vector<int>& pos = workspace_.cell_of;
  const int stream_count = streams.streamCount();
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < stream_count; ++j) {
    const int* at = pos.data() + first[j]; // (raw pointers, as in PointStreams::forEach)
    Eigen::Vector3f* const out = points_.data();
    pcl::index_t* const src = source_.data();
    const Eigen::Vector3f ref = origin; // (as in keyByCell())
    streams.forFinite(j, [&](pcl::index_t i, const Xyz& v) {
      const int to = *at++;
      kernels::simd::centreTo(v, ref, out[to].data());
      src[to] = i;
    });
  }
}

/** The planes from the core's frame (centred on origin) back to the cloud's. */
template<typename PointT>
void
GridPlaneSegmentation<PointT>::toCloudFrame(std::vector<Plane>& planes, const Eigen::Vector3f& origin) const
{
  for (auto& pl : planes) {
    pl.d = static_cast<float>(pl.d + pl.normal.template cast<double>().dot(origin.cast<double>()));
    pl.centroid += origin;
    pl.box_min += origin;
    pl.box_max += origin;
    for (auto& v : pl.outline)
      v += origin;
  }
}

/** The planes' inliers from positions in cell order to indices into the cloud, ascending (as PCL's PointIndices). */
template<typename PointT>
void
GridPlaneSegmentation<PointT>::toCloudIndices(std::vector<Plane>& planes, int threads)
{
  std::vector<int>& plane_of = workspace_.cell_of;
  plane_of.assign(input_->size(), -1);
  const pcl::index_t* const source = source_.data();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int g = 0; g < static_cast<int>(planes.size()); ++g) // (the planes' inliers are disjoint)
    for (const auto k : planes[g].inliers)
      plane_of[source[k]] = g;
  collectInliers(plane_of.data(), plane_of.size(), planes, threads);
}

template<typename PointT>
void
GridPlaneSegmentation<PointT>::segment(std::vector<pcl::ModelCoefficients>& coefficients,
                                       std::vector<pcl::PointIndices>& inliers)
{
  std::vector<Plane> planes;
  extract(planes);
  coefficients.clear();
  inliers.clear();
  for (auto& pl : planes) {
    coefficients.push_back(pl.toCoefficients());
    coefficients.back().header = input_ ? input_->header : pcl::PCLHeader{};
    pcl::PointIndices idx;
    idx.header = coefficients.back().header;
    idx.indices = std::move(pl.inliers);
    inliers.push_back(std::move(idx));
  }
}

} // namespace roomscan

#define ROOMSCAN_INSTANTIATE_GridPlaneSegmentation(T) template class roomscan::GridPlaneSegmentation<T>;
