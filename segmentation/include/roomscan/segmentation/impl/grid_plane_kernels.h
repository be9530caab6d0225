// SPDX-License-Identifier: BSD-3-Clause
// The inner loops of grid plane extraction, in one place: kernels::scalar here, kernels::sse2 in
// grid_plane_kernels_sse2.h, and kernels::simd naming the one in use.
//
// Each scalar kernel is the twin of its SSE2 one: where SSE2 keeps four partial results (one per lane), the scalar
// kernel keeps the same four and combines them in the same order, and every residual is evaluated in the same
// order of operations (n0 x0 + (n1 x1 + n2 x2)) - d. Without FMA contraction (x86-64's default) both give the same
// bits; tests/segmentation/test_grid_plane_kernels.cpp checks it for every tail length. The points past the last
// group of four go through the same tail code in both.
//
// ROOMSCAN_NO_SIMD (a CMake option) makes kernels::simd the scalar one.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace roomscan {
namespace kernels {

/** \brief Sums over selected points about a reference point: count, x, y, z, xx, xy, xz, yy, yz, zz, and (for a
  * band) the squared residuals. */
struct RawSums
{
  float v[11] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
};

constexpr int kScorePoints = 64; ///< RANSAC: at most this many points score a hypothesis

/** \brief The points a cell's hypotheses are scored on, one array per coordinate. */
struct ScoreSet
{
  alignas(16) float x[kScorePoints];
  alignas(16) float y[kScorePoints];
  alignas(16) float z[kScorePoints];
  int n = 0;
};

/** \brief Bounds of a plane's inliers: in-plane rectangle, 3D box, sum of squared residuals. */
struct InlierBounds
{
  Eigen::Vector2f lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  Eigen::Vector3f box_min = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), box_max = -box_min;
  double sq = 0;
};

/** \brief A plane with its in-plane frame (u, v from the centroid), for InlierBounds. */
struct PlaneFrame
{
  Eigen::Vector3f normal, u, v, centroid;
  float d;
};

/** \brief The trimmed refit's test: a point is kept within cap of the plane and, with by_ray, when its distance
  * beyond floor is within ray_k |cos| of the angle between its ray and the normal (compared squared). */
struct TrimBound
{
  Eigen::Vector3f normal, viewpoint;
  float d, cap, floor, ray_k2; ///< ray_k2 = ray_k^2
  bool by_ray;
};

/** \brief The nearest and second nearest of up to 27 planes of four points (distances capped at a limit). */
struct NearestTwo
{
  float best[4], second[4];
  int who[4]; ///< index of the nearest plane, -1 when none is within the limit
};

