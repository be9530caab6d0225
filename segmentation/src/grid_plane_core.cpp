// SPDX-License-Identifier: BSD-3-Clause
// Grid-based plane extraction: grid -> cell RANSAC -> PCA -> region growing -> small-region removal ->
// refinement -> visibility merge of coplanar regions -> planes with outlines.
#include <roomscan/segmentation/grid_plane_core.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <pcl/console/print.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <array>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace roomscan {

namespace detail {

/** Open-addressing hash map from cell key to cell index (linear probing, power-of-two capacity). */
class CellMap
{
public:
  explicit CellMap(std::size_t expected)
  {
    std::size_t cap = 64;
    while (cap < 2 * expected)
      cap <<= 1;
    keys_.assign(cap, kEmpty);
    vals_.assign(cap, -1);
    mask_ = cap - 1;
    shift_ = 64 - bits(cap);
  }
  /** Index of key, inserting next_index when absent. */
  int findOrInsert(std::uint64_t key, int next_index)
  {
    if (2 * (size_ + 1) > keys_.size())
      grow();
    std::size_t h = slot(key);
    while (true) {
      if (keys_[h] == key)
        return vals_[h];
      if (keys_[h] == kEmpty) {
        keys_[h] = key;
        vals_[h] = next_index;
        ++size_;
        return next_index;
      }
      h = (h + 1) & mask_;
    }
  }
  int find(std::uint64_t key) const
  {
    std::size_t h = slot(key);
    while (true) {
      if (keys_[h] == key)
        return vals_[h];
      if (keys_[h] == kEmpty)
        return -1;
      h = (h + 1) & mask_;
    }
  }

private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  static int bits(std::size_t cap) // log2 of a power of two
  {
    int b = 0;
    while ((std::size_t(1) << b) < cap)
      ++b;
    return b;
  }
  /** Fibonacci hashing: the top bits of key times 2^64 / golden ratio (one multiplication). */
  std::size_t slot(std::uint64_t key) const
  {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void grow()
  {
    std::vector<std::uint64_t> k = std::move(keys_);
    std::vector<int> v = std::move(vals_);
    keys_.assign(k.size() * 2, kEmpty);
    vals_.assign(k.size() * 2, -1);
    mask_ = keys_.size() - 1;
    shift_ = 64 - bits(keys_.size());
    size_ = 0;
    for (std::size_t i = 0; i < k.size(); ++i)
      if (k[i] != kEmpty)
        findOrInsert(k[i], v[i]);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<int> vals_;
  std::size_t mask_ = 0, size_ = 0;
  int shift_ = 64;
};

// Quickselect whose three-way partitions have no data-dependent branch (the order of residuals is unpredictable,
// and mispredicted branches were most of std::nth_element's time). The partitions ping-pong between v and scratch.
float
kthSmallest(std::vector<float>& v, std::size_t k, std::vector<float>& scratch)
{
  scratch.resize(v.size());
  const float* a = v.data(); // the range still holding the k-th, in one buffer; the other one is dst
  bool dst_is_scratch = true;
  std::size_t n = v.size();
  while (n > 8) {
    float* dst = dst_is_scratch ? scratch.data() : v.data();
    const float x = a[0], y = a[n / 2], z = a[n - 1];
    const float pivot = std::max(std::min(x, y), std::min(std::max(x, y), z)); // median of the three
    // The smaller ones to the front of dst, the greater ones to its back (written before they are counted; the
    // two ends never overwrite each other's kept elements).
    std::size_t lt = 0, gt = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const float e = a[i];
      dst[lt] = e;
      lt += e < pivot;
      dst[n - 1 - gt] = e;
      gt += e > pivot;
    }
    if (k < lt) {
      a = dst;
      n = lt;
    } else if (k >= n - gt) {
      a = dst + (n - gt);
      k -= n - gt;
      n = gt;
    } else {
      return pivot; // the k-th is one of those equal to the pivot
    }
    dst_is_scratch = !dst_is_scratch;
  }
  float small[8];
  std::copy(a, a + n, small);
  std::nth_element(small, small + k, small + n);
  return small[k];
}

} // namespace detail

namespace {

using detail::CellMap;
using detail::kthSmallest;

using Clock = std::chrono::steady_clock;

double
msSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

#if defined(__SSE2__)
/** Four packed points x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3 (12 floats from f) as one register per coordinate. */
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
#endif

// --- grid keys ---------------------------------------------------------------------------------------
constexpr int kKeyBits = 21;
constexpr std::int64_t kKeyBias = std::int64_t(1) << (kKeyBits - 1);

inline std::uint64_t
packKey(std::int64_t x, std::int64_t y, std::int64_t z)
{
  return (static_cast<std::uint64_t>(x + kKeyBias) << (2 * kKeyBits)) |
         (static_cast<std::uint64_t>(y + kKeyBias) << kKeyBits) | static_cast<std::uint64_t>(z + kKeyBias);
}

constexpr float kKeyLimit = static_cast<float>(kKeyBias - 1); // |cell coordinate| must stay below

/** floor() for |v| < 2^24, without a library call. */
inline std::int64_t
floorToInt(float v)
{
  const auto i = static_cast<std::int32_t>(v); // truncates towards zero
  return i - (v < static_cast<float>(i));
}

inline Eigen::Vector3i
unpackKey(std::uint64_t k)
{
  const std::uint64_t m = (std::uint64_t(1) << kKeyBits) - 1;
  return {static_cast<int>(static_cast<std::int64_t>((k >> (2 * kKeyBits)) & m) - kKeyBias),
          static_cast<int>(static_cast<std::int64_t>((k >> kKeyBits) & m) - kKeyBias),
          static_cast<int>(static_cast<std::int64_t>(k & m) - kKeyBias)};
}

inline std::uint64_t
mix64(std::uint64_t z)
{
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/** The occupied cells again, in bricks of 4 x 4 x 4 cells: a hash of the bricks and, per brick, the numbers of
  * its 64 cells (-1: empty). A neighbourhood then costs the lookups of the one to eight bricks it overlaps (3.4 on
  * average) instead of 26 cell lookups, most of them for empty cells, whose probes are what costs. */
class CellBricks
{
public:
  explicit CellBricks(const std::vector<std::uint64_t>& keys) : map_(keys.size() / 8 + 16)
  {
    empty_.fill(-1);
    for (std::size_t c = 0; c < keys.size(); ++c) {
      const Eigen::Vector3i k = unpackKey(keys[c]);
      const int next = static_cast<int>(cells_.size() / kBrickCells);
      const int b = map_.findOrInsert(brickKey(k.x() >> 2, k.y() >> 2, k.z() >> 2), next);
      if (b == next)
        cells_.resize(cells_.size() + kBrickCells, -1);
      cells_[static_cast<std::size_t>(b) * kBrickCells + local(k.x(), k.y(), k.z())] = static_cast<int>(c);
    }
  }
  /** The occupied cells of the 3 x 3 x 3 block around the cell with key key (itself included), in z-y-x order;
    * returns how many there are. */
  int neighbourhood(std::uint64_t key, int out[27]) const
  {
    const Eigen::Vector3i k = unpackKey(key);
    const Eigen::Vector3i lo = k - Eigen::Vector3i::Ones();
    // (>> of a negative coordinate: arithmetic, i.e. floor division by 4; & 3 its remainder)
    const Eigen::Vector3i b0(lo.x() >> 2, lo.y() >> 2, lo.z() >> 2);
    const int wx = ((lo.x() + 2) >> 2) - b0.x(), wy = ((lo.y() + 2) >> 2) - b0.y(), wz = ((lo.z() + 2) >> 2) - b0.z();
    const int* brick[8]; // the bricks the block overlaps, [iz][iy][ix] (empty_: no occupied cell in it)
    for (int iz = 0; iz <= wz; ++iz)
      for (int iy = 0; iy <= wy; ++iy)
        for (int ix = 0; ix <= wx; ++ix) {
          const int b = map_.find(brickKey(b0.x() + ix, b0.y() + iy, b0.z() + iz));
          brick[4 * iz + 2 * iy + ix] =
            b >= 0 ? cells_.data() + static_cast<std::size_t>(b) * kBrickCells : empty_.data();
        }
    // Per axis and offset: the brick (as its part of the index into brick) and the place within it (local()
    // of that axis alone: the three parts are or-ed).
    int bx[3], by[3], bz[3], px[3], py[3], pz[3];
    for (int o = 0; o < 3; ++o) {
      bx[o] = ((lo.x() + o) >> 2) - b0.x();
      by[o] = 2 * (((lo.y() + o) >> 2) - b0.y());
      bz[o] = 4 * (((lo.z() + o) >> 2) - b0.z());
      px[o] = local(lo.x() + o, 0, 0);
      py[o] = local(0, lo.y() + o, 0);
      pz[o] = local(0, 0, lo.z() + o);
    }
    int count = 0; // (written every time, kept when occupied: occupancy is too irregular for a branch)
    for (int dz = 0; dz < 3; ++dz)
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx) {
          const int nb = brick[bz[dz] + by[dy] + bx[dx]][pz[dz] | py[dy] | px[dx]];
          out[count] = nb;
          count += nb >= 0;
        }
    return count;
  }

private:
  static constexpr int kBrickCells = 64;
  static std::uint64_t brickKey(int x, int y, int z) { return packKey(x, y, z); }
  static int local(int x, int y, int z) { return ((z & 3) << 4) | ((y & 3) << 2) | (x & 3); }
  CellMap map_;
  std::vector<int> cells_;
  std::array<int, kBrickCells> empty_; // the cells of a brick that holds none
};

// --- moments and PCA ------------------------------------------------------------------------------------
/** First and second moments of a point set, accumulated in double. */
struct Moments
{
  double n = 0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0; // the second moments (symmetric)
  void add(const Eigen::Vector3f& p) { add(p.cast<double>(), 1.0); }
  /** Adds point q with weight w. */
  void add(const Eigen::Vector3d& q, double w)
  {
    const Eigen::Vector3d wq = w * q;
    n += w;
    s += wq;
    xx += wq.x() * q.x();
    xy += wq.x() * q.y();
    xz += wq.x() * q.z();
    yy += wq.y() * q.y();
    yz += wq.y() * q.z();
    zz += wq.z() * q.z();
  }
  void add(const Moments& o)
  {
    n += o.n;
    s += o.s;
    xx += o.xx;
    xy += o.xy;
    xz += o.xz;
    yy += o.yy;
    yz += o.yz;
    zz += o.zz;
  }
  void subtract(const Moments& o)
  {
    n -= o.n;
    s -= o.s;
    xx -= o.xx;
    xy -= o.xy;
    xz -= o.xz;
    yy -= o.yy;
    yz -= o.yz;
    zz -= o.zz;
  }
  Eigen::Matrix3d secondMoments() const
  {
    Eigen::Matrix3d m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
};

/** Moments about the origin from float sums about ref (count, x, y, z, xx, xy, xz, yy, yz, zz):
  * sum (q + r)(q + r)^T = sum q q^T + r s^T + s r^T + n r r^T. */
Moments
fromRaw(const float* acc, const Eigen::Vector3f& ref)
{
  Moments m;
  m.n = acc[0];
  const Eigen::Vector3d r = ref.cast<double>(), sq(acc[1], acc[2], acc[3]);
  m.s = sq + m.n * r;
  m.xx = acc[4] + 2 * r.x() * sq.x() + m.n * r.x() * r.x();
  m.xy = acc[5] + r.x() * sq.y() + r.y() * sq.x() + m.n * r.x() * r.y();
  m.xz = acc[6] + r.x() * sq.z() + r.z() * sq.x() + m.n * r.x() * r.z();
  m.yy = acc[7] + 2 * r.y() * sq.y() + m.n * r.y() * r.y();
  m.yz = acc[8] + r.y() * sq.z() + r.z() * sq.y() + m.n * r.y() * r.z();
  m.zz = acc[9] + 2 * r.z() * sq.z() + m.n * r.z() * r.z();
  return m;
}

/** Which points sumMoments() sums: those within a band of a plane, or those with a given label. */
enum class Select
{
  band,
  label
};

#if defined(__SSE2__)
/** Four packed points about ref, and their signed residuals to a plane given about ref as (nrm, dr):
  * n0 x0 + (n1 x1 + n2 x2) - dr, the order of Eigen's 3-vector dot product (so the scalar code agrees). */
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
  /** Loads the four points at f (12 floats) about ref into x, y, z. */
  void load(const float* f, __m128& x, __m128& y, __m128& z) const
  {
    loadFour(f, x, y, z);
    x = _mm_sub_ps(x, rx);
    y = _mm_sub_ps(y, ry);
    z = _mm_sub_ps(z, rz);
  }
  __m128 residual(__m128 x, __m128 y, __m128 z) const
  {
    return _mm_sub_ps(_mm_add_ps(_mm_mul_ps(nx, x), _mm_add_ps(_mm_mul_ps(ny, y), _mm_mul_ps(nz, z))), vd);
  }
  __m128 rx, ry, rz, nx, ny, nz, vd;
};
#endif

/** Moments of the points pts[0, n) that are selected: with Select::band those within band of the plane (nrm, d),
  * |nrm.x - d| < band; with Select::label those with labels[i] == want. Summed in float about ref (a point
  * near them: a cell's points lie within a cell of it, so float loses nothing that matters), four points at a
  * time, and returned in double about the origin. With Select::band and mark given, mark[i] becomes `want` for
  * the selected points and -1 for the others. */
template<Select kSelect>
Moments
sumMoments(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& ref, const Eigen::Vector3f& nrm = {}, float d = 0,
           float band = 0, const int* labels = nullptr, int want = 0, float* sum_e2 = nullptr, int* mark = nullptr)
{
  // Sums about ref: count, x, y, z, xx, xy, xz, yy, yz, zz; with Select::band also the squared residuals.
  float acc[11] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const float dr = kSelect == Select::band ? d - nrm.dot(ref) : 0.0f; // the plane about ref
  int i = 0;
#if defined(__SSE2__)
  {
    const float* f = pts[0].data(); // Eigen::Vector3f is three packed floats
    const FourAboutRef four(ref, nrm, dr);
    const __m128 vb = _mm_set1_ps(band);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF)), one = _mm_set1_ps(1.0f);
    const __m128i vwant = _mm_set1_epi32(want);
    __m128 a[11];
    for (auto& v : a)
      v = _mm_setzero_ps();
    for (; i + 4 <= n; i += 4) {
      __m128 x, y, z;
      four.load(f + 3 * i, x, y, z);
      __m128 xm, ym, zm;
      {
        __m128 in;
        if (kSelect == Select::band) {
          const __m128 e = four.residual(x, y, z);
          in = _mm_cmplt_ps(_mm_and_ps(e, abs_mask), vb);
          a[10] = _mm_add_ps(a[10], _mm_and_ps(in, _mm_mul_ps(e, e)));
          if (mark) { // want where selected, -1 (all bits) elsewhere
            const __m128i sel = _mm_castps_si128(in);
            _mm_storeu_si128(reinterpret_cast<__m128i*>(mark + i),
                             _mm_or_si128(_mm_and_si128(sel, vwant), _mm_andnot_si128(sel, _mm_set1_epi32(-1))));
          }
        } else {
          in = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(labels + i)), vwant));
          // Four points of other labels add +0 to every sum, which changes no bit (the sums start at +0 and never
          // become -0): skipped. (A cell's labels come in runs, so the branch is predictable.)
          if (_mm_movemask_ps(in) == 0)
            continue;
        }
        xm = _mm_and_ps(x, in);
        ym = _mm_and_ps(y, in);
        zm = _mm_and_ps(z, in);
        a[0] = _mm_add_ps(a[0], _mm_and_ps(one, in));
      }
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
    for (int k = 0; k < 11; ++k) {
      alignas(16) float lanes[4];
      _mm_store_ps(lanes, a[k]);
      acc[k] = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    }
  }
