// SPDX-License-Identifier: BSD-3-Clause
// The SSE2 kernels of grid plane extraction: four points per register. Each has a scalar twin of the same name in
// grid_plane_kernels.h that gives the same bits (see there); include that header, not this one.
#pragma once

#if defined(__SSE2__)
#define ROOMSCAN_HAVE_SSE2_KERNELS 1
#include <emmintrin.h>

namespace roomscan {
namespace kernels {
namespace sse2 {

/** \brief Four packed points x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3 (12 floats from f) as one register per
  * coordinate. */
inline void
loadFour(const float* f, __m128& x, __m128& y, __m128& z)
{
  const __m128 p0 = _mm_loadu_ps(f), p1 = _mm_loadu_ps(f + 4), p2 = _mm_loadu_ps(f + 8);
  const __m128 u = _mm_shuffle_ps(p1, p2, _MM_SHUFFLE(0, 1, 0, 2)); // x2 y1 x3 z2
  const __m128 t = _mm_shuffle_ps(p1, p2, _MM_SHUFFLE(2, 0, 3, 0)); // y1 y2 z2 y3
  const __m128 q = _mm_shuffle_ps(p0, p1, _MM_SHUFFLE(0, 0, 1, 1)); // y0 y0 y1 y1
  const __m128 g = _mm_shuffle_ps(p0, p1, _MM_SHUFFLE(1, 1, 2, 2)); // z0 z0 z1 z1
  const __m128 h = _mm_shuffle_ps(p2, p2, _MM_SHUFFLE(3, 3, 0, 0)); // z2 z2 z3 z3
  x = _mm_shuffle_ps(p0, u, _MM_SHUFFLE(2, 0, 3, 0));
  y = _mm_shuffle_ps(q, t, _MM_SHUFFLE(3, 1, 2, 0));
  z = _mm_shuffle_ps(g, h, _MM_SHUFFLE(2, 0, 2, 0));
}

inline __m128
absolute(__m128 v)
{
  return _mm_and_ps(v, _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF)));
}

/** \brief a where mask is set, other elsewhere. */
inline __m128
select(__m128 mask, __m128 a, __m128 other)
{
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, other));
}

/** \brief ax bx + (ay by + az bz) in every lane. */
inline __m128
dot3(__m128 ax, __m128 ay, __m128 az, __m128 bx, __m128 by, __m128 bz)
{
  return _mm_add_ps(_mm_mul_ps(ax, bx), _mm_add_ps(_mm_mul_ps(ay, by), _mm_mul_ps(az, bz)));
}

inline float
sumLanes(__m128 a)
{
  alignas(16) float l[4];
  _mm_store_ps(l, a);
  return (l[0] + l[1]) + (l[2] + l[3]);
}

inline int
sumLanes(__m128i a)
{
  alignas(16) std::int32_t l[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(l), a);
  return l[0] + l[1] + l[2] + l[3];
}

/** \brief Four points about ref and their signed residuals to the plane (nrm, dr about ref). */
struct FourAboutRef
{
  FourAboutRef(const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm, float dr)
    : rx(_mm_set1_ps(ref.x())),
      ry(_mm_set1_ps(ref.y())),
      rz(_mm_set1_ps(ref.z())),
      nx(_mm_set1_ps(nrm.x())),
      ny(_mm_set1_ps(nrm.y())),
      nz(_mm_set1_ps(nrm.z())),
      vd(_mm_set1_ps(dr))
  {}
  void load(const float* f, __m128& x, __m128& y, __m128& z) const
  {
    loadFour(f, x, y, z);
    x = _mm_sub_ps(x, rx);
    y = _mm_sub_ps(y, ry);
    z = _mm_sub_ps(z, rz);
  }
  __m128 residual(__m128 x, __m128 y, __m128 z) const { return _mm_sub_ps(dot3(nx, ny, nz, x, y, z), vd); }
  __m128 rx, ry, rz, nx, ny, nz, vd;
};