namespace tail {
// The points after the last group of four: the same code for both kernels.

inline float
dot3(const Eigen::Vector3f& n, float x, float y, float z)
{
  return n.x() * x + (n.y() * y + n.z() * z);
}

inline void
addPoint(const Eigen::Vector3f& q, RawSums& s)
{
  float* a = s.v;
  a[0] += 1;
  a[1] += q.x();
  a[2] += q.y();
  a[3] += q.z();
  a[4] += q.x() * q.x();
  a[5] += q.x() * q.y();
  a[6] += q.x() * q.z();
  a[7] += q.y() * q.y();
  a[8] += q.y() * q.z();
  a[9] += q.z() * q.z();
}

inline void
bandSums(const Eigen::Vector3f* pts, int i, int n, const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm, float dr,
         float band, int* mark, int want, RawSums& s)
{
  for (; i < n; ++i) {
    const Eigen::Vector3f q = pts[i] - ref;
    const float e = nrm.dot(q) - dr;
    const bool in = std::abs(e) < band;
    if (mark)
      mark[i] = in ? want : -1;
    if (!in)
      continue;
    s.v[10] += e * e;
    addPoint(q, s);
  }
}

inline void
labelSums(const Eigen::Vector3f* pts, int i, int n, const Eigen::Vector3f& ref, const int* labels, int want, RawSums& s)
{
  for (; i < n; ++i)
    if (labels[i] == want)
      addPoint(pts[i] - ref, s);
}

inline int
bandCount(const Eigen::Vector3f* pts, int i, int n, const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm, float dr,
          float band)
{
  int count = 0;
  for (; i < n; ++i)
    count += std::abs(nrm.dot(pts[i] - ref) - dr) < band ? 1 : 0;
  return count;
}

inline void
boundOne(const Eigen::Vector3f* points, const PlaneFrame& f, float max_dist, int* in, std::size_t j,
         std::size_t& n_kept, InlierBounds& b)
{
  const int k = in[j];
  const Eigen::Vector3f& x = points[k];
  const float e = dot3(f.normal, x.x(), x.y(), x.z()) - f.d;
  if (!(std::abs(e) <= max_dist))
    return;
  in[n_kept++] = k;
  b.sq += static_cast<double>(e * e);
  const Eigen::Vector3f y = x - f.centroid;
  const Eigen::Vector2f q(dot3(f.u, y.x(), y.y(), y.z()), dot3(f.v, y.x(), y.y(), y.z()));
  b.lo = b.lo.cwiseMin(q);
  b.hi = b.hi.cwiseMax(q);
  b.box_min = b.box_min.cwiseMin(x);
  b.box_max = b.box_max.cwiseMax(x);
}

/** The score of the points i.. of s (see scoreHypothesis()): point k into part[k mod 4], the SSE2 lane it would
  * take; inliers counts those within t. (min(v, t2) as SSE2's minps: v unless t2 is smaller.) */
inline void
scoreFrom(const ScoreSet& s, int i, const Eigen::Vector3f& nrm, float dd, float t, bool msac, float part[4],
          int& inliers)
{
  const float t2 = t * t;
  for (; i < s.n; ++i) {
    const float e = dot3(nrm, s.x[i], s.y[i], s.z[i]) - dd;
    const float v = msac ? e * e : std::abs(e);
    part[i & 3] += msac ? (v < t2 ? v : t2) : v;
    inliers += v < (msac ? t2 : t);
  }
}

/** Whether the trimmed refit keeps x (the form of the scalar loop of the refit). */
inline bool
trimKeep(const Eigen::Vector3f& x, const TrimBound& t, bool& in_cap)
{
  const float e = std::abs(t.normal.dot(x) - t.d);
  bool keep = e <= t.cap;
  in_cap = keep;
  if (keep && t.by_ray && e > t.floor) { // (e - floor) |ray| <= ray_k |n . ray|, squared
    const Eigen::Vector3f ray = x - t.viewpoint;
    const float c = t.normal.dot(ray), o = e - t.floor;
    keep = o * o * ray.squaredNorm() <= t.ray_k2 * c * c;
  }
  return keep;
}

} // namespace tail