#endif
  for (; i < n; ++i) {
    const Eigen::Vector3f q = pts[i] - ref;
    if (kSelect == Select::band) {
      const float e = nrm.dot(q) - dr;
      const bool in = std::abs(e) < band;
      if (mark)
        mark[i] = in ? want : -1;
      if (!in)
        continue;
      acc[10] += e * e;
    }
    if (kSelect == Select::label && labels[i] != want)
      continue;
    acc[0] += 1;
    acc[1] += q.x();
    acc[2] += q.y();
    acc[3] += q.z();
    acc[4] += q.x() * q.x();
    acc[5] += q.x() * q.y();
    acc[6] += q.x() * q.z();
    acc[7] += q.y() * q.y();
    acc[8] += q.y() * q.z();
    acc[9] += q.z() * q.z();
  }
  if (sum_e2)
    *sum_e2 = acc[10];
  return fromRaw(acc, ref);
}

/** Moments of the points pts[0, n) within band of the plane (nrm, d), summed about ref. With mark given, mark[i]
  * becomes `value` for the points within the band and -1 for the others. */
Moments
bandMoments(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& nrm, float d, float band,
            const Eigen::Vector3f& ref, float* sum_e2 = nullptr, int* mark = nullptr, int value = 0)
{
  return sumMoments<Select::band>(pts, n, ref, nrm, d, band, nullptr, value, sum_e2, mark);
}

/** How many of the points pts[0, n) lie within band of the plane (nrm, d): the points bandMoments(pts, n, nrm, d,
  * band, ref) sums (the same arithmetic), without the sums. */
int
bandCount(const Eigen::Vector3f* pts, int n, const Eigen::Vector3f& nrm, float d, float band,
          const Eigen::Vector3f& ref)
{
  const float dr = d - nrm.dot(ref);
  int count = 0, i = 0;
#if defined(__SSE2__)
  {
    const float* f = pts[0].data();
    const FourAboutRef four(ref, nrm, dr);
    const __m128 vb = _mm_set1_ps(band);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
    __m128i in_count = _mm_setzero_si128();
    for (; i + 4 <= n; i += 4) {
      __m128 x, y, z;
      four.load(f + 3 * i, x, y, z);
      const __m128 e = four.residual(x, y, z);
      in_count = _mm_sub_epi32(in_count, _mm_castps_si128(_mm_cmplt_ps(_mm_and_ps(e, abs_mask), vb))); // -1 when in
    }
    alignas(16) std::int32_t lanes[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(lanes), in_count);
    count = lanes[0] + lanes[1] + lanes[2] + lanes[3];
  }
#endif
  for (; i < n; ++i)
    count += std::abs(nrm.dot(pts[i] - ref) - dr) < band ? 1 : 0;
  return count;
}

struct PlaneFit
{
  bool ok = false;
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float d = 0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f eigenvalues = Eigen::Vector3f::Zero(); // ascending
  Eigen::Vector3f major = Eigen::Vector3f::UnitX();
};

PlaneFit
fitPca(const Moments& m)
{
  PlaneFit f;
  if (m.n < 3)
    return f;
  const Eigen::Vector3d mean = m.s / m.n;
  const Eigen::Matrix3d cov = m.secondMoments() / m.n - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  // Degenerate (collinear or coincident points): the second eigenvalue vanishes.
  if (!(ev[1] > 1e-12 * std::max(1.0, ev[2])) || !es.eigenvectors().allFinite())
    return f;
  f.ok = true;
  f.normal = es.eigenvectors().col(0).normalized().cast<float>();
  f.major = es.eigenvectors().col(2).normalized().cast<float>();
  f.centroid = mean.cast<float>();
  f.d = f.normal.dot(f.centroid);
  f.eigenvalues = ev.cast<float>();
  return f;
}

// --- per-cell RANSAC ----------------------------------------------------------------------------------
struct CellResult
{
  PlaneFit fit;
  int inliers = 0;
  bool narrow = false; ///< no plane: the inliers spread too little across their major axis
};

/** The moments of a cell's inliers, rebuilt from its fit: n (mean mean^T + sum_i lambda_i e_i e_i^T). */
Moments
cellMoments(const CellResult& c)
{
  Moments m;
  const PlaneFit& f = c.fit;
  m.n = c.inliers;
  const Eigen::Vector3d mean = f.centroid.cast<double>(), e0 = f.normal.cast<double>(), e2 = f.major.cast<double>();
  const Eigen::Vector3d e1 = e0.cross(e2);
  const Eigen::Vector3d ev = f.eigenvalues.cast<double>();
  m.s = m.n * mean;
  const Eigen::Matrix3d ss = m.n * (mean * mean.transpose() + ev[0] * e0 * e0.transpose() +
                                    ev[1] * e1 * e1.transpose() + ev[2] * e2 * e2.transpose());
  m.xx = ss(0, 0);
  m.xy = ss(0, 1);
  m.xz = ss(0, 2);
  m.yy = ss(1, 1);
  m.yz = ss(1, 2);
  m.zz = ss(2, 2);
  return m;
}

constexpr int kScorePoints = 64; // RANSAC: points a hypothesis is scored on

/** The points a cell's hypotheses are scored on, one array per coordinate, so that four are scored at once. */
struct ScoreSet
{
  alignas(16) float x[kScorePoints];
  alignas(16) float y[kScorePoints];
  alignas(16) float z[kScorePoints];
  int n = 0;
};

/** Score of the plane (nrm, dd) on the set (MSAC: sum of min(e^2, t^2); else the sum of |e|) and its number of
  * points within t. Point i is summed into partial sum i mod 4, and the four are added pairwise at the end; the
  * SSE2 lanes are exactly those partial sums, so both paths give the same bits. e = n.x - d is evaluated as
  * (n0 x0 + (n1 x1 + n2 x2)) - d, the order Eigen's 3-vector dot product uses. */
double
scoreHypothesis(const ScoreSet& s, const Eigen::Vector3f& nrm, float dd, float t, bool msac, int& inliers)
{
  const float t2 = t * t;
  float part[4] = {0, 0, 0, 0};
  int inl = 0, i = 0;
#if defined(__SSE2__)
  {
    const __m128 nx = _mm_set1_ps(nrm.x()), ny = _mm_set1_ps(nrm.y()), nz = _mm_set1_ps(nrm.z());
    const __m128 vd = _mm_set1_ps(dd), vt = _mm_set1_ps(msac ? t2 : t);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
    __m128 acc = _mm_setzero_ps();
    __m128i count = _mm_setzero_si128();
    for (; i + 4 <= s.n; i += 4) {
      const __m128 e =
        _mm_sub_ps(_mm_add_ps(_mm_mul_ps(nx, _mm_load_ps(s.x + i)),
                              _mm_add_ps(_mm_mul_ps(ny, _mm_load_ps(s.y + i)), _mm_mul_ps(nz, _mm_load_ps(s.z + i)))),
                   vd);
      const __m128 v = msac ? _mm_mul_ps(e, e) : _mm_and_ps(e, abs_mask);
      const __m128 in = _mm_cmplt_ps(v, vt);
      acc = _mm_add_ps(acc, msac ? _mm_min_ps(v, vt) : v); // min(v, t2) = v < t2 ? v : t2
      count = _mm_sub_epi32(count, _mm_castps_si128(in));  // a lane that holds is -1
    }
    _mm_storeu_ps(part, acc);
    alignas(16) std::int32_t c[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(c), count);
    inl = c[0] + c[1] + c[2] + c[3];
  }
#endif
  for (; i < s.n; ++i) {
    const float e = (nrm.x() * s.x[i] + (nrm.y() * s.y[i] + nrm.z() * s.z[i])) - dd;
    if (msac) {
      const float e2s = e * e;
      part[i & 3] += e2s < t2 ? e2s : t2;
      inl += e2s < t2;
    } else {
      const float a = std::abs(e);
      part[i & 3] += a;
      inl += a < t;
    }
  }
  inliers = inl;
  return (part[0] + part[1]) + (part[2] + part[3]);
}

CellResult
fitCell(const Eigen::Vector3f* pts, int n, const GridPlaneParams& p, std::uint64_t stream)
{
  CellResult r;
  std::uint64_t state = stream;
  auto next = [&state]() {
    state += 0x9E3779B97F4A7C15ULL;
    return mix64(state);
  };
  const float t = p.inlier_distance;
  // Hypotheses are scored on an evenly spaced subset of a large cell (the samples come from all its points).
  ScoreSet subset;
  subset.n = std::min(n, kScorePoints);
  Eigen::Vector3f ref = Eigen::Vector3f::Zero(); // the subset's mean: the inlier moments are summed about it
  for (int k = 0; k < subset.n; ++k) {
    const Eigen::Vector3f& q = pts[n > kScorePoints ? static_cast<std::int64_t>(k) * n / kScorePoints : k];
    subset.x[k] = q.x();
    subset.y[k] = q.y();
    subset.z[k] = q.z();
    ref += q;
  }
  ref /= static_cast<float>(subset.n);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3f best_n = Eigen::Vector3f::Zero();
  float best_d = 0;
  int iterations = p.ransac_iterations, done = 0, attempts = 0;
  const int max_attempts = 3 * p.ransac_iterations + 16;
  const double log_fail = p.ransac_confidence > 0 ? std::log(1.0 - std::min(p.ransac_confidence, 0.999999)) : 0.0;
  while (done < iterations && attempts < max_attempts) {
    ++attempts;
    const int i0 = static_cast<int>(next() % n), i1 = static_cast<int>(next() % n), i2 = static_cast<int>(next() % n);
    if (i0 == i1 || i1 == i2 || i0 == i2)
      continue;
    const Eigen::Vector3f e1 = pts[i1] - pts[i0], e2 = pts[i2] - pts[i0];
    Eigen::Vector3f nrm = e1.cross(e2);
    const float len = nrm.norm();
    // Collinear or duplicate samples: the triangle must have a real area relative to its edges.
    if (!(len > 1e-3f * std::max(e1.squaredNorm(), e2.squaredNorm())) || !(len > 1e-12f))
      continue;
    ++done;
    nrm /= len;
    const float dd = nrm.dot(pts[i0]);
    // Scored on at most kScorePoints evenly spaced points of the cell, in float (a cell's score needs no more).
    int inl = 0;
    const double score = scoreHypothesis(subset, nrm, dd, t, p.score == RansacScore::msac, inl);
    if (score < best) {
      best = score;
      best_n = nrm;
      best_d = dd;
      if (p.ransac_confidence > 0) {
        const double w = static_cast<double>(inl) / subset.n;
        const double w3 = w * w * w;
        if (w3 >= 1.0 - 1e-12) {
          iterations = done;
        } else if (w3 > 0) {
          const double need = log_fail / std::log(1.0 - w3);
          if (need < iterations)
            iterations = std::max(1, static_cast<int>(std::ceil(need)));
        }
      }
    }
  }
  if (done == 0)
    return r; // every sample degenerate: collinear or duplicate points
  const Moments m = bandMoments(pts, n, best_n, best_d, t, ref);
  r.inliers = static_cast<int>(m.n);
  if (r.inliers < 3)
    return r;
  r.fit = fitPca(m);
  // A cell whose inliers are (nearly) one scan line has no defined plane: the orientation around the line
  // would be noise. Require a real spread across the line and a clearly smallest direction.
  const float min_spread = std::max(0.5f * p.inlier_distance, 0.1f * p.cell_size);
  if (r.fit.ok && r.fit.eigenvalues[1] < min_spread * min_spread) {
    r.fit.ok = false;
    r.narrow = true;
  }
  if (r.fit.ok && r.fit.eigenvalues[0] > 0.25f * r.fit.eigenvalues[1])
    r.fit.ok = false;
  return r;
}

/** Range noise sigma of the sensor [m]: the median, over planar cells facing the viewpoint (incidence below
  * 60 deg), of 1.4826 x the median absolute residual of the cell's points to its plane, divided by the cosine
  * of the incidence angle (range noise acts along the ray). 0 when no cell qualifies. */
float
estimateNoise(const std::vector<CellResult>& cells, const std::vector<Eigen::Vector3f>& sorted,
              const std::vector<int>& start, const Eigen::Vector3f& viewpoint, int threads)
{
  (void)threads; // (without OpenMP)
  const int C = static_cast<int>(cells.size());
  std::vector<float> cell_sigma(C, -1.0f); // -1: the cell does not take part
#pragma omp parallel num_threads(threads)
  {
    std::vector<float> r, scratch;
#pragma omp for schedule(dynamic, 64)
    for (int c = 0; c < C; ++c) {
      const PlaneFit& f = cells[c].fit;
      if (!f.ok)
        continue;
      const Eigen::Vector3f ray = f.centroid - viewpoint;
      const float cos_incidence = std::abs(f.normal.dot(ray)) / std::max(1e-6f, ray.norm());
      if (cos_incidence < 0.5f)
        continue;
      r.clear();
      const int stride = (start[c + 1] - start[c] + 63) / 64; // 64 evenly spaced points are enough for a median
      for (int k = start[c]; k < start[c + 1]; k += stride)
        r.push_back(std::abs(f.normal.dot(sorted[k]) - f.d));
      cell_sigma[c] = 1.4826f * kthSmallest(r, r.size() / 2, scratch) / cos_incidence;
    }
  }
  std::vector<float> sigma;
  for (float v : cell_sigma)
    if (v >= 0)
      sigma.push_back(v);
  if (sigma.empty())
    return 0.0f;
  std::vector<float> scratch;
  return kthSmallest(sigma, sigma.size() / 2, scratch);
}