/** \brief The moment sums of four points (lanes masked by in) added to a[0..9]. */
inline void
addMasked(__m128 x, __m128 y, __m128 z, __m128 in, __m128 a[11])
{
  const __m128 xm = _mm_and_ps(x, in), ym = _mm_and_ps(y, in), zm = _mm_and_ps(z, in);
  a[0] = _mm_add_ps(a[0], _mm_and_ps(_mm_set1_ps(1.0f), in));
  a[1] = _mm_add_ps(a[1], xm);
  a[2] = _mm_add_ps(a[2], ym);
  a[3] = _mm_add_ps(a[3], zm);
  a[4] = _mm_add_ps(a[4], _mm_mul_ps(xm, x));
  a[5] = _mm_add_ps(a[5], _mm_mul_ps(xm, y));
  a[6] = _mm_add_ps(a[6], _mm_mul_ps(xm, z));
  a[7] = _mm_add_ps(a[7], _mm_mul_ps(ym, y));
  a[8] = _mm_add_ps(a[8], _mm_mul_ps(ym, z));
  a[9] = _mm_add_ps(a[9], _mm_mul_ps(zm, z));
}

inline RawSums
bandSums(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm, float dr,
         float band, int* mark = nullptr, int want = 0)
{
  const float* f = pts[0].data(); // Eigen::Vector3f is three packed floats
  const FourAboutRef four(ref, nrm, dr);
  const __m128 vb = _mm_set1_ps(band);
  const __m128i vwant = _mm_set1_epi32(want), none = _mm_set1_epi32(-1);
  __m128 a[11];
  for (auto& v : a)
    v = _mm_setzero_ps();
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    __m128 x, y, z;
    four.load(f + 3 * i, x, y, z);
    const __m128 e = four.residual(x, y, z);
    const __m128 in = _mm_cmplt_ps(absolute(e), vb);
    a[10] = _mm_add_ps(a[10], _mm_and_ps(in, _mm_mul_ps(e, e)));
    if (mark) {
      const __m128i sel = _mm_castps_si128(in);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(mark + i),
                       _mm_or_si128(_mm_and_si128(sel, vwant), _mm_andnot_si128(sel, none)));
    }
    addMasked(x, y, z, in, a);
  }
  RawSums s;
  for (int k = 0; k < 11; ++k)
    s.v[k] = sumLanes(a[k]);
  tail::bandSums(pts, i, n, ref, nrm, dr, band, mark, want, s);
  return s;
}

inline RawSums
labelSums(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const int* labels, int want)
{
  const float* f = pts[0].data();
  const FourAboutRef four(ref, Eigen::Vector3f::Zero(), 0.0f);
  const __m128i vwant = _mm_set1_epi32(want);
  __m128 a[11];
  for (auto& v : a)
    v = _mm_setzero_ps();
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m128 in =
      _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(labels + i)), vwant));
    // Four points of other labels would add +0 to every sum, which changes no bit (the sums start at +0 and never
    // become -0): skipped. (A cell's labels come in runs, so the branch is predictable.)
    if (_mm_movemask_ps(in) == 0)
      continue;
    __m128 x, y, z;
    four.load(f + 3 * i, x, y, z);
    addMasked(x, y, z, in, a);
  }
  RawSums s;
  for (int k = 0; k < 10; ++k)
    s.v[k] = sumLanes(a[k]);
  tail::labelSums(pts, i, n, ref, labels, want, s);
  return s;
}

inline int
bandCount(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm, float dr,
          float band)
{
  const float* f = pts[0].data();
  const FourAboutRef four(ref, nrm, dr);
  const __m128 vb = _mm_set1_ps(band);
  __m128i in_count = _mm_setzero_si128();
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    __m128 x, y, z;
    four.load(f + 3 * i, x, y, z);
    in_count = _mm_sub_epi32(in_count, _mm_castps_si128(_mm_cmplt_ps(absolute(four.residual(x, y, z)), vb)));
  }
  return sumLanes(in_count) + tail::bandCount(pts, i, n, ref, nrm, dr, band);
}

inline double
scoreHypothesis(const ScoreSet& s, const Eigen::Vector3f& nrm, float dd, float t, bool msac, int& inliers)
{
  const __m128 nx = _mm_set1_ps(nrm.x()), ny = _mm_set1_ps(nrm.y()), nz = _mm_set1_ps(nrm.z());
  const __m128 vd = _mm_set1_ps(dd), vt = _mm_set1_ps(msac ? t * t : t);
  __m128 acc = _mm_setzero_ps();
  __m128i count = _mm_setzero_si128();
  int i = 0;
  for (; i + 4 <= s.n; i += 4) {
    const __m128 e = _mm_sub_ps(dot3(nx, ny, nz, _mm_load_ps(s.x + i), _mm_load_ps(s.y + i), _mm_load_ps(s.z + i)), vd);
    const __m128 v = msac ? _mm_mul_ps(e, e) : absolute(e);
    acc = _mm_add_ps(acc, msac ? _mm_min_ps(v, vt) : v);                 // min(v, t2) = v < t2 ? v : t2
    count = _mm_sub_epi32(count, _mm_castps_si128(_mm_cmplt_ps(v, vt))); // a lane that holds is -1
  }
  alignas(16) float part[4];
  _mm_store_ps(part, acc);
  inliers = sumLanes(count);
  tail::scoreFrom(s, i, nrm, dd, t, msac, part, inliers); // (the scalar twin's loop)
  return (part[0] + part[1]) + (part[2] + part[3]);
}