namespace scalar {

/** \brief The SSE2 minimum and maximum: the first operand unless the second is smaller (larger). */
inline float
minps(float a, float b)
{
  return a < b ? a : b;
}
inline float
maxps(float a, float b)
{
  return a > b ? a : b;
}

/** \brief Sums of the points pts[0, n) (about ref) within band of the plane (nrm, dr about ref), |nrm.q - dr| <
  * band; with mark given, mark[i] becomes want for those and -1 for the others. */
inline RawSums
bandSums(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm, float dr,
         float band, int* mark = nullptr, int want = 0)
{
  float lane[11][4] = {};
  int i = 0;
  for (; i + 4 <= n; i += 4)
    for (int l = 0; l < 4; ++l) {
      const float x = pts[i + l].x() - ref.x(), y = pts[i + l].y() - ref.y(), z = pts[i + l].z() - ref.z();
      const float e = tail::dot3(nrm, x, y, z) - dr;
      const bool in = std::abs(e) < band;
      if (mark)
        mark[i + l] = in ? want : -1;
      const float xm = in ? x : 0.0f, ym = in ? y : 0.0f, zm = in ? z : 0.0f;
      const float terms[11] = {in ? 1.0f : 0.0f, xm,     ym,     zm,     xm * x,           xm * y,
                               xm * z,           ym * y, ym * z, zm * z, in ? e * e : 0.0f};
      for (int k = 0; k < 11; ++k)
        lane[k][l] += terms[k];
    }
  RawSums s;
  for (int k = 0; k < 11; ++k)
    s.v[k] = (lane[k][0] + lane[k][1]) + (lane[k][2] + lane[k][3]);
  tail::bandSums(pts, i, n, ref, nrm, dr, band, mark, want, s);
  return s;
}

/** \brief Sums of the points pts[0, n) (about ref) with labels[i] == want. */
inline RawSums
labelSums(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const int* labels, int want)
{
  float lane[10][4] = {};
  int i = 0;
  for (; i + 4 <= n; i += 4)
    for (int l = 0; l < 4; ++l) {
      if (labels[i + l] != want) // (adds +0 in SSE2, which changes no bit of a sum that starts at +0)
        continue;
      const float x = pts[i + l].x() - ref.x(), y = pts[i + l].y() - ref.y(), z = pts[i + l].z() - ref.z();
      const float terms[10] = {1.0f, x, y, z, x * x, x * y, x * z, y * y, y * z, z * z};
      for (int k = 0; k < 10; ++k)
        lane[k][l] += terms[k];
    }
  RawSums s;
  for (int k = 0; k < 10; ++k)
    s.v[k] = (lane[k][0] + lane[k][1]) + (lane[k][2] + lane[k][3]);
  tail::labelSums(pts, i, n, ref, labels, want, s);
  return s;
}

/** \brief How many of the points bandSums() would select. */
inline int
bandCount(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm, float dr,
          float band)
{
  int count = 0, i = 0;
  for (; i + 4 <= n; i += 4)
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3f& p = pts[i + l];
      count += std::abs(tail::dot3(nrm, p.x() - ref.x(), p.y() - ref.y(), p.z() - ref.z()) - dr) < band ? 1 : 0;
    }
  return count + tail::bandCount(pts, i, n, ref, nrm, dr, band);
}

/** \brief Score of the plane (nrm, dd) on the set: MSAC (sum of min(e^2, t^2)) or the sum of |e|; inliers: the
  * points within t. Point i is summed into partial sum i mod 4; the four are added pairwise. */
inline double
scoreHypothesis(const ScoreSet& s, const Eigen::Vector3f& nrm, float dd, float t, bool msac, int& inliers)
{
  float part[4] = {0, 0, 0, 0};
  inliers = 0;
  tail::scoreFrom(s, 0, nrm, dd, t, msac, part, inliers);
  return (part[0] + part[1]) + (part[2] + part[3]);
}

/** \brief Whether q fails one of n half-planes (nx, ny, c: inside when nx q.x + ny q.y - c >= margin); n is a
  * multiple of four. */
inline bool
outsideAnyHalfPlane(const float* nx, const float* ny, const float* c, std::size_t n, float qx, float qy, float margin)
{
  for (std::size_t i = 0; i < n; ++i)
    if ((nx[i] * qx + ny[i] * qy) - c[i] < margin)
      return true;
  return false;
}

/** \brief Keeps the inliers in[0, n) of the plane within max_dist of it (their order stays; the kept ones move to
  * the front) and returns how many; b gets their bounds. */