constexpr int kVoteSamples = 8; // visibility merge: points cast per cell near a gap

/** Cells binned by the direction of their ray (viewpoint to cell centroid) in 1-degree steps of azimuth and
  * elevation, so that the visibility test of a gap visits only the cells whose rays can cross it. */
class DirectionBins
{
public:
  static constexpr int kAz = 360, kEl = 180;
  static constexpr float kBin = static_cast<float>(M_PI) / kEl; // 1 deg
  static constexpr int kPad = 1;                                // bins added on every side of an interval

  DirectionBins(const std::vector<Eigen::Vector3f>& ends, const Eigen::Vector3f& viewpoint)
  {
    std::vector<int> bin(ends.size());
    start_.assign(kAz * kEl + 1, 0);
    for (std::size_t c = 0; c < ends.size(); ++c) {
      const Eigen::Vector3f d = ends[c] - viewpoint;
      bin[c] = azBin(std::atan2(d.y(), d.x())) * kEl + elBin(std::atan2(d.z(), std::hypot(d.x(), d.y())));
      ++start_[bin[c] + 1];
    }
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    cells_.resize(ends.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t c = 0; c < ends.size(); ++c)
      cells_[fill[bin[c]]++] = static_cast<int>(c);
  }

  /** The cells whose ray direction lies in the azimuth interval [az0, az1] (az1 - az0 < pi; any multiple of
    * 2 pi) and the elevation interval [el0, el1], padded by kPad bins, in bin order. */
  void collect(float az0, float az1, float el0, float el1, std::vector<int>& out) const
  {
    out.clear();
    const int a0 = static_cast<int>(std::floor(az0 / kBin)) - kPad,
              a1 = static_cast<int>(std::floor(az1 / kBin)) + kPad;
    const int e0 = std::max(0, elBin(el0) - kPad), e1 = std::min(kEl - 1, elBin(el1) + kPad);
    for (int a = a0; a <= a1; ++a) {
      const int az = ((a % kAz) + kAz) % kAz;
      out.insert(out.end(), cells_.begin() + start_[az * kEl + e0], cells_.begin() + start_[az * kEl + e1 + 1]);
    }
  }

  /** The cells whose ray direction has any azimuth and an elevation in [el0, el1], padded by kPad bins. */
  void collectElevations(float el0, float el1, std::vector<int>& out) const
  {
    out.clear();
    const int e0 = std::max(0, elBin(el0) - kPad), e1 = std::min(kEl - 1, elBin(el1) + kPad);
    for (int az = 0; az < kAz; ++az)
      out.insert(out.end(), cells_.begin() + start_[az * kEl + e0], cells_.begin() + start_[az * kEl + e1 + 1]);
  }

private:
  static int azBin(float az) // az in [-pi, pi]
  {
    const int a = static_cast<int>(std::floor(az / kBin));
    return ((a % kAz) + kAz) % kAz;
  }
  static int elBin(float el) // el in [-pi/2, pi/2]
  {
    return std::clamp(static_cast<int>(std::floor((el + 0.5f * static_cast<float>(M_PI)) / kBin)), 0, kEl - 1);
  }
  std::vector<int> start_, cells_;
};

// --- 2D helpers ------------------------------------------------------------------------------------------
float
cross2(const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b)
{
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/** A counter-clockwise convex polygon as half-planes (unit inward normal n, offset c: inside when
  * n.q >= c), with its bounding box for a cheap first test. The half-planes are stored by coordinate, padded to a
  * multiple of four with ones that hold everywhere (n = 0, c = -FLT_MAX), so that four are tested at once. */
struct ConvexPolygon
{
  std::vector<float> nx, ny, c;
  int edges = 0; // (the half-planes before the padding)
  Eigen::Vector2f lo = Eigen::Vector2f::Zero(), hi = Eigen::Vector2f::Zero();
  explicit ConvexPolygon(const std::vector<Eigen::Vector2f>& v)
  {
    if (v.size() < 3)
      return;
    lo = hi = v[0];
    for (std::size_t i = 0; i < v.size(); ++i) {
      lo = lo.cwiseMin(v[i]);
      hi = hi.cwiseMax(v[i]);
      const Eigen::Vector2f e = v[(i + 1) % v.size()] - v[i];
      const float len = e.norm();
      if (!(len > 0))
        continue;
      const Eigen::Vector2f n(-e.y() / len, e.x() / len);
      nx.push_back(n.x());
      ny.push_back(n.y());
      c.push_back(n.dot(v[i]));
    }
    edges = static_cast<int>(c.size());
    while (c.size() % 4 != 0) {
      nx.push_back(0.0f);
      ny.push_back(0.0f);
      c.push_back(-std::numeric_limits<float>::max());
    }
  }
};

/** q inside the polygon by at least margin (a negative margin grows the polygon). */
bool
insideConvex(const ConvexPolygon& poly, const Eigen::Vector2f& q, float margin)
{
  if (poly.edges < 3)
    return false;
  const float grow = std::max(0.0f, -margin);
  if (q.x() < poly.lo.x() - grow || q.y() < poly.lo.y() - grow || q.x() > poly.hi.x() + grow ||
      q.y() > poly.hi.y() + grow)
    return false;
  const std::size_t n = poly.c.size();
#if defined(__SSE2__)
  // (n.x q.x + n.y q.y) - c in every lane, as in the scalar loop
  const __m128 qx = _mm_set1_ps(q.x()), qy = _mm_set1_ps(q.y()), m = _mm_set1_ps(margin);
  for (std::size_t i = 0; i < n; i += 4) {
    const __m128 v =
      _mm_sub_ps(_mm_add_ps(_mm_mul_ps(_mm_loadu_ps(&poly.nx[i]), qx), _mm_mul_ps(_mm_loadu_ps(&poly.ny[i]), qy)),
                 _mm_loadu_ps(&poly.c[i]));
    if (_mm_movemask_ps(_mm_cmplt_ps(v, m)) != 0)
      return false;
  }
#else
  for (std::size_t i = 0; i < n; ++i)
    if (poly.nx[i] * q.x() + poly.ny[i] * q.y() - poly.c[i] < margin)
      return false;
#endif
  return true;
}

/** Boundary of the largest 4-connected set of occupied cells of a 2D grid, as a polygon of cell corners. */
std::vector<Eigen::Vector2f>
cellOutline(const std::vector<Eigen::Vector2f>& pts, float res)
{
  if (pts.empty())
    return {};
  Eigen::Vector2f lo = pts[0], hi = pts[0];
  for (const auto& q : pts) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const int W = static_cast<int>((hi.x() - lo.x()) / res) + 1, H = static_cast<int>((hi.y() - lo.y()) / res) + 1;
  if (static_cast<long long>(W) * H > 4000000)
    return {};
  std::vector<int> grid(static_cast<std::size_t>(W) * H, 0);
  for (const auto& q : pts) {
    const int x = std::min(W - 1, static_cast<int>((q.x() - lo.x()) / res));
    const int y = std::min(H - 1, static_cast<int>((q.y() - lo.y()) / res));
    grid[static_cast<std::size_t>(y) * W + x] = 1;
  }
  // Largest 4-connected component.
  std::vector<int> comp(grid.size(), -1);
  int best = -1;
  std::size_t best_size = 0;
  std::vector<int> stack;
  for (int start = 0, c = 0; start < W * H; ++start) {
    if (!grid[start] || comp[start] >= 0)
      continue;
    std::size_t size = 0;
    stack.assign(1, start);
    comp[start] = c;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      ++size;
      const int x = k % W, y = k / W;
      const int nb[4] = {x > 0 ? k - 1 : -1, x + 1 < W ? k + 1 : -1, y > 0 ? k - W : -1, y + 1 < H ? k + W : -1};
      for (int j : nb)
        if (j >= 0 && grid[j] && comp[j] < 0) {
          comp[j] = c;
          stack.push_back(j);
        }
    }
    if (size > best_size) {
      best_size = size;
      best = c;
    }
    ++c;
  }
  auto occ = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && comp[y * W + x] == best; };
  // Directed boundary edges, counter-clockwise around the component, keyed by their start corner.
  std::multimap<std::pair<int, int>, std::pair<int, int>> edges;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (!occ(x, y))
        continue;
      if (!occ(x, y - 1))
        edges.insert({{x, y}, {x + 1, y}});
      if (!occ(x + 1, y))
        edges.insert({{x + 1, y}, {x + 1, y + 1}});
      if (!occ(x, y + 1))
        edges.insert({{x + 1, y + 1}, {x, y + 1}});
      if (!occ(x - 1, y))
        edges.insert({{x, y + 1}, {x, y}});
    }
  // Chain the loop starting at the lowest corner (on the outer boundary).
  std::vector<std::pair<int, int>> loop;
  auto it = edges.begin();
  const std::pair<int, int> first = it->first;
  std::pair<int, int> cur = first;
  while (true) {
    auto e = edges.find(cur);
    if (e == edges.end())
      break;
    loop.push_back(cur);
    cur = e->second;
    edges.erase(e);
    if (cur == first)
      break;
  }
  std::vector<Eigen::Vector2f> poly;
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = loop[(i + n - 1) % n];
    const auto& b = loop[i];
    const auto& c = loop[(i + 1) % n];
    if ((b.first - a.first) * (c.second - b.second) - (b.second - a.second) * (c.first - b.first) != 0)
      poly.emplace_back(lo.x() + b.first * res, lo.y() + b.second * res); // keep corners only
  }
  return poly;
}

/** Bounds of a plane's inliers: in-plane rectangle, 3D box, sum of squared residuals. */
struct PlaneBounds
{
  Eigen::Vector2f lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  Eigen::Vector3f box_min = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), box_max = -box_min;
  double sq = 0;
};

/** The bounds of pl's inliers (positions into points) within max_dist of pl; the others are removed (the order of the
  * kept ones stays). Returns how many are kept, at the front of pl.inliers. Four inliers at a time with SSE2. */
std::size_t
planeBounds(const std::vector<Eigen::Vector3f>& points, float max_dist, Plane& pl, PlaneBounds& b)
{
  const Eigen::Vector3f nrm = pl.normal, u = pl.u, v = pl.v, cen = pl.centroid;
  const float d = pl.d;
  std::vector<int>& in = pl.inliers;
  std::size_t n_in = 0, j = 0;
  auto one = [&](int k) { // the scalar form of the loop below, in the same arithmetic
    const Eigen::Vector3f& x = points[k];
    const float e = (nrm.x() * x.x() + (nrm.y() * x.y() + nrm.z() * x.z())) - d;
    if (!(std::abs(e) <= max_dist))
      return;
    in[n_in++] = k;
    b.sq += static_cast<double>(e * e);
    const Eigen::Vector3f y = x - cen;
    const Eigen::Vector2f q(u.x() * y.x() + (u.y() * y.y() + u.z() * y.z()),
                            v.x() * y.x() + (v.y() * y.y() + v.z() * y.z()));
    b.lo = b.lo.cwiseMin(q);
    b.hi = b.hi.cwiseMax(q);
    b.box_min = b.box_min.cwiseMin(x);
    b.box_max = b.box_max.cwiseMax(x);
  };
#if defined(__SSE2__)
  {
    const std::size_t n_points = points.size();
    auto load = [&](int k) { // x y z and one float more, which is never read past the end of the array
      const float* f = points[k].data();
      return static_cast<std::size_t>(k) + 1 < n_points ? _mm_loadu_ps(f) : _mm_setr_ps(f[0], f[1], f[2], 0.0f);
    };
    const __m128 nx = _mm_set1_ps(nrm.x()), ny = _mm_set1_ps(nrm.y()), nz = _mm_set1_ps(nrm.z()), vd = _mm_set1_ps(d);
    const __m128 ux = _mm_set1_ps(u.x()), uy = _mm_set1_ps(u.y()), uz = _mm_set1_ps(u.z());
    const __m128 vx = _mm_set1_ps(v.x()), vy = _mm_set1_ps(v.y()), vz = _mm_set1_ps(v.z());
    const __m128 cx = _mm_set1_ps(cen.x()), cy = _mm_set1_ps(cen.y()), cz = _mm_set1_ps(cen.z());
    const __m128 lim = _mm_set1_ps(max_dist), abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
    const __m128 big = _mm_set1_ps(std::numeric_limits<float>::max()),
                 small = _mm_set1_ps(-std::numeric_limits<float>::max());
    __m128 lo_u = big, lo_v = big, hi_u = small, hi_v = small, lo_x = big, lo_y = big, lo_z = big, hi_x = small,
           hi_y = small, hi_z = small;
    __m128d sq = _mm_setzero_pd();
    auto pick = [](__m128 mask, __m128 a, __m128 other) {
      return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, other));
    };
    for (; j + 4 <= in.size(); j += 4) {
      __m128 x = load(in[j]), y = load(in[j + 1]), z = load(in[j + 2]), w = load(in[j + 3]);
      _MM_TRANSPOSE4_PS(x, y, z, w); // now x, y, z hold one coordinate of the four points
      const __m128 e = _mm_sub_ps(_mm_add_ps(_mm_mul_ps(nx, x), _mm_add_ps(_mm_mul_ps(ny, y), _mm_mul_ps(nz, z))), vd);
      const __m128 ok = _mm_cmple_ps(_mm_and_ps(e, abs_mask), lim);
      const int mask = _mm_movemask_ps(ok);
      if (mask != 0xF) { // rare: some are dropped; compact these four on their own
        for (int t = 0; t < 4; ++t)
          if ((mask >> t) & 1)
            in[n_in++] = in[j + t];
      } else {
        if (n_in != j)
          for (int t = 0; t < 4; ++t)
            in[n_in + t] = in[j + t];
        n_in += 4;
      }
      const __m128 e2 = _mm_and_ps(ok, _mm_mul_ps(e, e));
      sq = _mm_add_pd(sq, _mm_add_pd(_mm_cvtps_pd(e2), _mm_cvtps_pd(_mm_movehl_ps(e2, e2))));
      const __m128 dx = _mm_sub_ps(x, cx), dy = _mm_sub_ps(y, cy), dz = _mm_sub_ps(z, cz);
      const __m128 qu = _mm_add_ps(_mm_mul_ps(ux, dx), _mm_add_ps(_mm_mul_ps(uy, dy), _mm_mul_ps(uz, dz)));
      const __m128 qv = _mm_add_ps(_mm_mul_ps(vx, dx), _mm_add_ps(_mm_mul_ps(vy, dy), _mm_mul_ps(vz, dz)));
      lo_u = _mm_min_ps(lo_u, pick(ok, qu, big));
      hi_u = _mm_max_ps(hi_u, pick(ok, qu, small));
      lo_v = _mm_min_ps(lo_v, pick(ok, qv, big));
      hi_v = _mm_max_ps(hi_v, pick(ok, qv, small));
      lo_x = _mm_min_ps(lo_x, pick(ok, x, big));
      hi_x = _mm_max_ps(hi_x, pick(ok, x, small));
      lo_y = _mm_min_ps(lo_y, pick(ok, y, big));
      hi_y = _mm_max_ps(hi_y, pick(ok, y, small));
      lo_z = _mm_min_ps(lo_z, pick(ok, z, big));
      hi_z = _mm_max_ps(hi_z, pick(ok, z, small));
    }
    auto hmin = [](__m128 a) {
      alignas(16) float l[4];
      _mm_store_ps(l, a);
      return std::min(std::min(l[0], l[1]), std::min(l[2], l[3]));
    };
    auto hmax = [](__m128 a) {
      alignas(16) float l[4];
      _mm_store_ps(l, a);
      return std::max(std::max(l[0], l[1]), std::max(l[2], l[3]));
    };
    b.lo = Eigen::Vector2f(hmin(lo_u), hmin(lo_v));
    b.hi = Eigen::Vector2f(hmax(hi_u), hmax(hi_v));
    b.box_min = Eigen::Vector3f(hmin(lo_x), hmin(lo_y), hmin(lo_z));
    b.box_max = Eigen::Vector3f(hmax(hi_x), hmax(hi_y), hmax(hi_z));
    alignas(16) double s2[2];
    _mm_store_pd(s2, sq);
    b.sq = s2[0] + s2[1];
  }