inline bool
outsideAnyHalfPlane(const float* nx, const float* ny, const float* c, std::size_t n, float qx, float qy, float margin)
{
  const __m128 vx = _mm_set1_ps(qx), vy = _mm_set1_ps(qy), m = _mm_set1_ps(margin);
  for (std::size_t i = 0; i < n; i += 4) {
    const __m128 v = _mm_sub_ps(_mm_add_ps(_mm_mul_ps(_mm_loadu_ps(nx + i), vx), _mm_mul_ps(_mm_loadu_ps(ny + i), vy)),
                                _mm_loadu_ps(c + i));
    if (_mm_movemask_ps(_mm_cmplt_ps(v, m)) != 0)
      return true;
  }
  return false;
}

inline float
minLane(__m128 a)
{
  alignas(16) float l[4];
  _mm_store_ps(l, a);
  return std::min(std::min(l[0], l[1]), std::min(l[2], l[3]));
}

inline float
maxLane(__m128 a)
{
  alignas(16) float l[4];
  _mm_store_ps(l, a);
  return std::max(std::max(l[0], l[1]), std::max(l[2], l[3]));
}

inline std::size_t
boundInliers(const Eigen::Vector3f* points, const PlaneFrame& f, float max_dist, int* in, std::size_t n,
             InlierBounds& b)
{
  auto load = [&](int k) { return _mm_setr_ps(points[k].x(), points[k].y(), points[k].z(), 0.0f); };
  auto splat = [](const Eigen::Vector3f& v, __m128& x, __m128& y, __m128& z) {
    x = _mm_set1_ps(v.x());
    y = _mm_set1_ps(v.y());
    z = _mm_set1_ps(v.z());
  };
  __m128 nx, ny, nz, ux, uy, uz, vx, vy, vz, cx, cy, cz;
  splat(f.normal, nx, ny, nz);
  splat(f.u, ux, uy, uz);
  splat(f.v, vx, vy, vz);
  splat(f.centroid, cx, cy, cz);
  const __m128 vd = _mm_set1_ps(f.d), lim = _mm_set1_ps(max_dist);
  const __m128 big = _mm_set1_ps(std::numeric_limits<float>::max()), small = _mm_sub_ps(_mm_setzero_ps(), big);
  __m128 lo[5] = {big, big, big, big, big}, hi[5] = {small, small, small, small, small}; // u, v, x, y, z
  __m128d sq = _mm_setzero_pd();
  std::size_t n_kept = 0, j = 0;
  for (; j + 4 <= n; j += 4) {
    __m128 x = load(in[j]), y = load(in[j + 1]), z = load(in[j + 2]), w = load(in[j + 3]);
    _MM_TRANSPOSE4_PS(x, y, z, w); // now x, y, z hold one coordinate of the four points
    const __m128 e = _mm_sub_ps(dot3(nx, ny, nz, x, y, z), vd);
    const __m128 ok = _mm_cmple_ps(absolute(e), lim);
    const int mask = _mm_movemask_ps(ok);
    for (int t = 0; t < 4; ++t)
      if ((mask >> t) & 1)
        in[n_kept++] = in[j + t];
    const __m128 e2 = _mm_and_ps(ok, _mm_mul_ps(e, e));
    sq = _mm_add_pd(sq, _mm_add_pd(_mm_cvtps_pd(e2), _mm_cvtps_pd(_mm_movehl_ps(e2, e2))));
    const __m128 dx = _mm_sub_ps(x, cx), dy = _mm_sub_ps(y, cy), dz = _mm_sub_ps(z, cz);
    const __m128 q[5] = {dot3(ux, uy, uz, dx, dy, dz), dot3(vx, vy, vz, dx, dy, dz), x, y, z};
    for (int k = 0; k < 5; ++k) {
      lo[k] = _mm_min_ps(lo[k], select(ok, q[k], big));
      hi[k] = _mm_max_ps(hi[k], select(ok, q[k], small));
    }
  }
  b.lo = Eigen::Vector2f(minLane(lo[0]), minLane(lo[1]));
  b.hi = Eigen::Vector2f(maxLane(hi[0]), maxLane(hi[1]));
  b.box_min = Eigen::Vector3f(minLane(lo[2]), minLane(lo[3]), minLane(lo[4]));
  b.box_max = Eigen::Vector3f(maxLane(hi[2]), maxLane(hi[3]), maxLane(hi[4]));
  alignas(16) double s2[2];
  _mm_store_pd(s2, sq);
  b.sq = s2[0] + s2[1];
  for (; j < n; ++j)
    tail::boundOne(points, f, max_dist, in, j, n_kept, b);
  return n_kept;
}

