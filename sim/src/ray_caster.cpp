// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/sim/ray_caster.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cstring>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace roomscan {

namespace {

constexpr double kEps = 1e-9;

/** Items per leaf and traversal cost (in shape tests) of the two hierarchies, from bench_simulator. Analytic
  * shapes: hardly changes for leaves of 1 to 8 and costs of 0.15 to 4. Triangles are tested 4 at once (a leaf is
  * one or two TriangleGroups): leaves of up to 8 and a node costing 6 triangle tests (with 8-wide nodes; 4 and 8
  * within the noise, 2 or leaves of 4 ~ 15 % slower; 4-wide nodes: 4 best) give 3.5k nodes over 100k triangles. */
constexpr int kPrimMaxLeaf = 2;
constexpr double kPrimTraversalCost = 0.3;
constexpr int kTriMaxLeaf = 8;
constexpr double kTriTraversalCost = 6.0;
constexpr int kBins = 16;
/** Below this depth the build splits by SAH, deeper at the median, so the depth stays <= kSahDepth + 32. */
constexpr int kSahDepth = 64;
constexpr int kMaxDepth = kSahDepth + 33;
/** Children per node (at most): 8 in the triangle hierarchy (half the depth of 4: ~ +30 % rays/s over 100k
  * triangles), 4 in the one of analytic shapes (few, in cache: there 8 made a sweep of the office ~ 20 % slower). */
constexpr int kWidth = 8;
constexpr int kPrimWidth = 4;
/** A node pushes at most kWidth - 1 children, and there are at most kMaxDepth levels. */
constexpr int kStackSize = (kWidth - 1) * kMaxDepth + 1;
/** Float slab distances carry at most 3 roundings (inverse, difference, product; the origin's rounding is covered
  * by moving it one ulp): the far distance is widened by more than (1 + gamma_3) / (1 - gamma_3) so that a box
  * the exact ray touches is never rejected. */
constexpr float kWiden = 1.0f + 0x1.0p-19f;
constexpr int kNoTieBreak = INT_MAX;

/** 4 floats in one SIMD register (GCC/Clang vector extension: SSE on x86-64, NEON on ARM). */
typedef float Float4 __attribute__((vector_size(16), __may_alias__));
typedef std::int32_t Int4 __attribute__((vector_size(16), __may_alias__));
typedef double Double2 __attribute__((vector_size(16), __may_alias__));
typedef std::int64_t Long2 __attribute__((vector_size(16), __may_alias__));

/** Bit k set when lane k of a comparison result is true. */
inline int
laneMask(Int4 m)
{
#if defined(__SSE__)
  return _mm_movemask_ps(reinterpret_cast<__m128>(m));
#else
  return (m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8);
#endif
}

/** Bit k set when lane k of a comparison result is true. */
inline int
laneMask2(Long2 m)
{
#if defined(__SSE2__)
  return _mm_movemask_pd(reinterpret_cast<__m128d>(m));
#else
  return static_cast<int>((m[0] & 1) | (m[1] & 2));
#endif
}

/** The next float above f (f itself for +infinity and NaN); std::nextafter is a library call. */
inline float
nextUp(float f)
{
  if (!(f < std::numeric_limits<float>::infinity()))
    return f;
  if (f == 0.0f)
    return std::numeric_limits<float>::denorm_min();
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits = f > 0.0f ? bits + 1 : bits - 1;
  std::memcpy(&f, &bits, sizeof bits);
  return f;
}

inline float
nextDown(float f)
{
  return -nextUp(-f);
}

/** The float nearest to v, saturating to +-FLT_MAX (no data-dependent branch: this is per ray). */
inline float
nearestFloat(double v)
{
  constexpr double kMax = std::numeric_limits<float>::max();
  return static_cast<float>(std::clamp(v, -kMax, kMax));
}

/** A float >= t for a distance t >= 0 (one ulp above the nearest: no data-dependent branch). */
inline float
floatAbove(double t)
{
  return nextUp(nearestFloat(t));
}

/** Nearest float <= v (or >= v for up = true), saturating to +-infinity (for the node bounds). */
inline float
toFloat(double v, bool up)
{
  constexpr double kMax = std::numeric_limits<float>::max();
  if (!(std::abs(v) <= kMax)) // also NaN: returned as is
    return static_cast<float>(v > 0 ? HUGE_VAL : v < 0 ? -HUGE_VAL : v);
  const float f = static_cast<float>(v);
  if (up)
    return static_cast<double>(f) < v ? nextUp(f) : f;
  return static_cast<double>(f) > v ? nextDown(f) : f;
}

void
shapeBounds(const Shape& s, Eigen::Vector3d& lo, Eigen::Vector3d& hi)
{
  switch (s.type) {
    case Shape::Type::parallelogram: {
      const Eigen::Vector3d c[4] = {s.o, s.o + s.e1, s.o + s.e2, s.o + s.e1 + s.e2};
      lo = hi = c[0];
      for (const auto& p : c) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      break;
    }
    case Shape::Type::box: {
      const Eigen::Vector3d ext = s.e1.cwiseAbs() + s.e2.cwiseAbs() + s.e3.cwiseAbs();
      lo = s.o - ext;
      hi = s.o + ext;
      break;
    }
    case Shape::Type::cylinder: {
      const Eigen::Vector3d p1 = s.o + s.e1 * s.h;
      lo = s.o.cwiseMin(p1) - Eigen::Vector3d::Constant(s.r);
      hi = s.o.cwiseMax(p1) + Eigen::Vector3d::Constant(s.r);
      break;
    }
    case Shape::Type::disc:
      lo = s.o - Eigen::Vector3d::Constant(s.r);
      hi = s.o + Eigen::Vector3d::Constant(s.r);
      break;
    case Shape::Type::triangle:
      lo = s.o.cwiseMin(s.o + s.e1).cwiseMin(s.o + s.e2);
      hi = s.o.cwiseMax(s.o + s.e1).cwiseMax(s.o + s.e2);
      break;
  }
  // A margin for the rounding of the shape tests (flat shapes get a thickness too).
  const Eigen::Vector3d pad = (lo.cwiseAbs().cwiseMax(hi.cwiseAbs()) * 0x1.0p-40).array() + 1e-9;
  lo -= pad;
  hi += pad;
}

/** SAH bin of a centroid at offset x from the low end of the centroid bounds (NaN-safe: no UB on odd input). */
inline int
binOf(double x, double scale)
{
  const double f = x * scale;
  return f >= 0.0 ? (f < kBins ? static_cast<int>(f) : kBins - 1) : 0;
}

double
area(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
{
  const Eigen::Vector3d e = (hi - lo).cwiseMax(0.0);
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

/** True when a hit at t on shape index beats hit: closer, or as close and a lower index (deterministic ties). */
inline bool
better(double t, int index, const RayHit& hit)
{
  return t < hit.t || (t == hit.t && index < hit.shape);
}

inline void
accept(double t, int face, int index, RayHit& hit)
{
  hit.t = t;
  hit.face = face;
  hit.shape = index;
}

// The shape tests. Each computes t exactly as it always has (the same double expressions), so that the
// distances do not change with the hierarchy; only the comparison against the best hit admits ties.

inline bool
hitParallelogram(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit, int index)
{
  const Eigen::Vector3d& n = s.aux[0]; // e1 x e2 (prepare())
  const double denom = n.dot(d);
  if (std::abs(denom) < kEps)
    return false;
  const double t = n.dot(s.o - o) / denom;
  if (t <= kEps || !better(t, index, hit))
    return false;
  const Eigen::Vector3d p = o + t * d - s.o;
  const double a = p.dot(s.aux[1]);
  const double b = p.dot(s.aux[2]);
  if (a < 0.0 || a > 1.0 || b < 0.0 || b > 1.0)
    return false;
  for (const auto& hole : s.holes)
    if (a > hole[0] && a < hole[2] && b > hole[1] && b < hole[3])
      return false;
  accept(t, s.face, index, hit);
  return true;
}

inline bool
hitBox(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit, int index)
{
  const Eigen::Vector3d q = o - s.o;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = hit.t;
  int enter = -1;
  for (int k = 0; k < 3; ++k) {
    const double half = s.half[k]; // unit axes and half sizes from prepare()
    const double ql = q.dot(s.aux[k]), dl = d.dot(s.aux[k]);
    if (std::abs(dl) < kEps) {
      if (std::abs(ql) > half)
        return false;
      continue;
    }
    double a = (-half - ql) / dl, b = (half - ql) / dl;
    const int face_a = 2 * k + 1; // entering at -half: the "-" face
    int face_enter = face_a;
    if (a > b) {
      std::swap(a, b);
      face_enter = 2 * k; // entering at +half
    }
    if (a > t0) {
      t0 = a;
      enter = face_enter;
    }
    t1 = std::min(t1, b);
    if (t0 > t1)
      return false;
  }
  if (enter < 0 || t0 <= kEps || !better(t0, index, hit)) // origin inside the box: boxes are seen from outside
    return false;
  accept(t0, s.face + enter, index, hit);
  return true;
}

inline bool
hitCylinder(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit, int index)
{
  const Eigen::Vector3d q = o - s.o;
  const Eigen::Vector3d qp = q - q.dot(s.e1) * s.e1;
  const Eigen::Vector3d dp = d - d.dot(s.e1) * s.e1;
  const double A = dp.squaredNorm();
  if (A < kEps)
    return false;
  const double B = 2.0 * qp.dot(dp), C = qp.squaredNorm() - s.r * s.r;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0)
    return false;
  const double sq = std::sqrt(disc);
  for (double t : {(-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A)}) {
    if (t <= kEps || !better(t, index, hit))
      continue;
    const double axial = (q + t * d).dot(s.e1);
    if (axial >= 0.0 && axial <= s.h) {
      accept(t, s.face, index, hit);
      return true;
    }
  }
  return false;
}

inline bool
hitDisc(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit, int index)
{
  const double denom = s.e3.dot(d);
  if (std::abs(denom) < kEps)
    return false;
  const double t = s.e3.dot(s.o - o) / denom;
  if (t <= kEps || !better(t, index, hit) || (o + t * d - s.o).squaredNorm() > s.r * s.r)
    return false;
  accept(t, s.face, index, hit);
  return true;
}

/** Moeller-Trumbore on v0 = so, edges e1, e2. */
inline bool
hitTriangle(const Eigen::Vector3d& so, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, int face,
            const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit, int index)
{
  const Eigen::Vector3d pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) < 1e-14)
    return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = o - so;
  const double a = tv.dot(pv) * inv;
  if (a < 0.0 || a > 1.0)
    return false;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double b = d.dot(qv) * inv;
  if (b < 0.0 || a + b > 1.0)
    return false;
  const double t = e2.dot(qv) * inv;
  if (t <= kEps || !better(t, index, hit))
    return false;
  accept(t, face, index, hit);
  return true;
}