inline std::size_t
boundInliers(const Eigen::Vector3f* points, const PlaneFrame& f, float max_dist, int* in, std::size_t n,
             InlierBounds& b)
{
  const float big = std::numeric_limits<float>::max();
  float lo[5][4], hi[5][4]; // u, v, x, y, z per lane
  for (int k = 0; k < 5; ++k)
    for (int l = 0; l < 4; ++l) {
      lo[k][l] = big;
      hi[k][l] = -big;
    }
  double sq[2] = {0, 0};
  std::size_t n_kept = 0, j = 0;
  for (; j + 4 <= n; j += 4) {
    float e2[4];
    int kept[4], n_four = 0;
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3f& x = points[in[j + l]];
      const float e = tail::dot3(f.normal, x.x(), x.y(), x.z()) - f.d;
      const bool ok = std::abs(e) <= max_dist;
      e2[l] = ok ? e * e : 0.0f;
      if (ok)
        kept[n_four++] = in[j + l];
      const float dx = x.x() - f.centroid.x(), dy = x.y() - f.centroid.y(), dz = x.z() - f.centroid.z();
      const float q[5] = {tail::dot3(f.u, dx, dy, dz), tail::dot3(f.v, dx, dy, dz), x.x(), x.y(), x.z()};
      for (int k = 0; k < 5; ++k) {
        lo[k][l] = minps(lo[k][l], ok ? q[k] : big);
        hi[k][l] = maxps(hi[k][l], ok ? q[k] : -big);
      }
    }
    for (int t = 0; t < n_four; ++t)
      in[n_kept++] = kept[t];
    sq[0] = sq[0] + (static_cast<double>(e2[0]) + static_cast<double>(e2[2]));
    sq[1] = sq[1] + (static_cast<double>(e2[1]) + static_cast<double>(e2[3]));
  }
  float mn[5], mx[5];
  for (int k = 0; k < 5; ++k) {
    mn[k] = std::min(std::min(lo[k][0], lo[k][1]), std::min(lo[k][2], lo[k][3]));
    mx[k] = std::max(std::max(hi[k][0], hi[k][1]), std::max(hi[k][2], hi[k][3]));
  }
  b.lo = Eigen::Vector2f(mn[0], mn[1]);
  b.hi = Eigen::Vector2f(mx[0], mx[1]);
  b.box_min = Eigen::Vector3f(mn[2], mn[3], mn[4]);
  b.box_max = Eigen::Vector3f(mx[2], mx[3], mx[4]);
  b.sq = sq[0] + sq[1];
  for (; j < n; ++j)
    tail::boundOne(points, f, max_dist, in, j, n_kept, b);
  return n_kept;
}

/** \brief Which of four points the trimmed refit keeps (bit l for q[l]); in_cap counts those within the cap. */
inline int
trimKeep4(const Eigen::Vector3f* const q[4], const TrimBound& t, std::size_t& in_cap)
{
  int mask = 0;
  for (int l = 0; l < 4; ++l) {
    const Eigen::Vector3f& x = *q[l];
    const float e = std::abs(tail::dot3(t.normal, x.x(), x.y(), x.z()) - t.d);
    bool keep = e <= t.cap;
    in_cap += keep ? 1 : 0;
    if (t.by_ray) {
      const float rx = x.x() - t.viewpoint.x(), ry = x.y() - t.viewpoint.y(), rz = x.z() - t.viewpoint.z();
      const float c = tail::dot3(t.normal, rx, ry, rz), o = e - t.floor;
      const bool within = (o * o) * (rx * rx + (ry * ry + rz * rz)) <= (t.ray_k2 * c) * c;
      keep = keep && (e <= t.floor || within);
    }
    mask |= keep ? 1 << l : 0;
  }
  return mask;
}

/** \brief The nearest two of the planes (normal, d) of the four points at f (12 packed floats), by the distance
  * |(n0 x + n2 z) + (n1 y - d)| (the order of Eigen's SSE 4-vector dot product), both capped at limit. */