inline int
trimKeep4(const Eigen::Vector3f* const q[4], const TrimBound& t, std::size_t& in_cap)
{
  const FourAboutRef plane(Eigen::Vector3f::Zero(), t.normal, t.d); // (the points are gathered, not loaded)
  const __m128 x = _mm_setr_ps(q[0]->x(), q[1]->x(), q[2]->x(), q[3]->x());
  const __m128 y = _mm_setr_ps(q[0]->y(), q[1]->y(), q[2]->y(), q[3]->y());
  const __m128 z = _mm_setr_ps(q[0]->z(), q[1]->z(), q[2]->z(), q[3]->z());
  const __m128 e = absolute(plane.residual(x, y, z));
  __m128 keep = _mm_cmple_ps(e, _mm_set1_ps(t.cap));
  const int in = _mm_movemask_ps(keep);
  in_cap += static_cast<std::size_t>((in & 1) + ((in >> 1) & 1) + ((in >> 2) & 1) + (in >> 3));
  if (t.by_ray) {
    const __m128 rx = _mm_sub_ps(x, _mm_set1_ps(t.viewpoint.x())), ry = _mm_sub_ps(y, _mm_set1_ps(t.viewpoint.y())),
                 rz = _mm_sub_ps(z, _mm_set1_ps(t.viewpoint.z()));
    const __m128 vfloor = _mm_set1_ps(t.floor), vk2 = _mm_set1_ps(t.ray_k2);
    const __m128 c = dot3(plane.nx, plane.ny, plane.nz, rx, ry, rz), o = _mm_sub_ps(e, vfloor);
    const __m128 within =
      _mm_cmple_ps(_mm_mul_ps(_mm_mul_ps(o, o), dot3(rx, ry, rz, rx, ry, rz)), _mm_mul_ps(_mm_mul_ps(vk2, c), c));
    keep = _mm_and_ps(keep, _mm_or_ps(_mm_cmple_ps(e, vfloor), within)); // tested only beyond the floor
  }
  return _mm_movemask_ps(keep);
}

inline NearestTwo
nearestTwo4(const float* f, const Eigen::Vector4f* planes, int n_planes, float limit)
{
  __m128 x, y, z;
  loadFour(f, x, y, z);
  const __m128 vin = _mm_set1_ps(limit);
  __m128 best = vin, second = vin;
  __m128i who = _mm_set1_epi32(-1);
  for (int j = 0; j < n_planes; ++j) {
    const Eigen::Vector4f& p = planes[j];
    const __m128 e = absolute(_mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(p[0]), x), _mm_mul_ps(_mm_set1_ps(p[2]), z)),
                                         _mm_sub_ps(_mm_mul_ps(_mm_set1_ps(p[1]), y), _mm_set1_ps(p[3]))));
    const __m128 lt = _mm_cmplt_ps(e, best);
    second = select(lt, best, _mm_min_ps(second, e));
    best = _mm_min_ps(best, e);
    const __m128i lti = _mm_castps_si128(lt);
    who = _mm_or_si128(_mm_and_si128(lti, _mm_set1_epi32(j)), _mm_andnot_si128(lti, who));
  }
  NearestTwo r;
  _mm_storeu_ps(r.best, best);
  _mm_storeu_ps(r.second, second);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(r.who), who);
  return r;
}