inline bool
hitShape(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit, int index)
{
  switch (s.type) {
    case Shape::Type::parallelogram:
      return hitParallelogram(s, o, d, hit, index);
    case Shape::Type::box:
      return hitBox(s, o, d, hit, index);
    case Shape::Type::cylinder:
      return hitCylinder(s, o, d, hit, index);
    case Shape::Type::disc:
      return hitDisc(s, o, d, hit, index);
    case Shape::Type::triangle:
      return hitTriangle(s.o, s.e1, s.e2, s.face, o, d, hit, index);
  }
  return false;
}

} // namespace

/** The ray as the float node test needs it: per axis the inverse direction, which row of Node::bounds holds the
  * near and which the far plane, and the origin rounded to float and moved by one ulp, forwards for the near
  * plane and backwards for the far one, so that the float slab distances bracket those of the exact origin.
  * An axis of direction 0 has an infinite inverse: the slab test then rejects an origin outside the slab
  * (+-inf) and ignores the axis when the origin lies on a bound (0 * inf = NaN). A direction component too small
  * for a float inverse (|d| < 1 / FLT_MAX, but not 0) is ignored on purpose: origin moved to +-inf.
  */
struct RayCaster::RayData
{
  float inv[3];
  float o_near[3], o_far[3];
  int near[3], far[3];