#endif
  for (; j < in.size(); ++j)
    one(in[j]);
  return n_in;
}

} // namespace

std::vector<Eigen::Vector2f>
convexHull2D(std::vector<Eigen::Vector2f> pts)
{
  std::sort(pts.begin(), pts.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3)
    return pts;
  std::vector<Eigen::Vector2f> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0)
      --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], pts[i - 1]) <= 0)
      --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/** One stream of points being keyed: its own cells (numbered in the order of first appearance in it) and counts. */
struct GridCells::Stream
{
  Stream(float cell_size, std::size_t expected)
    : inv(1.0f / cell_size), map(expected / 32 + 16) // grows as needed; small enough to stay in cache
  {}
  void assign(const Eigen::Vector3f* points, int n, int* cell);

  float inv;
  CellMap map;
  std::vector<std::uint64_t> keys;
  std::vector<int> count; // points per cell (counted in runs of one cell); in order(): first position
  int outside = 0;        // points outside the key range
  std::uint64_t last_key = ~std::uint64_t(0);
  int last_cell = -1, run_length = 0; // the run of consecutive points in one cell
  int last_x = 0, last_y = 0, last_z = 0;
  bool has_last = false; // last_x.. hold the cell of the point before (a valid one)
};

void
GridCells::Stream::assign(const Eigen::Vector3f* points, int n, int* cell)
{
  // One point: its cell from its integer cell coordinates (valid: within 2^20 cells of the origin); a valid one
  // becomes the point before the next.
  auto keyPoint = [&](int i, bool valid, std::int64_t kx, std::int64_t ky, std::int64_t kz) {
    if (!valid) {
      cell[i] = -1;
      ++outside;
      return;
    }
    last_x = static_cast<int>(kx);
    last_y = static_cast<int>(ky);
    last_z = static_cast<int>(kz);
    has_last = true;
    const std::uint64_t key = packKey(kx, ky, kz);
    if (key != last_key) { // consecutive points of a scan line mostly share a cell
      if (last_cell >= 0)
        count[last_cell] += run_length;
      run_length = 0;
      const int next = static_cast<int>(keys.size());
      last_cell = map.findOrInsert(key, next);
      if (last_cell == next) {
        keys.push_back(key);
        count.push_back(0);
      }
      last_key = key;
    }
    ++run_length;
    cell[i] = last_cell;
  };
  int i = 0;
#if defined(__SSE2__)
  {
    // Four points at a time: their cell coordinates in SSE lanes (floor as truncation corrected by one below
    // zero, as floorToInt). When all four are valid and in the cell of the point before, they only extend the run.
    const float* f = n > 0 ? points[0].data() : nullptr;
    const __m128 vinv = _mm_set1_ps(inv), lim = _mm_set1_ps(kKeyLimit);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
    auto cellOf = [](__m128 g) {
      const __m128i t = _mm_cvttps_epi32(g);
      return _mm_add_epi32(t, _mm_castps_si128(_mm_cmplt_ps(g, _mm_cvtepi32_ps(t)))); // -1 where truncation rounded up
    };
    // The cell coordinates of the point before each lane: lanes shifted up by one, the last point in lane 0.
    auto before = [](__m128i k, int prev) { return _mm_or_si128(_mm_slli_si128(k, 4), _mm_cvtsi32_si128(prev)); };
    for (; i + 4 <= n; i += 4) {
      __m128 gx, gy, gz;
      loadFour(f + 3 * i, gx, gy, gz);
      gx = _mm_mul_ps(gx, vinv);
      gy = _mm_mul_ps(gy, vinv);
      gz = _mm_mul_ps(gz, vinv);
      const __m128 ok =
        _mm_and_ps(_mm_and_ps(_mm_cmplt_ps(_mm_and_ps(gx, abs_mask), lim), _mm_cmplt_ps(_mm_and_ps(gy, abs_mask), lim)),
                   _mm_cmplt_ps(_mm_and_ps(gz, abs_mask), lim));
      const __m128i kx = cellOf(gx), ky = cellOf(gy), kz = cellOf(gz);
      const __m128i same =
        _mm_and_si128(_mm_and_si128(_mm_cmpeq_epi32(kx, before(kx, last_x)), _mm_cmpeq_epi32(ky, before(ky, last_y))),
                      _mm_cmpeq_epi32(kz, before(kz, last_z)));
      const int valid = _mm_movemask_ps(ok);
      // Lane 0 compares with the point before the four, which must be a valid one.
      const int unchanged = _mm_movemask_ps(_mm_castsi128_ps(same)) & valid & (has_last ? 0xF : 0xE);
      if (unchanged == 0xF) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(cell + i), _mm_set1_epi32(last_cell));
        run_length += 4;
        continue;
      }
      alignas(16) std::int32_t cx[4], cy[4], cz[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(cx), kx);
      _mm_store_si128(reinterpret_cast<__m128i*>(cy), ky);
      _mm_store_si128(reinterpret_cast<__m128i*>(cz), kz);
      for (int k = 0; k < 4; ++k) {
        if ((unchanged >> k) & 1) { // in the cell of the (valid) point before it
          ++run_length;
          cell[i + k] = last_cell;
          continue;
        }
        keyPoint(i + k, (valid >> k) & 1, cx[k], cy[k], cz[k]);
      }
    }
  }
#endif
  for (; i < n; ++i) {
    const float gx = points[i].x() * inv, gy = points[i].y() * inv, gz = points[i].z() * inv;
    const bool valid = std::abs(gx) < kKeyLimit && std::abs(gy) < kKeyLimit && std::abs(gz) < kKeyLimit;
    keyPoint(i, valid, valid ? floorToInt(gx) : 0, valid ? floorToInt(gy) : 0, valid ? floorToInt(gz) : 0);
  }
}

GridCells::GridCells(float cell_size, std::size_t expected_points, int streams) : cell_size_(cell_size)
{
  if (streams < 1)
    throw std::invalid_argument("GridCells: streams must be >= 1, got " + std::to_string(streams));
  for (int j = 0; j < streams; ++j)
    streams_.push_back(std::make_unique<Stream>(cell_size, expected_points / static_cast<std::size_t>(streams)));
}

GridCells::~GridCells() = default;

void
GridCells::assign(int stream, const Eigen::Vector3f* points, int n, int* cell)
{
  if (ordered_ || stream < 0 || stream >= static_cast<int>(streams_.size()))
    throw std::logic_error("GridCells::assign: no stream " + std::to_string(stream) + " (or already ordered)");
  streams_[static_cast<std::size_t>(stream)]->assign(points, n, cell);
}

void
GridCells::order(int* cell, const std::vector<int>& begin, int threads)
{
  const int S = static_cast<int>(streams_.size());
  if (ordered_ || static_cast<int>(begin.size()) != S + 1)
    throw std::logic_error("GridCells::order: needs the begin of every stream and its end, once");
  ordered_ = true;
  (void)threads;
  for (auto& st : streams_)
    if (st->last_cell >= 0)
      st->count[st->last_cell] += st->run_length;
  // Global numbers: the first stream's cells keep theirs, the others' new cells follow in stream order.
  CellMap& map = streams_[0]->map; // (needed only to join the streams; freed with them below)
  keys_ = std::move(streams_[0]->keys);
  std::vector<std::vector<int>> global(S); // cell number of every cell of stream j (j > 0)
  for (int j = 1; j < S; ++j) {
    const Stream& st = *streams_[j];
    global[j].resize(st.keys.size());
    for (std::size_t l = 0; l < st.keys.size(); ++l) {
      const int next = size();
      global[j][l] = map.findOrInsert(st.keys[l], next);
      if (global[j][l] == next)
        keys_.push_back(st.keys[l]);
    }
  }
  auto globalOf = [&](int j, std::size_t l) { return j == 0 ? static_cast<int>(l) : global[j][l]; };
  const int C = size();
  start_.assign(static_cast<std::size_t>(C) + 1, 0);
  for (int j = 0; j < S; ++j)
    for (std::size_t l = 0; l < streams_[j]->count.size(); ++l)
      start_[globalOf(j, l) + 1] += streams_[j]->count[l];
  std::partial_sum(start_.begin(), start_.end(), start_.begin());
  // Counting sort: the first position of each stream's points in each cell, then of its points outside the range.
  std::vector<int> fill(start_.begin(), start_.end() - 1), tail(S);
  int outside = start_[C];
  for (int j = 0; j < S; ++j) {
    Stream& st = *streams_[j];
    for (std::size_t l = 0; l < st.count.size(); ++l) {
      int& f = fill[globalOf(j, l)];
      const int n = st.count[l];
      st.count[l] = f;
      f += n;
    }
    tail[j] = outside;
    outside += st.outside;
  }
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int j = 0; j < S; ++j) {
    std::vector<int>& next = streams_[j]->count;
    int t = tail[j];
    for (int i = begin[j]; i < begin[j + 1]; ++i)
      cell[i] = cell[i] >= 0 ? next[cell[i]]++ : t++;
  }
  streams_.clear();
}

void
collectInliers(const int* label, std::size_t n, std::vector<Plane>& planes, int threads)
{
  (void)threads; // (without OpenMP)
  // Blocks of a fixed length (not one per thread) are counted in parallel; then every block writes its points at
  // its offsets in each plane: ascending, as one pass would give them.
  constexpr std::size_t kBlock = std::size_t(1) << 16;
  const int B = static_cast<int>(std::max<std::size_t>(1, (n + kBlock - 1) / kBlock));
  const std::size_t P = planes.size();
  std::vector<std::size_t> at(static_cast<std::size_t>(B) * P, 0); // per block and plane: count, then offset
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int b = 0; b < B; ++b) {
    // Counted at label + 1 (slot 0: no plane), without a branch, in four rows by i mod 4 (a run of one label
    // would otherwise make every increment wait for the one before).
    const std::size_t W = P + 1;
    std::vector<std::size_t> rows(4 * W, 0); // (local: neighbouring blocks' rows share cache lines)
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i)
      ++rows[(i & 3) * W + static_cast<std::size_t>(label[i] + 1)];
    for (std::size_t l = 0; l < P; ++l)
      at[b * P + l] = rows[l + 1] + rows[W + l + 1] + rows[2 * W + l + 1] + rows[3 * W + l + 1];
  }
  for (std::size_t l = 0; l < P; ++l) {
    std::size_t total = 0;
    for (int b = 0; b < B; ++b) {
      std::size_t& v = at[static_cast<std::size_t>(b) * P + l];
      const std::size_t c = v;
      v = total;
      total += c;
    }
    planes[l].inliers.resize(total);
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int b = 0; b < B; ++b) {
    // Where the next point of label l goes, at l + 1; the points of no plane are all written to one scratch slot.
    pcl::index_t scratch = 0;
    std::vector<pcl::index_t*> next(P + 1, &scratch);
    for (std::size_t l = 0; l < P; ++l)
      next[l + 1] = planes[l].inliers.data() + at[static_cast<std::size_t>(b) * P + l];
    // The pointer of the current run's label stays in a register until the label changes.
    int run = -1;
    pcl::index_t* at_run = next[0];
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const int l = label[i];
      if (l != run) {
        next[static_cast<std::size_t>(run + 1)] = at_run;
        run = l;
        at_run = next[static_cast<std::size_t>(l + 1)];
      }
      *at_run = static_cast<pcl::index_t>(i);
      at_run += l >= 0;
    }
  }
}