inline int
cellCoords4(const float* f, float inv, float limit, const std::int32_t last[3], std::int32_t k[3][4], int& same)
{
  __m128 g[3];
  loadFour(f, g[0], g[1], g[2]);
  const __m128 vinv = _mm_set1_ps(inv), lim = _mm_set1_ps(limit);
  __m128 ok = _mm_castsi128_ps(_mm_set1_epi32(-1));
  __m128i eq = _mm_set1_epi32(-1);
  for (int a = 0; a < 3; ++a) {
    g[a] = _mm_mul_ps(g[a], vinv);
    ok = _mm_and_ps(ok, _mm_cmplt_ps(absolute(g[a]), lim));
    const __m128i t = _mm_cvttps_epi32(g[a]);
    const __m128i c = _mm_add_epi32(t, _mm_castps_si128(_mm_cmplt_ps(g[a], _mm_cvtepi32_ps(t)))); // floor
    // the cell of the point before each lane: lanes shifted up by one, the last point in lane 0
    const __m128i before = _mm_or_si128(_mm_slli_si128(c, 4), _mm_cvtsi32_si128(last[a]));
    eq = _mm_and_si128(eq, _mm_cmpeq_epi32(c, before));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(k[a]), c);
  }
  const int valid = _mm_movemask_ps(ok);
  same = _mm_movemask_ps(_mm_castsi128_ps(eq)) & valid;
  return valid;
}

/** \brief x, y, z in the first three lanes (the fourth is not used), loaded at once from PCL_ADD_POINT4D's packed
  * floats when the point type has them. */
using Xyz = __m128;

template<typename PointT, typename = void>
struct HasPoint4D : std::false_type
{};
template<typename PointT>
struct HasPoint4D<PointT, std::enable_if_t<std::is_same_v<decltype(PointT::data), float[4]>>> : std::true_type
{};

template<typename PointT>
inline Xyz
loadXyz(const PointT& p)
{
  if constexpr (HasPoint4D<PointT>::value)
    return _mm_loadu_ps(p.data);
  else
    return _mm_setr_ps(p.x, p.y, p.z, 0.0f);
}

/** \brief std::isfinite of x, y and z: no exponent with all bits set. */
inline bool
isFinite(Xyz v)
{
  const __m128i exponent = _mm_set1_epi32(0x7F800000);
  const __m128i e = _mm_and_si128(_mm_castps_si128(v), exponent);
  return (_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(e, exponent))) & 7) == 0;
}

class PointSum
{
public:
  void add(Xyz v)
  {
    xy_ = _mm_add_pd(xy_, _mm_cvtps_pd(v));
    z_ += static_cast<double>(_mm_cvtss_f32(_mm_movehl_ps(v, v)));
  }
  Eigen::Vector3d value() const
  {
    alignas(16) double xy[2];
    _mm_store_pd(xy, xy_);
    return Eigen::Vector3d(xy[0], xy[1], z_);
  }

private:
  __m128d xy_ = _mm_setzero_pd();
  double z_ = 0;
};

inline void
centreTo(Xyz v, const Eigen::Vector3f& ref, float* dst)
{
  const __m128 c = _mm_sub_ps(v, _mm_setr_ps(ref.x(), ref.y(), ref.z(), 0.0f));
  _mm_storel_pi(reinterpret_cast<__m64*>(dst), c);
  _mm_store_ss(dst + 2, _mm_movehl_ps(c, c));
}

class PointBounds
{
public:
  void add(Xyz v)
  {
    lo_ = _mm_min_ps(lo_, v);
    hi_ = _mm_max_ps(hi_, v);
  }
  Eigen::Vector3f min() const { return xyzOf(lo_); }
  Eigen::Vector3f max() const { return xyzOf(hi_); }

private:
  static Eigen::Vector3f xyzOf(__m128 v)
  {
    alignas(16) float f[4];
    _mm_store_ps(f, v);
    return Eigen::Vector3f(f[0], f[1], f[2]);
  }
  __m128 lo_ = _mm_set1_ps(std::numeric_limits<float>::infinity());
  __m128 hi_ = _mm_set1_ps(-std::numeric_limits<float>::infinity());
};

inline bool
inBox(Xyz v, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi)
{
  const __m128 above = _mm_cmpge_ps(v, _mm_setr_ps(lo.x(), lo.y(), lo.z(), 0.0f));
  const __m128 below = _mm_cmple_ps(v, _mm_setr_ps(hi.x(), hi.y(), hi.z(), 0.0f));
  return (_mm_movemask_ps(_mm_and_ps(above, below)) & 7) == 7;
}

} // namespace sse2
} // namespace kernels
} // namespace roomscan

#endif // __SSE2__