inline NearestTwo
nearestTwo4(const float* f, const Eigen::Vector4f* planes, int n_planes, float limit)
{
  NearestTwo r;
  for (int l = 0; l < 4; ++l) {
    const float x = f[3 * l], y = f[3 * l + 1], z = f[3 * l + 2];
    float best = limit, second = limit;
    int who = -1;
    for (int j = 0; j < n_planes; ++j) {
      const Eigen::Vector4f& p = planes[j];
      const float e = std::abs((p[0] * x + p[2] * z) + (p[1] * y - p[3]));
      const bool lt = e < best;
      second = lt ? best : minps(second, e);
      best = minps(best, e);
      who = lt ? j : who;
    }
    r.best[l] = best;
    r.second[l] = second;
    r.who[l] = who;
  }
  return r;
}

/** \brief floor() for |v| < 2^24, without a library call. */
inline std::int32_t
floorToInt(float v)
{
  const auto i = static_cast<std::int32_t>(v); // truncates towards zero
  return i - (v < static_cast<float>(i));
}

/** \brief The integer cell coordinates k of the four points at f (12 packed floats), scaled by inv; returns the
  * lanes whose three scaled coordinates are below limit in magnitude (the others' k are unspecified), and in
  * same those valid lanes whose cell equals that of the lane before (lane 0: last). */
inline int
cellCoords4(const float* f, float inv, float limit, const std::int32_t last[3], std::int32_t k[3][4], int& same)
{
  int valid = 0;
  same = 0;
  for (int l = 0; l < 4; ++l) {
    bool ok = true;
    for (int a = 0; a < 3; ++a) {
      const float g = f[3 * l + a] * inv;
      ok = ok && std::abs(g) < limit;
      k[a][l] = std::abs(g) < limit ? floorToInt(g) : std::numeric_limits<std::int32_t>::min();
    }
    valid |= ok ? 1 << l : 0;
    bool eq = ok;
    for (int a = 0; a < 3; ++a)
      eq = eq && k[a][l] == (l == 0 ? last[a] : k[a][l - 1]);
    same |= eq ? 1 << l : 0;
  }
  return valid;
}

/** \brief A point's x, y, z as the input passes of GridPlaneSegmentation hold it. */
using Xyz = Eigen::Vector3f;

template<typename PointT>
inline Xyz
loadXyz(const PointT& p)
{
  return Xyz(p.x, p.y, p.z);
}

inline bool
isFinite(const Xyz& v)
{
  return v.allFinite();
}

/** \brief The sum of points in double. */
class PointSum
{
public:
  void add(const Xyz& v) { sum_ += v.cast<double>(); }
  Eigen::Vector3d value() const { return sum_; }

private:
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
};

/** \brief v - ref into dst (three floats). */
inline void
centreTo(const Xyz& v, const Eigen::Vector3f& ref, float* dst)
{
  Eigen::Map<Eigen::Vector3f> out(dst);
  out = v - ref;
}

/** \brief The smallest and largest x, y, z of the points added (+inf and -inf before the first). */
class PointBounds
{
public:
  void add(const Xyz& v)
  {
    lo_ = lo_.cwiseMin(v);
    hi_ = hi_.cwiseMax(v);
  }
  Eigen::Vector3f min() const { return lo_; }
  Eigen::Vector3f max() const { return hi_; }

private:
  Eigen::Vector3f lo_ = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi_ = Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity());
};

/** \brief Whether lo <= v <= hi on every axis (false for NaN). */
inline bool
inBox(const Xyz& v, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi)
{
  return (v.array() >= lo.array()).all() && (v.array() <= hi.array()).all();
}

} // namespace scalar
} // namespace kernels
} // namespace roomscan

#include <roomscan/segmentation/impl/grid_plane_kernels_sse2.h>

namespace roomscan {
namespace kernels {
#if defined(ROOMSCAN_HAVE_SSE2_KERNELS) && !defined(ROOMSCAN_NO_SIMD)
namespace simd = sse2;
#else
namespace simd = scalar;
#endif
} // namespace kernels
} // namespace roomscan