  RayData(const Eigen::Vector3d& o, const Eigen::Vector3d& d)
  {
    constexpr double kMax = std::numeric_limits<float>::max();
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (int k = 0; k < 3; ++k) {
      const bool negative = std::signbit(d[k]);
      const double inv_d = 1.0 / d[k];
      const float of = nearestFloat(o[k]); // o lies between the floats either side of it
      near[k] = negative ? k + 3 : k;
      far[k] = negative ? k : k + 3;
      if (std::abs(inv_d) <= kMax || d[k] == 0.0) {
        inv[k] = std::abs(inv_d) <= kMax ? static_cast<float>(inv_d) : (negative ? -kInf : kInf);
        o_near[k] = negative ? nextDown(of) : nextUp(of);
        o_far[k] = negative ? nextUp(of) : nextDown(of);
      } else { // near = -inf, far = +inf on this axis
        inv[k] = negative ? -kInf : kInf;
        o_near[k] = negative ? -kInf : kInf;
        o_far[k] = negative ? kInf : -kInf;
      }
    }
  }
};

void
Shape::prepare()
{
  if (type == Type::parallelogram) {
    const Eigen::Vector3d n = e1.cross(e2);
    const double nn = n.squaredNorm();
    aux[0] = n;
    aux[1] = nn > 0 ? Eigen::Vector3d(e2.cross(n) / nn) : Eigen::Vector3d::Zero();
    aux[2] = nn > 0 ? Eigen::Vector3d(n.cross(e1) / nn) : Eigen::Vector3d::Zero();
  } else if (type == Type::box) {
    const Eigen::Vector3d* axes[3] = {&e1, &e2, &e3};
    for (int k = 0; k < 3; ++k) {
      half[k] = axes[k]->norm();
      aux[k] = half[k] > 0 ? Eigen::Vector3d(*axes[k] / half[k]) : Eigen::Vector3d::Zero();
    }
  }
}