void
extractGridPlanes(const std::vector<Eigen::Vector3f>& points, const GridCells& grid, const Eigen::Vector3f& viewpoint,
                  const GridPlaneParams& params, std::vector<Plane>& planes, GridPlaneTiming* timing,
                  GridPlaneStats* stats, GridPlaneWorkspace* workspace)
{
  const auto t_start = Clock::now();
  GridPlaneParams p = params;    // the distance thresholds may be widened to the measured noise (step 2)
  p.cell_size = grid.cellSize(); // the cells are the grid's
  GridPlaneTiming tm;
  GridPlaneStats st;
  planes.clear();
  const int N = static_cast<int>(points.size());
  st.points = points.size();
#ifdef _OPENMP
  const int threads = p.threads > 0 ? p.threads : omp_get_max_threads();
#else
  const int threads = 1;
#endif

  // 1. Grid: the caller has grouped the points by cell (GridCells).
  auto t0 = Clock::now();
  const CellBricks bricks(grid.keys());
  const std::vector<std::uint64_t>& cell_key = grid.keys();
  const std::vector<int>& start = grid.start();
  const int C = grid.size();
  st.cells = C;
  GridPlaneWorkspace local_ws;
  GridPlaneWorkspace& ws = workspace ? *workspace : local_ws;
  ws.cell_of.resize(N);
  const std::vector<Eigen::Vector3f>& sorted = points; // points in cell order from here on
  tm.grid = msSince(t0);

  // 2. RANSAC + PCA per cell, in parallel; each cell draws from its own stream (seed, key).
  t0 = Clock::now();
  std::vector<CellResult> cells(C);
  auto fitCells = [&]() {
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (int c = 0; c < C; ++c) {
      const int n = start[c + 1] - start[c];
      cells[c] = CellResult{};
      if (n < p.min_points_per_cell)
        continue;
      cells[c] = fitCell(sorted.data() + start[c], n, p, mix64(p.seed ^ mix64(cell_key[c] + 0x632BE59BD9B4E019ULL)));
    }
  };
  fitCells();
  // Noise adaptation: the sensor's range noise, measured on the cells (robust to cells holding a second
  // surface). When the thresholds are too tight for it, widen them and fit the cells again.
  st.noise_sigma = estimateNoise(cells, sorted, start, viewpoint, threads);
  if (p.adaptive_noise_factor > 0 && p.adaptive_noise_factor * st.noise_sigma > p.inlier_distance) {
    const float widen = std::min(p.adaptive_noise_factor * st.noise_sigma, 0.5f * p.cell_size) / p.inlier_distance;
    if (widen > 1) {
      // merge_distance stays: it is compared with cell and region centroids, whose noise falls with the
      // square root of their point counts (widening it let a wall absorb a door recessed 15 cm behind it).
      p.inlier_distance *= widen;
      p.merge_angle_deg = std::max(p.merge_angle_deg, std::min(30.0f, p.merge_angle_deg * std::sqrt(widen)));
      fitCells();
    }
  }
  // Cell planes from the points the measured noise explains: the inlier band of a cell also holds the strips of
  // the surfaces that meet its plane at an edge (the wall behind a door jamb, the door in front of it, up to
  // inlier_distance deep), and they tilt a narrow surface's plane by many degrees. Refit each cell's plane from
  // the points within fit_noise_factor sigma of it until that set no longer changes (the strips shrink as the
  // plane straightens); inlier_distance keeps deciding membership everywhere else.
  const float fit_band =
    std::min(p.inlier_distance, std::max(0.1f * p.inlier_distance, p.fit_noise_factor * st.noise_sigma));
  if (p.fit_noise_factor > 0 && st.noise_sigma > 0 && fit_band < p.inlier_distance) {
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (int c = 0; c < C; ++c) {
      PlaneFit& f = cells[c].fit;
      double last = -1;
      const Eigen::Vector3f* pts = sorted.data() + start[c];
      const int n = start[c + 1] - start[c];
      for (int it = 0; f.ok && it < 4; ++it) {
        // Converged when the set keeps its size: counting it is cheaper than summing it.
        if (it > 0 && bandCount(pts, n, f.normal, f.d, fit_band, f.centroid) == last)
          break;
        const Moments m = bandMoments(pts, n, f.normal, f.d, fit_band, f.centroid);
        if (m.n == last)
          break; // converged (as counted)
        const PlaneFit g = fitPca(m);
        if (!g.ok)
          break; // too few points explained by the noise: keep the plane of the full band
        f = g;
        last = m.n;
      }
    }
  }
  // Cells too narrow for a plane of their own (one scan line; the dense blob where the scan lines converge, at
  // the wall that the scanner's tilt axis meets): across their major axis the points spread no more than the
  // noise. Their plane is the one their neighbourhood defines: RANSAC + PCA over the points of the cell and its
  // 26 neighbours, kept when that plane passes the planarity test there and holds most of the cell's points.
  if (p.fit_narrow_cells && st.noise_sigma > 0) {
    // The neighbourhood's plane must explain the cell's points as well as the noise does (mean squared distance
    // below twice sigma^2): not a surface next to them within the inlier band (the wall beside a door jamb).
    constexpr float kNarrowResidual = 2.0f;
    constexpr int kNarrowPoints = 256;
    const float noise2 = st.noise_sigma * st.noise_sigma;
    const float sin_merge = std::sin(p.merge_angle_deg * static_cast<float>(M_PI) / 180.0f);
    std::vector<int> narrow;
    for (int c = 0; c < C; ++c)
      if (cells[c].narrow && cells[c].inliers >= p.min_points_per_cell)
        narrow.push_back(c);
    std::vector<CellResult> wide(narrow.size());
#pragma omp parallel num_threads(threads)
    {
      std::vector<Eigen::Vector3f> nbh;
#pragma omp for schedule(dynamic, 4)
      for (std::size_t j = 0; j < narrow.size(); ++j) {
        const int c = narrow[j];
        int nbs[27], total = 0;
        const int count = bricks.neighbourhood(cell_key[c], nbs);
        for (int q = 0; q < count; ++q)
          total += start[nbs[q] + 1] - start[nbs[q]];
        // Evenly spaced points of the neighbourhood, at most about kNarrowPoints: enough for its plane.
        const int stride = std::max(1, total / kNarrowPoints);
        nbh.clear();
        for (int q = 0, at = 0; q < count; ++q) { // (at: the points of the cells before; every stride-th of all)
          const int first = start[nbs[q]], end = start[nbs[q] + 1];
          for (int i = first + (stride - at % stride) % stride; i < end; i += stride)
            nbh.push_back(sorted[i]);
          at += end - first;
        }
        const CellResult u = fitCell(nbh.data(), static_cast<int>(nbh.size()), p,
                                     mix64(p.seed ^ mix64(cell_key[c] + 0x2545F4914F6CDD1DULL)));
        // A cell that is a line (longer than twice the noise) must lie in the plane: a line that leaves it is a
        // scan line on another surface (across a door jamb next to the door).
        const PlaneFit& own = cells[c].fit;
        if (!u.fit.ok || (own.eigenvalues[2] > 4 * noise2 && std::abs(u.fit.normal.dot(own.major)) > sin_merge))
          continue;
        const int n = start[c + 1] - start[c];
        float e2 = 0;
        const Moments m =
          bandMoments(sorted.data() + start[c], n, u.fit.normal, u.fit.d, p.inlier_distance, u.fit.centroid, &e2);
        if (2 * m.n < n || m.n < p.min_points_per_cell || e2 > kNarrowResidual * noise2 * m.n)
          continue;
        wide[j].fit = u.fit; // the neighbourhood's orientation and spread, at the cell's own inliers
        wide[j].fit.centroid = (m.s / m.n).cast<float>();
        wide[j].fit.d = wide[j].fit.normal.dot(wide[j].fit.centroid);
        wide[j].inliers = static_cast<int>(m.n);
      }
    }
    for (std::size_t j = 0; j < narrow.size(); ++j)
      if (wide[j].fit.ok)
        cells[narrow[j]] = wide[j];
  }
  st.inlier_distance = p.inlier_distance;
  st.merge_distance = p.merge_distance;
  st.merge_angle_deg = p.merge_angle_deg;
  for (const auto& c : cells)
    st.planar_cells += c.fit.ok ? 1 : 0;
  tm.ransac = msSince(t0);

  // 3. Region growing over the 26-neighbourhood, seeds in order of planarity.
  t0 = Clock::now();
  const float cos_merge = std::cos(p.merge_angle_deg * static_cast<float>(M_PI) / 180.0f);
  // By curvature, ties by key (a strict order: any sort gives it), computed once per cell rather than per comparison.
  std::vector<int> seeds;
  {
    struct Seed
    {
      float curvature;
      std::uint64_t key;
      int cell;
      bool operator<(const Seed& o) const
      {
        return curvature < o.curvature || (curvature == o.curvature && key < o.key);
      }
    };
    std::vector<Seed> ranked; // (freed before the growing: 24 bytes per planar cell)
    ranked.reserve(static_cast<std::size_t>(
      std::count_if(cells.begin(), cells.end(), [](const CellResult& r) { return r.fit.ok; })));
    for (int c = 0; c < C; ++c)
      if (cells[c].fit.ok) {
        const auto& e = cells[c].fit.eigenvalues;
        ranked.push_back(Seed{e[0] / std::max(1e-20f, e.sum()), cell_key[c], c});
      }
    std::sort(ranked.begin(), ranked.end());
    seeds.resize(ranked.size());
    for (std::size_t j = 0; j < ranked.size(); ++j)
      seeds[j] = ranked[j].cell;
  }
  std::vector<int> region_of(C, -1);
  std::vector<std::vector<int>> region_cells;
  std::vector<int> queue;
  for (int s : seeds) {
    if (region_of[s] >= 0)
      continue;
    const int r = static_cast<int>(region_cells.size());
    region_cells.emplace_back();
    PlaneFit plane = cells[s].fit;
    // The growing region's plane is refitted from its cells' centroids (weighted by inlier count): cheap,
    // and enough to keep a long region from drifting along a slowly curving surface.
    Moments m;
    auto addCell = [&](int c) {
      region_of[c] = r;
      region_cells[r].push_back(c);
      m.add(cells[c].fit.centroid.cast<double>(), cells[c].inliers);
    };
    addCell(s);
    queue.assign(1, s);
    std::size_t refit_at = 4;
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      int nbs[27];
      const int count = bricks.neighbourhood(cell_key[queue[qi]], nbs); // (the cell itself is in a region)
      for (int q = 0; q < count; ++q) {
        const int nb = nbs[q];
        if (region_of[nb] >= 0 || !cells[nb].fit.ok)
          continue;
        const PlaneFit& f = cells[nb].fit;
        if (std::abs(f.normal.dot(plane.normal)) < cos_merge ||
            std::abs(plane.normal.dot(f.centroid) - plane.d) > p.merge_distance)
          continue;
        addCell(nb);
        queue.push_back(nb);
      }
      if (region_cells[r].size() >= refit_at) {
        // Refit the region plane from its cells' centroids once it has grown enough (and is not a line).
        const PlaneFit g = fitPca(m);
        if (g.ok && std::abs(g.normal.dot(plane.normal)) > cos_merge)
          plane = g;
        refit_at = region_cells[r].size() * 2;
      }
    }
  }
  st.regions = region_cells.size();
  tm.grow = msSince(t0);

  // Small regions are removed only after the visibility merge (step 6): a wall seen in pieces around a
  // cupboard may consist of pieces that are each smaller than min_cells.
  t0 = Clock::now();
  const int R = static_cast<int>(region_cells.size());
  // Region planes from the inliers of their cells (PCA over all their points, from the cells' moments).
  std::vector<PlaneFit> rplane(R);
  for (int i = 0; i < R; ++i) {
    Moments m;
    for (int c : region_cells[i])
      m.add(cellMoments(cells[c]));
    rplane[i] = fitPca(m);
  }
  if (p.refine) // the cell planes are used up (without refinement the labels still come from them)
    std::vector<CellResult>().swap(cells);

  // 5. Refinement: each point of a region cell or of a cell bordering a region goes to the nearest plane
  //    among the regions of its cell and its neighbours, when within inlier_distance. Without refinement a
  //    point belongs to its cell's region when it is an inlier of the cell's plane.
  //    With refine_passes > 1 the region planes are refitted between passes from their unambiguous points and
  //    the points labelled again (see below).
  std::vector<int>& label = ws.cell_of;  // region of every point by its position (in the memory of pos)
  std::vector<Moments> rm(R), rm_all(R); // per region: its unambiguous points, all its points (last pass)
  std::vector<std::vector<Eigen::Vector3f>> rsamples(R);
  std::vector<std::vector<int>> rsupport(R);
  // A label with kAmbiguous set: a second region's plane lies within inlier_distance of the point too.
  constexpr int kAmbiguous = 1 << 30;
  const int passes = p.refine ? p.refine_passes : 1;
  // The regions of every cell and its neighbours, ascending, found once for all passes.
  std::vector<int> near_start(1, 0), near;
  if (p.refine) {
    // In parallel blocks of cells, each listed on its own and appended in block order.
    constexpr int kNearBlock = 2048;
    const int blocks = (C + kNearBlock - 1) / kNearBlock;
    std::vector<std::vector<int>> block_near(blocks), block_count(blocks);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int b = 0; b < blocks; ++b) {
      std::vector<int>& out = block_near[b];
      for (int c = b * kNearBlock; c < std::min(C, (b + 1) * kNearBlock); ++c) {
        const std::size_t first = out.size();
        int nbs[27];
        const int count = bricks.neighbourhood(cell_key[c], nbs);
        for (int q = 0; q < count; ++q) {
          const int r = region_of[nbs[q]];
          if (r >= 0 && std::find(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), r) == out.end())
            out.push_back(r);
        }
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
        block_count[b].push_back(static_cast<int>(out.size() - first));
      }
    }
    near_start.reserve(C + 1);
    for (int b = 0; b < blocks; ++b) {
      near.insert(near.end(), block_near[b].begin(), block_near[b].end());
      for (int n : block_count[b])
        near_start.push_back(near_start.back() + n);
    }
  }
  // Cells with one candidate region: its index in near (-1 for the others). Their moments and gains are summed
  // straight from the points within inlier_distance of it, without labels.
  std::vector<int> one_slot(C, -1);
  // Per cell and candidate region (indexed like near): what the region's plane saves the points it takes there,
  // sum of min(next plane's distance, inlier_distance)^2 - own distance^2.
  const float t2 = p.inlier_distance * p.inlier_distance;
  std::vector<float> gain(near.size());
  std::vector<int> alias(R); // the region that took over a region's cells (itself when none did)
  std::iota(alias.begin(), alias.end(), 0);
  // The weak regions of the last pass (see below) give their cells to a coplanar region or are dropped; returns
  // how many there were.
  // The candidate regions of cell c for its points, into cand (their indices in near into slot): distinct after
  // absorption, with a plane, and within reach of the cell. A plane farther than inlier_distance from the whole
  // cell (a cube) cannot take any of its points, nor change any point's gain or vote below: its distance counts as
  // inlier_distance either way. Returns how many.
  auto candidatesOf = [&](int c, int* cand, int* slot) {
    const Eigen::Vector3f centre =
      (unpackKey(cell_key[c]).cast<float>() + Eigen::Vector3f::Constant(0.5f)) * p.cell_size;
    int nc = 0;
    for (int j = near_start[c]; j < near_start[c + 1]; ++j) {
      const int r = alias[near[j]];
      const PlaneFit& f = rplane[r];
      if (f.ok && std::find(cand, cand + nc, r) == cand + nc &&
          std::abs(f.normal.dot(centre) - f.d) <=
            p.inlier_distance + 0.5f * p.cell_size * f.normal.cwiseAbs().sum() * 1.001f + 1e-4f) {
        slot[nc] = j;
        cand[nc++] = r;
      }
    }
    return nc;
  };
  auto absorbWeakRegions = [&]() {
    std::vector<double> saved(R, 0.0);
    for (std::size_t j = 0; j < near.size(); ++j)
      saved[alias[near[j]]] += gain[j];
    const double min_gain = static_cast<double>(p.min_plane_gain) * st.noise_sigma * st.noise_sigma;
    std::vector<char> weak(R, 0);
    int n_weak = 0;
    for (int i = 0; i < R; ++i) {
      weak[i] = rplane[i].ok && rm_all[i].n > 0 && saved[i] < min_gain * rm_all[i].n;
      n_weak += weak[i];
    }
    if (n_weak == 0)
      return 0;
    // Votes for the heir: the nearest other (not weak) plane within inlier_distance of each ambiguous point of a
    // weak region (its other points have none).
    std::map<std::pair<int, int>, int> votes;
    for (int c = 0; c < C; ++c) {
      int cand[27], slot[27];
      const int nc = candidatesOf(c, cand, slot);
      if (nc < 2 || std::none_of(cand, cand + nc, [&](int r) { return weak[r] != 0; }))
        continue; // (labels of a cell with one candidate are never ambiguous)
      for (int k2 = start[c]; k2 < start[c + 1]; ++k2) {
        const int l = label[k2];
        if (l < 0 || !(l & kAmbiguous) || !weak[l & ~kAmbiguous])
          continue;
        float best = p.inlier_distance;
        int who = -1;
        for (int j = 0; j < nc; ++j) {
          const PlaneFit& f = rplane[cand[j]];
          const float e = std::abs(f.normal.dot(sorted[k2]) - f.d);
          if (!weak[cand[j]] && e < best) {
            best = e;
            who = cand[j];
          }
        }
        if (who >= 0)
          ++votes[{l & ~kAmbiguous, who}];
      }
    }
    std::vector<int> heir(R, -1), heir_votes(R, 0);
    for (const auto& [pair, n] : votes) // in key order: ties go to the lower region
      if (n > heir_votes[pair.first]) {
        heir[pair.first] = pair.second;
        heir_votes[pair.first] = n;
      }
    for (int i = 0; i < R; ++i) {
      if (!weak[i])
        continue;
      const PlaneFit& f = rplane[i];
      const int h = heir[i];
      if (h >= 0 && std::abs(rplane[h].normal.dot(f.normal)) >= cos_merge &&
          std::abs(rplane[h].normal.dot(f.centroid) - rplane[h].d) <= p.inlier_distance)
        alias[i] = h; // coplanar: a piece of the heir's surface
      rplane[i].ok = false;
    }
    for (int i = 0; i < R; ++i) {
      int a = i;
      while (alias[a] != a)
        a = alias[a];
      alias[i] = a;
    }
    return n_weak;
  };
  // The points of one region in one cell: the unambiguous ones, and the others.
  struct CellPart
  {
    int region;
    Moments clear, ambiguous;
  };
  constexpr int kPartBlock = 512;
  std::vector<std::vector<CellPart>> parts[2] = {std::vector<std::vector<CellPart>>(std::min(C, kPartBlock)),
                                                 std::vector<std::vector<CellPart>>(std::min(C, kPartBlock))};
  for (int pass = 0; pass < passes; ++pass) {
    const bool last_pass = pass + 1 == passes;
    label.assign(N, -1);
    std::fill(gain.begin(), gain.end(), 0.0f);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (int c = 0; c < C; ++c) {
      one_slot[c] = -1;
      if (p.refine) {
        int cand[27], slot[27]; // slot: where a candidate's gain is kept
        const int nc = candidatesOf(c, cand, slot);
        if (nc == 1) {
          // The common case: a cell inside a region (no point can be ambiguous). Its moments and gain are summed
          // below, and in the last pass its labels are written by that sum.
          one_slot[c] = slot[0];
        } else if (nc > 1) {
          Eigen::Vector4f pc[27]; // (normal, d) of the candidates
          for (int j = 0; j < nc; ++j)
            pc[j] << rplane[cand[j]].normal, rplane[cand[j]].d;
          // The label and gain of point k2 from its nearest and second nearest candidate.
          auto take = [&](int k2, float best, float second, int who_j) {
            const int who = who_j >= 0 ? cand[who_j] : -1;
            label[k2] = who >= 0 && second < p.inlier_distance ? who | kAmbiguous : who;
            if (who >= 0)
              gain[slot[who_j]] += second * second - best * best;
          };
          int k2 = start[c];
#if defined(__SSE2__)
          {
            // Four points at a time. Eigen's 4-vector dot product (SSE) adds as (a0 + a2) + (a1 + a3): with
            // x = (x, y, z, -1) that is (n0 x + n2 z) + (n1 y - d), computed so here.
            const float* fp = sorted[0].data();
            const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
            const __m128 vin = _mm_set1_ps(p.inlier_distance);
            for (; k2 + 4 <= start[c + 1]; k2 += 4) {
              __m128 x, y, z;
              loadFour(fp + 3 * k2, x, y, z);
              __m128 best = vin, second = vin;
              __m128i who = _mm_set1_epi32(-1);
              for (int j = 0; j < nc; ++j) {
                const __m128 e = _mm_and_ps(
                  _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(pc[j][0]), x), _mm_mul_ps(_mm_set1_ps(pc[j][2]), z)),
                             _mm_sub_ps(_mm_mul_ps(_mm_set1_ps(pc[j][1]), y), _mm_set1_ps(pc[j][3]))),
                  abs_mask);
                const __m128 lt = _mm_cmplt_ps(e, best);
                second = _mm_or_ps(_mm_and_ps(lt, best), _mm_andnot_ps(lt, _mm_min_ps(second, e)));
                best = _mm_min_ps(best, e);
                const __m128i lti = _mm_castps_si128(lt);
                who = _mm_or_si128(_mm_and_si128(lti, _mm_set1_epi32(j)), _mm_andnot_si128(lti, who));
              }
              alignas(16) float b[4], s2[4];
              alignas(16) std::int32_t w[4];
              _mm_store_ps(b, best);
              _mm_store_ps(s2, second);
              _mm_store_si128(reinterpret_cast<__m128i*>(w), who);
              for (int q = 0; q < 4; ++q)
                take(k2 + q, b[q], s2[q], w[q]);
            }
          }
#endif
          for (; k2 < start[c + 1]; ++k2) {
            const Eigen::Vector4f x(sorted[k2].x(), sorted[k2].y(), sorted[k2].z(), -1.0f);
            float best = p.inlier_distance, second = p.inlier_distance;
            int who_j = -1;
            for (int j = 0; j < nc; ++j) {
              const float e = std::abs(pc[j].dot(x));
              if (e < best) {
                second = best;
                best = e;
                who_j = j;
              } else if (e < second) {
                second = e;
              }
            }
            take(k2, best, second, who_j);
          }
        }
      } else if (region_of[c] >= 0) {
        const PlaneFit& f = cells[c].fit;
        for (int k2 = start[c]; k2 < start[c + 1]; ++k2)
          if (std::abs(f.normal.dot(sorted[k2]) - f.d) < p.inlier_distance)
            label[k2] = region_of[c];
      }
    }
    // Per region: moments of its points, and its point samples per cell (centroids) for the visibility test.
    // A region's support: the cells in which it holds at least half a cell's minimum of points after the
    // refinement (a spurious plane through a room corner keeps few points once its neighbours claim theirs).
    // Its plane comes from its unambiguous points: near the edge where two surfaces meet, the points lie within
    // inlier_distance of both planes, and for a narrow surface (a door jamb, the side of a cupboard) those few
    // points far out on both of its borders would tilt the plane, which would then claim still more of them.
    const double min_support = std::max(3, p.min_points_per_cell / 2);
    for (int r = 0; r < R; ++r) {
      rm[r] = Moments{};
      rsamples[r].clear();
      rsupport[r].clear();
    }
    std::fill(rm_all.begin(), rm_all.end(), Moments{});
    // The points of each region in each cell are summed in parallel, a block of cells at a time, and added to
    // the region's sums in cell order: the same sums in the same order at any thread count.
    auto cellParts = [&](int c, std::vector<CellPart>& out) {
      out.clear();
      auto partOf = [&out](int r) -> CellPart& {
        for (auto& e : out)
          if (e.region == r)
            return e;
        out.push_back(CellPart{r, {}, {}});
        return out.back();
      };
      if (one_slot[c] >= 0) { // (refinement only: the points are unambiguous)
        const int r = alias[near[one_slot[c]]];
        const PlaneFit& f = rplane[r];
        float sum_e2 = 0;
        const Moments m =
          bandMoments(sorted.data() + start[c], start[c + 1] - start[c], f.normal, f.d, p.inlier_distance,
                      sorted[start[c]], &sum_e2, last_pass ? label.data() + start[c] : nullptr, r);
        gain[one_slot[c]] = static_cast<float>(m.n) * t2 - sum_e2;
        if (m.n > 0)
          partOf(r).clear = m;
        return;
      }
      // The moments of every label (region and kind) present in the cell, each in one pass over the cell.
      const int c0 = start[c], nc_pts = start[c + 1] - start[c];
      int distinct[64], nd = 0; // at most 27 candidate regions, each with and without kAmbiguous
      for (int k2 = c0, last = -1; k2 < c0 + nc_pts; ++k2) {
        const int l = label[k2];
        if (l < 0 || l == last)
          continue;
        last = l;
        if (std::find(distinct, distinct + nd, l) == distinct + nd && nd < 64)
          distinct[nd++] = l;
      }
      for (int j = 0; j < nd; ++j) {
        const int l = distinct[j];
        const Moments run =
          sumMoments<Select::label>(sorted.data() + c0, nc_pts, sorted[c0], {}, 0, 0, label.data() + c0, l);
        CellPart& e = partOf(l & ~kAmbiguous);
        (p.refine && !(l & kAmbiguous) ? e.clear : e.ambiguous).add(run);
      }
    };
    // Two buffers: one thread adds up block b - 1 while the others sum the cells of block b.
    const int blocks = (C + kPartBlock - 1) / kPartBlock;
    auto addBlock = [&](int b) {
      const std::vector<std::vector<CellPart>>& buf = parts[b % 2];
      for (int c = b * kPartBlock; c < std::min(C, (b + 1) * kPartBlock); ++c)
        for (const CellPart& e : buf[c - b * kPartBlock]) {
          const int r = e.region;
          rm[r].add(e.clear);
          Moments all = e.ambiguous;
          all.add(e.clear);
          if (all.n >= min_support)
            rsupport[r].push_back(c);
          rsamples[r].push_back((all.s / all.n).cast<float>());
          rm_all[r].add(all);
        }
    };
