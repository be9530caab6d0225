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
  // The indices in streams of a fixed length (not by thread count, so that the sums below and the cell numbers
  // are the same at any thread count), handled one stream per thread.
  const auto t0 = std::chrono::steady_clock::now();
  constexpr std::size_t kStream = std::size_t(1) << 16;
  const std::size_t M = indices_->size();
  const int S = static_cast<int>(std::max<std::size_t>(1, (M + kStream - 1) / kStream));
#ifdef _OPENMP
  const int threads = params_.threads > 0 ? params_.threads : omp_get_max_threads();
#else
  const int threads = 1;
#endif
  // The passes below hold a point's x, y, z as the kernels do (kernels::simd::Xyz: one SSE register, loaded at once
  // from PCL_ADD_POINT4D's packed floats).
  namespace simd = kernels::simd;
  using Xyz = simd::Xyz;
  // f(index, x y z) for every point of stream j that keep(x y z) accepts, in order. (Raw pointers: the compiler
  // cannot know that the writes of f leave the indices and the cloud alone, and would load them again for every
  // point.)
  const pcl::index_t* const index = indices_->data();
  const PointT* const cloud = input_->points.data();
  auto forEach = [&](int j, auto&& keep, auto&& f) {
    const std::size_t end = std::min(M, (j + 1) * kStream);
    for (std::size_t q = j * kStream; q < end; ++q) {
      const pcl::index_t i = index[q];
      const Xyz v = simd::loadXyz(cloud[i]);
      if (keep(v))
        f(i, v);
    }
  };
  // The points the core takes: the finite ones, and of those only the ones within reach of the robust centre when
  // some are not (clip).
  bool clip = false;
  Eigen::Vector3f reach_lo, reach_hi;
  auto finite = [](const Xyz& v) { return simd::isFinite(v); };
  auto finiteInReach = [&](const Xyz& v) { return simd::isFinite(v) && simd::inBox(v, reach_lo, reach_hi); };
  auto forFinite = [&](int j, auto&& f) {
    if (clip)
      forEach(j, finiteInReach, f);
    else
      forEach(j, finite, f);
  };
  // Finite points of the indices: per stream their count, sum (in double) and bounds, and every sample_stride-th
  // of them as a sample for the robust centre (strides by the index count: the same at any thread count).
  std::vector<Eigen::Vector3d> sums(S, Eigen::Vector3d::Zero());
  std::vector<int> first(S + 1, 0); // finite points per stream, then the position of each stream's first
  std::vector<Eigen::Vector3f> lows(S), highs(S);
  std::vector<std::vector<Eigen::Vector3f>> samples(S);
  const std::size_t sample_stride = std::max<std::size_t>(1, M / 4096);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < S; ++j) {
    int count = 0; // (sums are local: the streams' slots share cache lines)
    std::size_t until_sample = 1;
    simd::PointSum sum;
    simd::PointBounds bounds;
    forFinite(j, [&](pcl::index_t, const Xyz& v) {
      sum.add(v);
      bounds.add(v);
      ++count;
      if (--until_sample == 0) {
        until_sample = sample_stride;
        samples[j].emplace_back();
        simd::centreTo(v, Eigen::Vector3f::Zero(), samples[j].back().data()); // (v - 0: v itself)
      }
    });
    sums[j] = sum.value();
    first[j + 1] = count;
    lows[j] = bounds.min();
    highs[j] = bounds.max();
  }
  // A few points with absurd coordinates must not move the mean (the core's frame) away from all others: the
  // streams holding points beyond the reach of the robust centre are counted and summed again without them. On
  // any other cloud nothing is recomputed, and the mean is the same sum as ever.
  const int finite_count = std::accumulate(first.begin(), first.end(), 0);
  const detail::CentreReach reach = detail::centreReach(samples, lows, highs, params_.cell_size);
  clip = !reach.streams_beyond.empty();
  reach_lo = reach.lo;
  reach_hi = reach.hi;
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int b = 0; b < static_cast<int>(reach.streams_beyond.size()); ++b) {
    const int j = reach.streams_beyond[b];
    int count = 0;
    simd::PointSum sum;
    forFinite(j, [&](pcl::index_t, const Xyz& v) {
      sum.add(v);
      ++count;
    });
    sums[j] = sum.value();
    first[j + 1] = count;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : sums)
    mean += v;
  std::partial_sum(first.begin(), first.end(), first.begin());
  const auto n = static_cast<std::size_t>(first[S]);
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
  // The core takes the points centred and grouped by grid cell. Their cells first, from the centred coordinates
  // in batches; then every point is centred again (the same arithmetic) and written once, at its position in cell
  // order. No second copy of the cloud is made and the points are not permuted in place (random access).
  // The frame of the core: its origin is the mean rounded to float, so that centring is one float subtraction per
  // coordinate (rounded once, as the difference in double would be when cast; the rounding of the origin only
  // moves the frame).
  const Eigen::Vector3f ref = mean.cast<float>();
  // Centred x y z into dst (three floats).
  auto centre = [&ref](const Xyz& v, float* dst) { simd::centreTo(v, ref, dst); };
  GridCells grid(params_.cell_size, n, S);
  std::vector<int>& pos = workspace_.cell_of; // cell, then position in cell order, of every finite point
  // The segmenter's buffers, sized once for the cloud (the labels at the end need one per input point) and mapped at
  // once: a first call otherwise pays a page fault per 4 KiB of them.
  detail::reserveMapped(pos, input_->size());
  detail::reserveMapped(points_, n);
  detail::reserveMapped(source_, n);
  pos.resize(n);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < S; ++j) {
    constexpr int kBatch = 1024;
    Eigen::Vector3f batch[kBatch];
    int filled = 0, done = first[j];
    forFinite(j, [&](pcl::index_t, const Xyz& v) {
      centre(v, batch[filled++].data());
      if (filled == kBatch) {
        grid.assign(j, batch, filled, pos.data() + done);
        done += filled;
        filled = 0;
      }
    });
    grid.assign(j, batch, filled, pos.data() + done);
  }
  grid.order(pos.data(), first, threads);
  std::vector<Eigen::Vector3f>& points = points_;
  std::vector<pcl::index_t>& source = source_; // index into the cloud of every position
  points.resize(n);
  source.resize(n);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < S; ++j) {
    const int* at = pos.data() + first[j]; // (raw pointers, as in forFinite)
    Eigen::Vector3f* const out = points.data();
    pcl::index_t* const src = source.data();
    forFinite(j, [&](pcl::index_t i, const Xyz& v) {
      const int to = *at++;
      centre(v, out[to].data());
      src[to] = i;
    });
  }
  const double grid_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const Eigen::Vector3f viewpoint =
    (input_->sensor_origin_.template head<3>().template cast<double>() - ref.cast<double>()).template cast<float>();
  extractGridPlanes(points, grid, viewpoint, params_, planes, &timing_, &stats_, &workspace_);
  stats_.out_of_range_points = out_of_range;
  timing_.grid += grid_ms;
  timing_.total += grid_ms;
  // Back to the cloud's frame and indices (ascending, as PCL's PointIndices).
  std::vector<int>& plane_of = workspace_.cell_of;
  plane_of.assign(input_->size(), -1);
  for (auto& pl : planes) {
    pl.d = static_cast<float>(pl.d + pl.normal.template cast<double>().dot(ref.cast<double>()));
    pl.centroid += ref;
    pl.box_min += ref;
    pl.box_max += ref;
    for (auto& v : pl.outline)
      v += ref;
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int g = 0; g < static_cast<int>(planes.size()); ++g) // (the planes' inliers are disjoint)
    for (const auto k : planes[g].inliers)
      plane_of[source[k]] = g;
  collectInliers(plane_of.data(), plane_of.size(), planes, threads);
  if (planes.empty())
    PCL_WARN("[roomscan::GridPlaneSegmentation::extract] No plane found in %zu points.\n", n);
  deinitCompute();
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