bool
intersectShape(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit)
{
  const int shape = hit.shape;
  const bool found = hitShape(s, o, d, hit, kNoTieBreak);
  hit.shape = shape;
  return found;
}

void
RayCaster::buildBvh(Bvh& bvh, std::vector<int>& order, const std::vector<Eigen::Vector3d>& lo,
                    const std::vector<Eigen::Vector3d>& hi, int max_leaf, double traversal_cost, int width)
{
  const int n = static_cast<int>(lo.size());
  order.resize(n);
  std::iota(order.begin(), order.end(), 0);
  bvh.nodes.clear();
  bvh.depth = 0;
  if (n == 0)
    return;
  std::vector<Eigen::Vector3d> centre(n);
  for (int i = 0; i < n; ++i)
    centre[i] = (lo[i] + hi[i]) / 2;

  // 1. A binary hierarchy by binned SAH.
  struct Binary
  {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1; ///< children (inner nodes)
    int first = 0, count = 0;  ///< items (leaves)
  };
  std::vector<Binary> bin(1);
  bin.reserve(2 * static_cast<std::size_t>(n));
  struct Task
  {
    int node, first, count, depth;
  };
  std::vector<Task> tasks{{0, 0, n, 1}};
  struct Bin
  {
    Eigen::Vector3d lo, hi;
    int count;
  };
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    if (task.depth > kMaxDepth)
      throw std::logic_error("roomscan::RayCaster::build: hierarchy too deep");
    const int* items = order.data() + task.first;
    Eigen::Vector3d blo = lo[items[0]], bhi = hi[items[0]], clo = centre[items[0]], chi = clo;
    for (int i = 0; i < task.count; ++i) {
      blo = blo.cwiseMin(lo[items[i]]);
      bhi = bhi.cwiseMax(hi[items[i]]);
      clo = clo.cwiseMin(centre[items[i]]);
      chi = chi.cwiseMax(centre[items[i]]);
    }
    bin[task.node].lo = blo;
    bin[task.node].hi = bhi;
    bin[task.node].first = task.first;
    bin[task.node].count = task.count;
    bool leaf = task.count <= 1;
    int mid = task.first + task.count / 2; // split position in order (median unless SAH finds better)
    if (!leaf && task.depth < kSahDepth) {
      // kBins bins along each axis of the centroid bounds, the cheapest plane between two of them.
      double best = std::numeric_limits<double>::infinity();
      int best_axis = -1, best_split = 0;
      for (int axis = 0; axis < 3; ++axis) {
        const double extent = chi[axis] - clo[axis];
        if (!(extent > 0.0))
          continue;
        const double scale = kBins / extent;
        Bin bins[kBins];
        for (auto& b : bins) {
          b.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
          b.hi = -b.lo;
          b.count = 0;
        }
        for (int i = 0; i < task.count; ++i) {
          const int b = binOf(centre[items[i]][axis] - clo[axis], scale);
          bins[b].lo = bins[b].lo.cwiseMin(lo[items[i]]);
          bins[b].hi = bins[b].hi.cwiseMax(hi[items[i]]);
          ++bins[b].count;
        }
        double right_cost[kBins];
        Eigen::Vector3d rlo = bins[kBins - 1].lo, rhi = bins[kBins - 1].hi;
        int rcount = 0;
        for (int b = kBins - 1; b > 0; --b) {
          rlo = rlo.cwiseMin(bins[b].lo);
          rhi = rhi.cwiseMax(bins[b].hi);
          rcount += bins[b].count;
          right_cost[b] = rcount > 0 ? area(rlo, rhi) * rcount : 0.0;
        }
        Eigen::Vector3d llo = bins[0].lo, lhi = bins[0].hi;
        int lcount = 0;
        for (int b = 1; b < kBins; ++b) { // split between bin b - 1 and bin b
          llo = llo.cwiseMin(bins[b - 1].lo);
          lhi = lhi.cwiseMax(bins[b - 1].hi);
          lcount += bins[b - 1].count;
          if (lcount == 0 || lcount == task.count)
            continue;
          const double cost = area(llo, lhi) * lcount + right_cost[b];
          if (cost < best) {
            best = cost;
            best_axis = axis;
            best_split = b;
          }
        }
      }
      const double parent_area = area(blo, bhi);
      const double split_cost = traversal_cost + (parent_area > 0.0 ? best / parent_area : 0.0);
      if (best_axis < 0) {
        leaf = task.count <= max_leaf; // all centroids coincide: split by position
      } else if (task.count <= max_leaf && task.count <= split_cost) {
        leaf = true;
      } else {
        const double scale = kBins / (chi[best_axis] - clo[best_axis]);
        const auto right =
          std::partition(order.begin() + task.first, order.begin() + task.first + task.count,
                         [&](int i) { return binOf(centre[i][best_axis] - clo[best_axis], scale) < best_split; });
        mid = static_cast<int>(right - order.begin());
      }
    } else if (!leaf) {
      // Deep: median split on the longest centroid axis (ties by index), which bounds the depth.
      int axis = 0;
      (chi - clo).maxCoeff(&axis);
      std::nth_element(order.begin() + task.first, order.begin() + mid, order.begin() + task.first + task.count,
                       [&](int a, int b) {
                         return centre[a][axis] < centre[b][axis] || (centre[a][axis] == centre[b][axis] && a < b);
                       });
    }
    if (!leaf) {
      const int left = static_cast<int>(bin.size());
      bin[task.node].left = left;
      bin[task.node].right = left + 1;
      bin.emplace_back();
      bin.emplace_back();
      tasks.push_back({left + 1, mid, task.first + task.count - mid, task.depth + 1});
      tasks.push_back({left, task.first, mid - task.first, task.depth + 1});
    }
  }

  // 2. Collapsed to wide nodes; 8-wide: choosing which binary nodes become nodes so that the summed area of the nodes
  // (the expected number of node visits) is least (dynamic programming after Ylitie 2017, "Efficient incoherent ray
  // traversal on GPUs through compressed wide BVHs"; the leaves stay as they are). cost[b][i - 1] is the least area
  // of the subtree b spread over at most i slots of a node, use[b][i - 1] how: 0 for b itself in one slot (as a
  // leaf or a node), otherwise the slots given to the left child, slots[b][i - 1] the slots used.
  const int nb = static_cast<int>(bin.size());
  std::vector<std::array<double, kWidth>> cost(nb);
  std::vector<std::array<std::uint8_t, kWidth>> use(nb), slots(nb);
  for (int b = nb - 1; b >= 0; --b) { // children come after their parent
    const Binary& node = bin[b];
    if (node.left < 0) {
      cost[b].fill(0.0);
      use[b].fill(0);
      slots[b].fill(1);
      continue;
    }
    // The children spread over j slots, j = 2 .. kWidth.
    double spread[kWidth + 1];
    int spread_left[kWidth + 1];
    for (int j = 2; j <= width; ++j) {
      spread[j] = std::numeric_limits<double>::infinity();
      spread_left[j] = 1;
      for (int k = 1; k < j; ++k) {
        const double c = cost[node.left][k - 1] + cost[node.right][j - k - 1];
        if (c < spread[j]) {
          spread[j] = c;
          spread_left[j] = k;
        }
      }
    }
    cost[b][0] = area(node.lo, node.hi) + spread[width];
    use[b][0] = 0;
    slots[b][0] = 1;
    for (int i = 2; i <= width; ++i) {
      const bool spread_better = spread[i] < cost[b][i - 2];
      cost[b][i - 1] = spread_better ? spread[i] : cost[b][i - 2];
      use[b][i - 1] = spread_better ? static_cast<std::uint8_t>(spread_left[i]) : use[b][i - 2];
      slots[b][i - 1] = spread_better ? static_cast<std::uint8_t>(i) : slots[b][i - 2];
    }
  }
  // The roots of the subtree b given i slots.
  auto gather = [&](auto& self, int b, int i, int* out, int& m) -> void {
    const int k = use[b][i - 1];
    if (k == 0) {
      out[m++] = b;
      return;
    }
    const int j = slots[b][i - 1];
    self(self, bin[b].left, k, out, m);
    self(self, bin[b].right, j - k, out, m);
  };
  bvh.nodes.reserve(bin.size() / 4 + 1);
  auto collapse = [&](auto& self, int b, int depth) -> std::uint32_t {
    bvh.depth = std::max(bvh.depth, depth);
    const auto index = static_cast<std::uint32_t>(bvh.nodes.size());
    bvh.nodes.emplace_back();
    int kids[kWidth] = {b};
    int m = 1;
    if (bin[b].left >= 0 && width == 4) {
      // 4-wide (the analytic shapes): the inner child of largest area is replaced by its children while < 4
      // (the least summed area made a sweep of the office ~ 20 % slower).
      kids[0] = bin[b].left;
      kids[1] = bin[b].right;
      m = 2;
      while (m < width) {
        int widest = -1;
        for (int i = 0; i < m; ++i)
          if (bin[kids[i]].left >= 0 &&
              (widest < 0 || area(bin[kids[i]].lo, bin[kids[i]].hi) > area(bin[kids[widest]].lo, bin[kids[widest]].hi)))
            widest = i;
        if (widest < 0)
          break;
        const int k = kids[widest];
        kids[widest] = bin[k].left;
        kids[m++] = bin[k].right;
      }
    } else if (bin[b].left >= 0) {
      m = 0;
      // As cost[b][0] chose: the children over all width slots.
      int best_k = 1;
      double best = std::numeric_limits<double>::infinity();
      for (int k = 1; k < width; ++k) {
        const double c = cost[bin[b].left][k - 1] + cost[bin[b].right][width - k - 1];
        if (c < best) {
          best = c;
          best_k = k;
        }
      }
      gather(gather, bin[b].left, best_k, kids, m);
      gather(gather, bin[b].right, width - best_k, kids, m);
    }
    Node node;
    for (int i = 0; i < kWidth; ++i) {
      for (int axis = 0; axis < 3; ++axis) {
        constexpr float kInf = std::numeric_limits<float>::infinity(); // empty: inverted, entered at +inf
        node.bounds[axis][i] = i < m ? toFloat(bin[kids[i]].lo[axis], false) : kInf;
        node.bounds[axis + 3][i] = i < m ? toFloat(bin[kids[i]].hi[axis], true) : -kInf;
      }
      node.child[i] = 0;
      node.count[i] = 0;
      if (i >= m)
        continue;
      if (bin[kids[i]].left >= 0) {
        node.child[i] = self(self, kids[i], depth + 1);
      } else {
        node.child[i] = static_cast<std::uint32_t>(bin[kids[i]].first);
        node.count[i] = static_cast<std::uint32_t>(bin[kids[i]].count);
      }
    }
    bvh.nodes[index] = node;
    return index;
  };
  collapse(collapse, 0, 1);
}