#pragma omp parallel num_threads(threads)
    for (int b = 0; b <= blocks; ++b) {
      if (b < blocks) {
#pragma omp for schedule(dynamic, 16) nowait
        for (int c = b * kPartBlock; c < std::min(C, (b + 1) * kPartBlock); ++c)
          cellParts(c, parts[b % 2][c - b * kPartBlock]);
      }
      if (b > 0) {
#pragma omp single nowait
        addBlock(b - 1);
      }
#pragma omp barrier
    }
    for (int i = 0; i < R; ++i) {
      // Too few unambiguous points (a surface that is all border): the plane of all of them.
      PlaneFit f = p.refine && rm[i].n >= 0.25 * rm_all[i].n ? fitPca(rm[i]) : PlaneFit{};
      if (!f.ok) {
        rm[i] = rm_all[i];
        f = fitPca(rm[i]);
      }
      rplane[i] = f;
    }
    // A region whose plane explains its points hardly better than the planes of the other regions around them
    // is no surface of its own: a plane across the edge where two surfaces meet, fitted to a column of cells that
    // hold strips of both, takes only points that those surfaces hold within the noise; a piece of a surface
    // split off by region growing lies on the plane of the rest. Under Gaussian noise sigma, a plane that brings
    // its points closer to the data by less than min_plane_gain sigma^2 each (in the truncated squared distance,
    // against the next plane of each point) is not supported by them. Between two passes such a region gives
    // its cells to the region that is the next plane of most of its points when that region's plane is its own
    // (a piece of the same surface), and is dropped otherwise; the next pass hands its points back.
    if (p.refine && pass + 1 < passes && p.min_plane_gain > 0 && st.noise_sigma > 0)
      st.weak_regions += absorbWeakRegions();
  }
  if (p.refine)
    for (int& l : label)
      if (l >= 0)
        l &= ~kAmbiguous;
  tm.refine = msSince(t0);

  // 6. Visibility merge of coplanar regions: merge when the gap between them is hidden from the sensor,
  //    keep apart when the sensor saw through it (rays crossing the gap ended behind the plane).
  t0 = Clock::now();
  std::vector<int> parent(R);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int a) {
    while (parent[a] != a)
      a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<std::pair<int, int>> merge_pairs, apart_pairs;
  if (p.visibility_merge && R > 1) {
    // Ray samples: the centroid of every occupied cell; every cell is one vote (dense cells near the sensor
    // must not outvote the rest).
    std::vector<Eigen::Vector3f> ray_end(C);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int c = 0; c < C; ++c) {
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      for (int k2 = start[c]; k2 < start[c + 1]; ++k2)
        s += sorted[k2].cast<double>();
      ray_end[c] = (s / std::max(1, start[c + 1] - start[c])).cast<float>();
    }
    const DirectionBins bins(ray_end, viewpoint);
    std::vector<Eigen::AlignedBox3f> rbox(R);
    for (int r = 0; r < R; ++r)
      for (const auto& x : rsamples[r])
        rbox[r].extend(x);
    // The convex hull of every region's samples, found once in the region's own plane: projected onto the plane
    // of a pair (an affine map of the region's plane) it is the hull of the projected samples.
    std::vector<std::vector<Eigen::Vector3f>> rhull(R);
    for (int r = 0; r < R; ++r) {
      const PlaneFit& f = rplane[r];
      if (!f.ok) {
        rhull[r] = rsamples[r];
        continue;
      }
      const Eigen::Vector3f u = f.major, v = f.normal.cross(f.major);
      std::vector<Eigen::Vector2f> q;
      q.reserve(rsamples[r].size());
      for (const auto& x : rsamples[r])
        q.emplace_back((x - f.centroid).dot(u), (x - f.centroid).dot(v));
      for (const auto& h : convexHull2D(std::move(q)))
        rhull[r].push_back(f.centroid + h.x() * u + h.y() * v);
    }
    std::vector<std::pair<int, int>> pairs; // coplanar region pairs near each other
    for (int a = 0; a < R; ++a)
      for (int b = a + 1; b < R; ++b) {
        if (static_cast<int>(rsupport[a].size() + rsupport[b].size()) < p.min_cells)
          continue; // both pieces too small to ever form a plane
        if (rbox[a].isEmpty() || rbox[b].isEmpty() || rbox[a].exteriorDistance(rbox[b]) > p.max_merge_gap)
          continue; // too far apart to be one surface broken up by shadows
        // Coplanar: the smaller region's centroid lies on the larger one's plane (the small one's own plane is
        // too uncertain to be extrapolated to the large one's centroid metres away).
        const bool a_larger = rm[a].n >= rm[b].n;
        const PlaneFit& A = rplane[a_larger ? a : b];
        const PlaneFit& B = rplane[a_larger ? b : a];
        if (!A.ok || !B.ok || std::abs(A.normal.dot(B.normal)) < cos_merge)
          continue;
        if (std::abs(A.normal.dot(B.centroid) - A.d) > p.merge_distance) {
          if (std::abs(A.normal.dot(B.centroid) - A.d) < 4 * p.merge_distance)
            PCL_DEBUG("[roomscan::GridPlaneSegmentation] regions %d and %d: parallel, %.3f m apart\n", a, b,
                      std::abs(A.normal.dot(B.centroid) - A.d));
          continue;
        }
        pairs.emplace_back(a, b);
      }
    // The votes of every coplanar pair, in parallel (each pair on its own; the verdicts are taken in pair order).
    struct Votes
    {
      bool ok = false;
      double see = 0, hidden = 0, on_plane = 0;
    };
    std::vector<Votes> votes(pairs.size());
#pragma omp parallel num_threads(threads)
    {
      std::vector<int> candidates, near_gap;
#pragma omp for schedule(dynamic, 1)
      for (std::size_t pi = 0; pi < pairs.size(); ++pi) {
        const int a = pairs[pi].first, b = pairs[pi].second;
        Moments both = rm[a];
        both.add(rm[b]);
        const PlaneFit P = fitPca(both);
        // One surface only if one plane explains both: the rms distance of their points to the joint plane (from the
        // moments) stays within half the inlier distance. Two pieces of a curved wall 10 deg apart do not.
        if (!P.ok || P.eigenvalues[0] > 0.25f * p.inlier_distance * p.inlier_distance)
          continue;
        const Eigen::Vector3f u = P.major, v = P.normal.cross(P.major);
        auto to2 = [&](const Eigen::Vector3f& x) {
          return Eigen::Vector2f((x - P.centroid).dot(u), (x - P.centroid).dot(v));
        };
        std::vector<Eigen::Vector2f> sa, sb;
        for (const auto& x : rhull[a])
          sa.push_back(to2(x));
        for (const auto& x : rhull[b])
          sb.push_back(to2(x));
        std::vector<Eigen::Vector2f> sab = sa;
        sab.insert(sab.end(), sb.begin(), sb.end());
        const ConvexPolygon ha(convexHull2D(sa)), hb(convexHull2D(sb)), hab(convexHull2D(sab));
        // Votes of the rays towards the gap. A cell whose centroid ray lands near the gap (within a cell) has
        // up to kVoteSamples of its points cast; every cell weighs 1 in total, shared by them.
        double see = 0, hidden = 0, on_plane = 0;
        // Where the ray from the viewpoint to `end` crosses the plane; s = 1 when it ends on the plane.
        const float view_d = P.d - P.normal.dot(viewpoint);
        const float view_side = view_d < 0 ? 1.0f : -1.0f; // makes `behind` positive on the far side
        auto cross = [&](const Eigen::Vector3f& end, float& s) -> std::optional<Eigen::Vector2f> {
          const Eigen::Vector3f dir = end - viewpoint;
          const float denom = P.normal.dot(dir);
          if (std::abs(denom) < 1e-6f)
            return std::nullopt;
          s = view_d / denom;
          if (s <= 0)
            return std::nullopt;
          return to2(viewpoint + s * dir);
        };
        const float half = 0.5f * p.cell_size; // the hulls come from cell centroids: grow them by half a cell
        // The cells to test: those whose centroid ray crosses the plane within hab grown by a cell (inside its
        // bounding rectangle R). Their directions lie in the cone over R, bounded in azimuth and elevation by
        // samples of R's boundary; when the cone holds a pole (or is wider than pi) every cell is tested.
        {
          const Eigen::Vector2f lo = hab.lo - Eigen::Vector2f::Constant(p.cell_size),
                                hi = hab.hi + Eigen::Vector2f::Constant(p.cell_size);
          const bool degenerate = hab.edges < 3;
          bool pole[2] = {false, false}; // does the ray straight down / up cross R?
          for (int up = 0; up < 2; ++up) {
            float t = 0;
            const auto x = cross(viewpoint + Eigen::Vector3f(0, 0, up ? 1.0f : -1.0f), t);
            pole[up] = x && x->x() >= lo.x() && x->y() >= lo.y() && x->x() <= hi.x() && x->y() <= hi.y();
          }
          const Eigen::Vector3f mid = P.centroid + 0.5f * (lo.x() + hi.x()) * u + 0.5f * (lo.y() + hi.y()) * v;
          const float az_ref = std::atan2(mid.y() - viewpoint.y(), mid.x() - viewpoint.x());
          float az0 = 0, az1 = 0, el0 = 10, el1 = -10;
          constexpr int kSteps = 16;
          for (int e = 0; e < 4 && !degenerate; ++e)
            for (int k = 0; k < kSteps; ++k) {
              const float f = static_cast<float>(k) / kSteps;
              const Eigen::Vector2f q = e == 0   ? Eigen::Vector2f(lo.x() + f * (hi.x() - lo.x()), lo.y())
                                        : e == 1 ? Eigen::Vector2f(hi.x(), lo.y() + f * (hi.y() - lo.y()))
                                        : e == 2 ? Eigen::Vector2f(hi.x() - f * (hi.x() - lo.x()), hi.y())
                                                 : Eigen::Vector2f(lo.x(), hi.y() - f * (hi.y() - lo.y()));
              const Eigen::Vector3f d = P.centroid + q.x() * u + q.y() * v - viewpoint;
              const float daz = std::remainder(std::atan2(d.y(), d.x()) - az_ref, 2.0f * static_cast<float>(M_PI));
              const float el = std::atan2(d.z(), std::hypot(d.x(), d.y()));
              az0 = std::min(az0, daz);
              az1 = std::max(az1, daz);
              el0 = std::min(el0, el);
              el1 = std::max(el1, el);
            }
          if (degenerate) {
            candidates.resize(C);
            std::iota(candidates.begin(), candidates.end(), 0);
          } else if (pole[0] || pole[1] || az1 - az0 > 0.9f * static_cast<float>(M_PI)) {
            // Every azimuth; the elevations still end at R's boundary, or at the pole the cone holds (the floor
            // below the sensor: no cell above the horizon of R's rim can cross it).
            bins.collectElevations(pole[0] ? -0.5f * static_cast<float>(M_PI) : el0,
                                   pole[1] ? 0.5f * static_cast<float>(M_PI) : el1, candidates);
          } else {
            bins.collect(az_ref + az0, az_ref + az1, el0, el1, candidates);
          }
        }
        // The cells near the gap, in cell order: the votes are summed in an order that does not depend on the bins.
        near_gap.clear();
        for (int c : candidates) {
          if (region_of[c] == a || region_of[c] == b)
            continue; // its ray ends on the plane, within a or b
          float s = 0;
          const auto xc = cross(ray_end[c], s);
          // (Most of the remaining rays cross the plane far from both: the test against the joint hull comes first.)
          if (!xc || !insideConvex(hab, *xc, -p.cell_size) || insideConvex(ha, *xc, p.cell_size) ||
              insideConvex(hb, *xc, p.cell_size))
            continue;
          near_gap.push_back(c);
        }
        std::sort(near_gap.begin(), near_gap.end());
        for (int c : near_gap) {
          float s = 0;
          // At most kVoteSamples evenly spaced points per cell are cast (the cell's vote is shared by them).
          const int n_cell = start[c + 1] - start[c];
          const int stride = (n_cell + kVoteSamples - 1) / kVoteSamples;
          const double w = 1.0 / ((n_cell + stride - 1) / stride);
          for (int k2 = start[c]; k2 < start[c + 1]; k2 += stride) {
            const auto x = cross(sorted[k2], s);
            if (!x || insideConvex(ha, *x, -half) || insideConvex(hb, *x, -half) || !insideConvex(hab, *x, 0.0f))
              continue;
            // Depth of the ray's end behind the plane along the normal (along the ray a far wall's own noise
            // would look deep for grazing rays), and along the ray (a recess is entered at a moderate angle,
            // while a surface seen through a gap and lying a little lower, such as a wall behind two desks, is
            // reached far beyond it).
            const float behind = view_side * (P.d - P.normal.dot(sorted[k2]));
            const float behind_ray = (1.0f - s) * (sorted[k2] - viewpoint).norm();
            if (behind > std::max(p.recess_depth, p.inlier_distance) ||
                (behind > p.inlier_distance && behind_ray > 2.0f * p.recess_depth))
              see += w;
            else if (behind < -p.inlier_distance)
              hidden += w;
            else
              on_plane += w; // the surface itself continues in the gap, or a shallow recess (door, niche) does
          }
        }
        votes[pi] = Votes{true, see, hidden, on_plane};
      }
    } // (the parallel region)
    for (std::size_t pi = 0; pi < pairs.size(); ++pi) {
      const int a = pairs[pi].first, b = pairs[pi].second;
      const auto [ok, see, hidden, on_plane] = votes[pi];
      if (!ok)
        continue;
      const bool apart = see >= 1.0 && see >= p.see_through_ratio * (see + hidden + on_plane);
      PCL_DEBUG("[roomscan::GridPlaneSegmentation] coplanar regions %d (%zu cells) and %d (%zu cells): gap seen "
                "through by %.1f cells, hidden by %.1f, on the plane %.1f: %s\n",
                a, rsupport[a].size(), b, rsupport[b].size(), see, hidden, on_plane, apart ? "kept apart" : "merged");
      if (apart) {
        ++st.kept_apart;
        apart_pairs.emplace_back(a, b);
        continue;
      }
      merge_pairs.emplace_back(a, b);
    }
    // Merge, but never join two groups that contain a pair the sensor saw apart, nor two groups that fail the
    // coplanarity test of a pair as wholes (merging is not transitive): a small region where two surfaces meet (a
    // wall and a door recessed behind it) can have its centroid on both planes, and would chain them into one.
    // For two single regions the test is the pair's own (rplane is the fit of rm).
    std::vector<Moments> gmom(rm.begin(), rm.end()); // the moments of every group, at its root
    auto coplanarGroups = [&](int ra, int rb) {
      const bool a_larger = gmom[ra].n >= gmom[rb].n;
      const PlaneFit A = fitPca(gmom[a_larger ? ra : rb]), B = fitPca(gmom[a_larger ? rb : ra]);
      return A.ok && B.ok && std::abs(A.normal.dot(B.normal)) >= cos_merge &&
             std::abs(A.normal.dot(B.centroid) - A.d) <= p.merge_distance;
    };
    for (const auto& [a, b] : merge_pairs) {
      const int ra = root(a), rb = root(b);
      if (ra == rb)
        continue;
      const bool conflict = std::any_of(apart_pairs.begin(), apart_pairs.end(), [&](const auto& q) {
        const int x = root(q.first), y = root(q.second);
        return (x == ra && y == rb) || (x == rb && y == ra);
      });
      if (conflict || !coplanarGroups(ra, rb))
        continue;
      ++st.visibility_merges;
      parent[rb] = ra;
      gmom[ra].add(gmom[rb]);
    }
  }
  tm.merge = msSince(t0);
  t0 = Clock::now();

  // 7. Planes: merged groups with at least min_cells cells, PCA over their points, oriented to the sensor.
  //    The per-cell and per-region intermediates are released first: the inlier lists take their place.
  std::vector<CellResult>().swap(cells);
  std::vector<std::vector<Eigen::Vector3f>>().swap(rsamples);
  std::vector<std::vector<int>>().swap(region_cells);
  std::vector<int> group(R, -1);
  std::vector<Moments> gm, gall; // per group: the moments its plane is fitted to, those of all its points
  std::vector<std::vector<int>> gcells;
  for (int i = 0; i < R; ++i) {
    const int g0 = root(i);
    if (group[g0] < 0) {
      group[g0] = static_cast<int>(gm.size());
      gm.emplace_back();
      gall.emplace_back();
      gcells.emplace_back();
    }
    const int g = group[g0];
    group[i] = g;
    gm[g].add(rm[i]);
    gall[g].add(rm_all[i]);
    gcells[g].insert(gcells[g].end(), rsupport[i].begin(), rsupport[i].end());
  }
  const int G = static_cast<int>(gm.size());
  // A cell counts once for its group: the merged regions of a group share the cells along their borders (each
  // region keeps support wherever it holds enough points), and a cell counted twice would let a group of fewer
  // than min_cells cells pass as a plane.
  for (auto& gc : gcells) {
    std::sort(gc.begin(), gc.end());
    gc.erase(std::unique(gc.begin(), gc.end()), gc.end());
  }
  // Groups with too few cells (step 4 of the paper) get no plane; their points stay unlabelled.
  std::vector<int> gkeep(G, -1);
  int kept = 0;
  for (int g = 0; g < G; ++g)
    if (static_cast<int>(gcells[g].size()) >= p.min_cells)
      gkeep[g] = kept++;
  for (int i = 0; i < R; ++i)
    group[i] = gkeep[group[i]];
  for (int g = 0; g < G; ++g)
    if (gkeep[g] >= 0 && gkeep[g] != g) {
      gm[gkeep[g]] = gm[g];
      gall[gkeep[g]] = gall[g];
      gcells[gkeep[g]] = std::move(gcells[g]);
    }
  gm.resize(kept);
  gall.resize(kept);
  gcells.resize(kept);
  planes.resize(kept);
  for (int g = 0; g < kept; ++g) {
    const PlaneFit f = fitPca(gm[g]);
    Plane& pl = planes[g];
    pl.normal = f.normal;
    pl.d = f.d;
    pl.centroid = f.centroid;
    pl.eigenvalues = f.eigenvalues;
    pl.setInPlaneAxes(f.major);
    for (int c : gcells[g])
      pl.support_cells.push_back(unpackKey(cell_key[c]));
  }
  // Until the end, the inliers are positions in cell order (sequential access to the points).
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int k = 0; k < N; ++k)
    label[k] = label[k] >= 0 ? group[label[k]] : -1;
  collectInliers(label.data(), static_cast<std::size_t>(N), planes, threads);