void
RayCaster::build(std::vector<Shape> shapes)
{
  shapes_ = std::move(shapes);
  std::vector<Eigen::Vector3d> plo, phi, tlo, thi;
  std::vector<int> pid, tid;
  for (std::size_t i = 0; i < shapes_.size(); ++i) {
    Shape& s = shapes_[i];
    s.prepare();
    Eigen::Vector3d lo = s.o, hi = s.o;
    shapeBounds(s, lo, hi);
    const bool tri = s.type == Shape::Type::triangle;
    (tri ? tlo : plo).push_back(lo);
    (tri ? thi : phi).push_back(hi);
    (tri ? tid : pid).push_back(static_cast<int>(i));
  }
  std::vector<int> order;
  buildBvh(prim_bvh_, order, plo, phi, kPrimMaxLeaf, kPrimTraversalCost, kPrimWidth);
  prims_.clear();
  prim_index_.clear();
  for (const int k : order) {
    prims_.push_back(shapes_[pid[k]]);
    prim_index_.push_back(pid[k]);
  }
  buildBvh(tri_bvh_, order, tlo, thi, kTriMaxLeaf, kTriTraversalCost, kWidth);
  // Each leaf's triangles into consecutive groups of 4 (in node order, so that a subtree's groups are close).
  tri_groups_.clear();
  tri_groups_.reserve(order.size() / 2 + 1);
  for (Node& node : tri_bvh_.nodes)
    for (int c = 0; c < kWidth; ++c) {
      if (node.count[c] == 0)
        continue;
      const auto first = static_cast<std::uint32_t>(tri_groups_.size());
      for (std::uint32_t i = 0; i < node.count[c]; i += 4) {
        TriangleGroup g;
        std::memset(&g, 0, sizeof g);
        for (std::uint32_t lane = 0; lane < 4; ++lane) {
          g.face[lane] = -1;
          g.index[lane] = -1;
          if (i + lane >= node.count[c])
            continue;
          const int id = tid[order[node.child[c] + i + lane]];
          const Shape& s = shapes_[id];
          for (int k = 0; k < 3; ++k) {
            g.o[k][lane] = s.o[k];
            g.e1[k][lane] = s.e1[k];
            g.e2[k][lane] = s.e2[k];
          }
          g.face[lane] = s.face;
          g.index[lane] = id;
        }
        tri_groups_.push_back(g);
      }
      node.child[c] = first;
      node.count[c] = static_cast<std::uint32_t>(tri_groups_.size()) - first;
    }
}

bool
RayCaster::hitGroup(const TriangleGroup& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit)
{
  // Two lanes at a time (SSE2), each lane exactly hitTriangle()'s expressions: the cross products component by
  // component as Eigen writes them, the dot products summed left to right, no contraction into fused operations.
  bool found = false;
  const double dx = d.x(), dy = d.y(), dz = d.z();
  for (int h = 0; h < 4; h += 2) {
    auto load = [&](const double(&row)[4]) {
      Double2 v;
      std::memcpy(&v, row + h, sizeof v);
      return v;
    };
    const Double2 e1x = load(g.e1[0]), e1y = load(g.e1[1]), e1z = load(g.e1[2]);
    const Double2 e2x = load(g.e2[0]), e2y = load(g.e2[1]), e2z = load(g.e2[2]);
    const Double2 pvx = dy * e2z - dz * e2y, pvy = dz * e2x - dx * e2z, pvz = dx * e2y - dy * e2x;
    const Double2 det = (e1x * pvx + e1y * pvy) + e1z * pvz;
    const Double2 inv = 1.0 / det;
    const Double2 tvx = o.x() - load(g.o[0]), tvy = o.y() - load(g.o[1]), tvz = o.z() - load(g.o[2]);
    const Double2 a = ((tvx * pvx + tvy * pvy) + tvz * pvz) * inv;
    const Double2 qvx = tvy * e1z - tvz * e1y, qvy = tvz * e1x - tvx * e1z, qvz = tvx * e1y - tvy * e1x;
    const Double2 b = ((dx * qvx + dy * qvy) + dz * qvz) * inv;
    const Double2 t = ((e2x * qvx + e2y * qvy) + e2z * qvz) * inv;
    // hitTriangle()'s rejections (a NaN passes the same ones there: compared the same way here).
    const Long2 reject =
      ((det < 1e-14) & (det > -1e-14)) | (a < 0.0) | (a > 1.0) | (b < 0.0) | (a + b > 1.0) | (t <= kEps);
    for (int m = laneMask2(~reject); m != 0; m &= m - 1) {
      const int lane = h + __builtin_ctz(static_cast<unsigned>(m));
      const double tl = t[lane - h];
      if (better(tl, g.index[lane], hit)) {
        accept(tl, g.face[lane], g.index[lane], hit);
        found = true;
      }
    }
  }
  return found;
}