#pragma omp parallel num_threads(threads)
  {
    std::vector<pcl::index_t> original; // the inliers of the plane being trimmed, as they were (ascending)
#pragma omp for schedule(dynamic, 1)
    for (int g = 0; g < kept; ++g) {
      // Trimmed refit: drop the points farther than max(3 sigma, inlier_distance / 4) from the plane (sigma from
      // the median absolute residual) and fit again, so that the rims of thin slabs (the edges of a desk top lie
      // within inlier_distance of it) and stray border points do not tilt or shift the plane.
      Plane& pl = planes[g];
      if (pl.inliers.empty())
        continue;
      const Eigen::Vector3f nrm = pl.normal;
      const float d = pl.d;
      auto residual = [&](std::size_t k) { return std::abs(nrm.dot(points[pl.inliers[k]]) - d); };
      std::vector<float> sample, scratch; // the median from at most 4096 evenly spaced residuals
      const std::size_t stride = (pl.inliers.size() + 4095) / 4096;
      for (std::size_t k = 0; k < pl.inliers.size(); k += stride)
        sample.push_back(residual(k));
      const float sigma = 1.4826f * kthSmallest(sample, sample.size() / 2, scratch);
      const float thr = std::max(3.0f * sigma, 0.25f * p.inlier_distance);
      // Range noise moves a point along its ray, so it lies off its plane by at most ray_k |cos| of the angle between
      // ray and normal (plus ray_noise_floor for what does not shrink with the incidence): a plane seen at grazing
      // incidence is thin, and its points much farther off it lie on another surface within the band (the front
      // face of a slab under its top).
      const float ray_k = p.ray_noise_factor * st.noise_sigma;
      constexpr double kMaxRayDrop = 0.4; // the largest share of a plane's points the ray bound may drop
      // The first plane is that of all the group's points, tilted and shifted by the points of the other surface
      // that the bound is to drop (the strip of a slab's front face under its top). When the bound at full
      // tightness drops more than kRestartDrop of them against it, it drops the plane's own points too (up to
      // kMaxRayDrop, and the bound is off) and the plane converges to a compromise with the other surface. Then the
      // refit starts again with a bound that tightens over the passes: its floor starts at half the cap and halves
      // with every pass (at most kShrinkPasses times) down to ray_noise_floor, while the refitted plane moves onto
      // the plane's own points.
      constexpr double kRestartDrop = 0.2;
      constexpr int kShrinkPasses = 6;
      const float cap = std::min(thr, p.inlier_distance);
      const float floor = p.ray_noise_floor;
      // Only where the bound can fall below the cap: some support cell seen so obliquely that ray_k |cos| + floor
      // < cap (|cos| lowered by the angle the cell spans; a cell's first point stands for it).
      bool by_ray = false;
      if (ray_k > 0)
        for (int c : gcells[g]) {
          const Eigen::Vector3f ray = points[start[c]] - viewpoint;
          const float len = std::max(1e-6f, ray.norm());
          if (ray_k * (std::abs(nrm.dot(ray)) / len - 1.8f * p.cell_size / len) + floor < cap) {
            by_ray = true;
            break;
          }
        }
      if (thr >= p.inlier_distance && !by_ray)
        continue;
      original.assign(pl.inliers.begin(), pl.inliers.end()); // (the passes permute them; copied back, not sorted)
      Eigen::Vector3f n_cur = nrm;
      float d_cur = d;
      PlaneFit f;
      std::size_t n_kept = 0, n_prev = 0;
      int shrink_from = -1, at_floor = 0; // the pass at which the tightening bound started (-1: none)
      auto startOver = [&]() {            // the plane of all the group's points, and its inliers as they were
        n_cur = nrm;
        d_cur = d;
        pl.inliers.assign(original.begin(), original.end());
      };
      for (int pass = 0;; ++pass) {
        // One pass: the kept points move to the front in their order (swapped, so that none is lost); the moments
        // of the kept ones are those of all the group's points minus those of the few dropped.
        Moments dropped;
        n_kept = 0;
        std::size_t n_cap = 0; // within the cap: what the plane keeps without the ray bound
        const int shrink = shrink_from >= 0 ? pass - shrink_from : kShrinkPasses;
        const float fl = shrink < kShrinkPasses ? std::max(floor, std::ldexp(cap, -(shrink + 1))) : floor;
        std::size_t k = 0;
#if defined(__SSE2__)
        {
          // Four inliers at a time, in the arithmetic of the scalar loop below (Eigen's 3-vector dot products and
          // squared norms add as a0 + (a1 + a2)); the kept ones are moved in order as there.
          const FourAboutRef plane(Eigen::Vector3f::Zero(), n_cur, d_cur); // (the points are gathered, not loaded)
          const __m128 vx = _mm_set1_ps(viewpoint.x()), vy = _mm_set1_ps(viewpoint.y()),
                       vz = _mm_set1_ps(viewpoint.z());
          const __m128 vcap = _mm_set1_ps(cap), vfloor = _mm_set1_ps(fl);
          const __m128 vk2 = _mm_set1_ps(ray_k * ray_k);
          const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
          auto dot = [](__m128 ax, __m128 ay, __m128 az, __m128 bx, __m128 by, __m128 bz) {
            return _mm_add_ps(_mm_mul_ps(ax, bx), _mm_add_ps(_mm_mul_ps(ay, by), _mm_mul_ps(az, bz)));
          };
          for (; k + 4 <= pl.inliers.size(); k += 4) {
            const Eigen::Vector3f &q0 = points[pl.inliers[k]], &q1 = points[pl.inliers[k + 1]],
                                  &q2 = points[pl.inliers[k + 2]], &q3 = points[pl.inliers[k + 3]];
            const __m128 x = _mm_setr_ps(q0.x(), q1.x(), q2.x(), q3.x());
            const __m128 y = _mm_setr_ps(q0.y(), q1.y(), q2.y(), q3.y());
            const __m128 z = _mm_setr_ps(q0.z(), q1.z(), q2.z(), q3.z());
            const __m128 e = _mm_and_ps(plane.residual(x, y, z), abs_mask);
            __m128 keep = _mm_cmple_ps(e, vcap);
            const int in_cap = _mm_movemask_ps(keep);
            n_cap += static_cast<std::size_t>((in_cap & 1) + ((in_cap >> 1) & 1) + ((in_cap >> 2) & 1) + (in_cap >> 3));
            if (by_ray) {
              const __m128 rx = _mm_sub_ps(x, vx), ry = _mm_sub_ps(y, vy), rz = _mm_sub_ps(z, vz);
              const __m128 c = dot(plane.nx, plane.ny, plane.nz, rx, ry, rz), o = _mm_sub_ps(e, vfloor);
              const __m128 within = _mm_cmple_ps(_mm_mul_ps(_mm_mul_ps(o, o), dot(rx, ry, rz, rx, ry, rz)),
                                                 _mm_mul_ps(_mm_mul_ps(vk2, c), c));
              keep = _mm_and_ps(keep, _mm_or_ps(_mm_cmple_ps(e, vfloor), within)); // tested only beyond the floor
            }
            const int mask = _mm_movemask_ps(keep);
            // All four kept: nothing moves when none was dropped before, and otherwise the four swaps below touch
            // disjoint places (when four or more were dropped) and are one block swap.
            if (mask == 0xF && (n_kept == k || k - n_kept >= 4)) {
              if (n_kept != k)
                std::swap_ranges(pl.inliers.begin() + static_cast<std::ptrdiff_t>(n_kept),
                                 pl.inliers.begin() + static_cast<std::ptrdiff_t>(n_kept + 4),
                                 pl.inliers.begin() + static_cast<std::ptrdiff_t>(k));
              n_kept += 4;
              continue;
            }
            for (std::size_t j = 0; j < 4; ++j) {
              if ((mask >> j) & 1)
                std::swap(pl.inliers[n_kept++], pl.inliers[k + j]);
              else
                dropped.add(points[pl.inliers[k + j]]);
            }
          }
        }
#endif
        for (; k < pl.inliers.size(); ++k) {
          const Eigen::Vector3f& x = points[pl.inliers[k]];
          const float e = std::abs(n_cur.dot(x) - d_cur);
          bool keep = e <= cap;
          n_cap += keep ? 1 : 0;
          if (keep && by_ray && e > fl) { // (e - fl) |ray| <= ray_k |n . ray|, squared
            const Eigen::Vector3f ray = x - viewpoint;
            const float c = n_cur.dot(ray), o = e - fl;
            keep = o * o * ray.squaredNorm() <= ray_k * ray_k * c * c;
          }
          if (keep)
            std::swap(pl.inliers[n_kept++], pl.inliers[k]);
          else
            dropped.add(x);
        }
        if (by_ray && shrink_from < 0 &&
            static_cast<double>(n_kept) < (1.0 - kRestartDrop) * static_cast<double>(n_cap)) {
          shrink_from = pass + 1; // again from the plane of all the points, with the tightening bound
          startOver();
          continue;
        }
        // A surface whose points the range noise does not explain (a real wall that is not quite flat, a cloud
        // merged from many views, a sensor with other noise) would lose a large part of itself to the bound: the
        // noise model does not hold for it, and the bound is not applied. A slab's front face is a minority.
        if (by_ray && static_cast<double>(n_kept) < (1.0 - kMaxRayDrop) * static_cast<double>(n_cap)) {
          by_ray = false;
          if (thr >= p.inlier_distance) { // as without the bound: no trimmed refit (the inliers are restored below)
            f = PlaneFit{};
            break;
          }
          startOver();
          continue; // one plain pass
        }
        Moments m = gall[g];
        m.subtract(dropped);
        f = fitPca(m);
        if (!f.ok)
          break;
        n_cur = f.normal;
        d_cur = f.d;
        // Again against the refitted plane until the floor has come down and the kept points change by less than
        // 1/256 (at most 4 passes at the floor): the points of another surface tilt the first plane, which then
        // loses some of its own.
        const std::size_t change = n_kept > n_prev ? n_kept - n_prev : n_prev - n_kept;
        at_floor += fl <= floor ? 1 : 0;
        if (!by_ray || (fl <= floor && (change <= n_kept / 256 || at_floor >= 4)))
          break;
        n_prev = n_kept;
      }
      if (!f.ok) { // the refit failed or was not made: the inliers as they were
        pl.inliers.assign(original.begin(), original.end());
        continue;
      }
      pl.inliers.resize(n_kept);
      pl.normal = f.normal;
      pl.d = f.d;
      pl.centroid = f.centroid;
      pl.eigenvalues = f.eigenvalues;
      pl.setInPlaneAxes(f.major);
    }
  } // (the parallel region)
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int g = 0; g < kept; ++g) {
    Plane& pl = planes[g];
    PlaneBounds b;
    const std::size_t n_in = planeBounds(points, p.inlier_distance, pl, b);
    std::vector<Eigen::Vector2f> uv;
    if (p.outline != OutlineType::bbox) {
      uv.reserve(n_in);
      for (std::size_t j = 0; j < n_in; ++j)
        uv.push_back(pl.toPlane(points[pl.inliers[j]]));
    }
    pl.inliers.resize(n_in);
    pl.box_min = b.box_min;
    pl.box_max = b.box_max;
    pl.rms = pl.inliers.empty() ? 0.0f : static_cast<float>(std::sqrt(b.sq / pl.inliers.size()));
    pl.rect_min = b.lo;
    pl.rect_max = b.hi;
    const bool flipped = pl.signedDistance(viewpoint) < 0;
    pl.orientTowards(viewpoint); // mirrors v (and the rectangle) when it flips the normal
    if (p.outline == OutlineType::bbox) {
      const auto c = pl.rectangleCorners();
      pl.outline.assign(c.begin(), c.end());
    } else {
      if (flipped)
        for (auto& q : uv)
          q.y() = -q.y();
      std::vector<Eigen::Vector2f> poly;
      if (p.outline == OutlineType::hull)
        poly = convexHull2D(uv);
      else
        poly = cellOutline(uv, p.cell_size);
      for (const auto& q : poly)
        pl.outline.push_back(pl.fromPlane(q));
    }
  }
  std::stable_sort(planes.begin(), planes.end(),
                   [](const Plane& a, const Plane& b) { return a.inliers.size() > b.inliers.size(); });
  planes.erase(std::remove_if(planes.begin(), planes.end(), [](const Plane& pl) { return pl.inliers.size() < 3; }),
               planes.end());
  for (int g = 0; g < static_cast<int>(planes.size()); ++g)
    planes[g].id = g;
  tm.planes = msSince(t0);
  tm.total = msSince(t_start);
  if (timing)
    *timing = tm;
  if (stats)
    *stats = st;
}

} // namespace roomscan