template<int kLanes, class LeafTest, class LeafPrefetch>
void
RayCaster::traverse(const Bvh& bvh, const RayData& ray, RayHit& hit, LeafTest&& leaf, LeafPrefetch&& prefetch)
{
  if (bvh.nodes.empty())
    return;
  const Node* nodes = bvh.nodes.data();
  Float4 o_near[3], o_far[3], inv[3];
  for (int k = 0; k < 3; ++k) {
    o_near[k] = Float4{} + ray.o_near[k];
    o_far[k] = Float4{} + ray.o_far[k];
    inv[k] = Float4{} + ray.inv[k];
  }
  float t_max = floatAbove(hit.t);
  struct Entry
  {
    std::uint32_t child, count;
    float t;
  };
  Entry stack[kStackSize];
  int top = 0;
  std::uint32_t child = 0, count = 0; // the root
  for (;;) {
    if (count == 0) {
      // Inner node: the children's slabs, 4 at a time.
      const Node& node = nodes[child];
      const auto* rows = reinterpret_cast<const Float4*>(node.bounds);
      Float4 t0[kLanes / 4];
      int mask = 0;
      for (int h = 0; h < kLanes / 4; ++h) {
        Float4 enter_max = Float4{}, leave_min = Float4{} + t_max;
        for (int k = 0; k < 3; ++k) {
          const Float4 enter = (rows[2 * ray.near[k] + h] - o_near[k]) * inv[k];
          const Float4 leave = (rows[2 * ray.far[k] + h] - o_far[k]) * inv[k];
          enter_max = enter > enter_max ? enter : enter_max; // in this order a NaN (see RayData) is ignored
          leave_min = leave < leave_min ? leave : leave_min;
        }
        const Int4 lanes = enter_max <= leave_min * kWiden;
        mask |= laneMask(lanes) << (4 * h);
        t0[h] = enter_max;
      }
      if (mask != 0) {
        // Fetch all children hit at once, so that the cache misses overlap (the ones visited later hit).
        if constexpr (!std::is_null_pointer_v<std::decay_t<LeafPrefetch>>) {
          for (int m = mask; m != 0; m &= m - 1) {
            const int k = __builtin_ctz(static_cast<unsigned>(m));
            if (node.count[k] == 0) {
              const char* next = reinterpret_cast<const char*>(nodes + node.child[k]);
              for (std::size_t line = 0; line < sizeof(Node); line += 64)
                __builtin_prefetch(next + line);
            } else {
              prefetch(node.child[k], node.count[k]);
            }
          }
        }
        if ((mask & (mask - 1)) == 0) { // one child
          const int k = __builtin_ctz(static_cast<unsigned>(mask));
          child = node.child[k];
          count = node.count[k];
          continue;
        }
        // Several: sorted by entry distance (t0 >= 0 orders like its bits; the lane in the low 3 bits), the
        // farther ones onto the stack, farthest first, and continue with the nearest.
        std::uint32_t bits[kLanes];
        std::memcpy(bits, t0, sizeof bits);
        std::uint32_t key[kLanes];
        int n = 0;
        if constexpr (kLanes == 4) { // a sorting network (misses last)
          for (int k = 0; k < 4; ++k)
            key[k] = (mask >> k & 1) != 0 ? (bits[k] & ~7u) | static_cast<std::uint32_t>(k) : ~0u;
          auto order = [&](int i, int j) {
            const std::uint32_t lo = std::min(key[i], key[j]), hi = std::max(key[i], key[j]);
            key[i] = lo;
            key[j] = hi;
          };
          order(0, 1);
          order(2, 3);
          order(0, 2);
          order(1, 3);
          order(1, 2);
          n = (0x4332322132212110ULL >> (4 * mask)) & 0xF; // popcount of 4 bits
        } else {                                           // insertion (mostly 2 or 3 children)
          for (int m = mask; m != 0; m &= m - 1) {
            const int k = __builtin_ctz(static_cast<unsigned>(m));
            const std::uint32_t v = (bits[k] & ~7u) | static_cast<std::uint32_t>(k);
            int i = n++;
            for (; i > 0 && key[i - 1] > v; --i)
              key[i] = key[i - 1];
            key[i] = v;
          }
        }
        float t[kLanes];
        std::memcpy(t, t0, sizeof t);
        for (int i = n - 1; i > 0; --i) {
          const std::uint32_t k = key[i] & 7;
          stack[top++] = {node.child[k], node.count[k], t[k]};
        }
        child = node.child[key[0] & 7];
        count = node.count[key[0] & 7];
        continue;
      }
    } else if (leaf(child, count)) {
      t_max = floatAbove(hit.t);
    }
    // Next from the stack, skipping children entered beyond the closest hit so far.
    const float limit = t_max * kWiden;
    do {
      if (top == 0)
        return;
      --top;
    } while (!(stack[top].t <= limit));
    child = stack[top].child;
    count = stack[top].count;
  }
}

RayHit
RayCaster::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t, int hint) const
{
  if (shapes_.empty())
    return RayHit{};
  // The node test needs a finite origin and some direction component with a float inverse (RayData).
  if (!o.allFinite() || !(d.cwiseAbs().maxCoeff() >= 1e-30))
    return castBruteForce(o, d, max_t);
  RayHit hit;
  hit.t = max_t;
  if (hint >= 0 && hint < static_cast<int>(shapes_.size()))
    hitShape(shapes_[hint], o, d, hit, hint);
  const RayData ray(o, d);
  traverse<kPrimWidth>(
    prim_bvh_, ray, hit,
    [&](std::uint32_t first, std::uint32_t count) {
      bool found = false;
      for (std::uint32_t i = first; i < first + count; ++i)
        if (prim_index_[i] != hint) // tested already, with the same result
          found |= hitShape(prims_[i], o, d, hit, prim_index_[i]);
      return found;
    },
    nullptr); // few shapes, in cache: no prefetching
  traverse<kWidth>(
    tri_bvh_, ray, hit,
    [&](std::uint32_t first, std::uint32_t count) {
      bool found = false;
      for (std::uint32_t i = first; i < first + count; ++i) // the hint again: same result, not better
        found |= hitGroup(tri_groups_[i], o, d, hit);
      return found;
    },
    [&](std::uint32_t first, std::uint32_t count) {
      const auto* p = reinterpret_cast<const char*>(tri_groups_.data() + first);
      const auto* end = reinterpret_cast<const char*>(tri_groups_.data() + first + count);
      for (; p < end; p += 64)
        __builtin_prefetch(p);
    });
  if (hit.face < 0)
    return RayHit{};
  return hit;
}

RayHit
RayCaster::castBruteForce(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t) const
{
  RayHit hit;
  hit.t = max_t;
  for (std::size_t i = 0; i < shapes_.size(); ++i)
    hitShape(shapes_[i], o, d, hit, static_cast<int>(i));
  if (hit.face < 0)
    return RayHit{};
  return hit;
}

} // namespace roomscan
