// SPDX-License-Identifier: BSD-3-Clause
// The SSE2 kernels of the plane extractor against their scalar twins, for every tail length 0..67: counts, masks
// and cell coordinates equal, and every sum equal bit for bit (the scalar twins emulate the four lanes).
#include <roomscan/segmentation/impl/grid_plane_kernels.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace {

namespace kernels = roomscan::kernels;

#if defined(ROOMSCAN_HAVE_SSE2_KERNELS)

constexpr int kMaxTail = 67;

std::uint32_t
bits(float v)
{
  std::uint32_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

std::uint64_t
bits(double v)
{
  std::uint64_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

/** Points scattered about a tilted plane through p0 (a cell's worth: about 0.2 m), noise sigma 1 cm. */
std::vector<Eigen::Vector3f>
pointsNearPlane(std::mt19937& rng, int n, const Eigen::Vector3f& normal, const Eigen::Vector3f& p0)
{
  std::uniform_real_distribution<float> in_plane(-0.1f, 0.1f);
  std::normal_distribution<float> off(0.0f, 0.01f);
  const Eigen::Vector3f u = normal.unitOrthogonal(), v = normal.cross(u);
  std::vector<Eigen::Vector3f> pts(static_cast<std::size_t>(n) + 1); // (one more: a kernel must not read it)
  for (auto& p : pts)
    p = p0 + in_plane(rng) * u + in_plane(rng) * v + off(rng) * normal;
  pts.resize(static_cast<std::size_t>(n));
  return pts;
}

struct Case
{
  std::vector<Eigen::Vector3f> pts;
  Eigen::Vector3f normal, ref;
  float dr, band;
};

Case
makeCase(std::mt19937& rng, int n)
{
  Case c;
  c.normal = Eigen::Vector3f(0.3f, -0.5f, 0.8f).normalized();
  const Eigen::Vector3f p0(1.7f, -2.3f, 0.9f);
  c.pts = pointsNearPlane(rng, n, c.normal, p0);
  c.ref = p0 + Eigen::Vector3f(0.01f, 0.02f, -0.03f);
  c.dr = c.normal.dot(p0) - c.normal.dot(c.ref);
  c.band = 0.012f; // about a third of the points fall outside
  return c;
}

void
expectSameSums(const kernels::RawSums& a, const kernels::RawSums& b, int n, const char* what)
{
  for (int k = 0; k < 11; ++k)
    EXPECT_EQ(bits(a.v[k]), bits(b.v[k]))
      << what << ", n = " << n << ", sum " << k << ": " << a.v[k] << " vs " << b.v[k];
}

TEST(GridPlaneKernels, BandSumsAndCountAgreeBitForBit)
{
  std::mt19937 rng(1);
  for (int n = 0; n <= kMaxTail; ++n) {
    const Case c = makeCase(rng, n);
    std::vector<int> mark_sse(n, 7), mark_scalar(n, 7);
    const auto a = kernels::sse2::bandSums(c.pts.data(), n, c.ref, c.normal, c.dr, c.band, mark_sse.data(), 3);
    const auto b = kernels::scalar::bandSums(c.pts.data(), n, c.ref, c.normal, c.dr, c.band, mark_scalar.data(), 3);
    expectSameSums(a, b, n, "bandSums");
    EXPECT_EQ(mark_sse, mark_scalar) << "n = " << n;
    // The count is the number of marked points, and what bandCount gives.
    int marked = 0;
    for (int m : mark_scalar) {
      EXPECT_TRUE(m == 3 || m == -1);
      marked += m == 3;
    }
    EXPECT_EQ(static_cast<int>(a.v[0]), marked);
    EXPECT_EQ(kernels::sse2::bandCount(c.pts.data(), n, c.ref, c.normal, c.dr, c.band), marked) << "n = " << n;
    EXPECT_EQ(kernels::scalar::bandCount(c.pts.data(), n, c.ref, c.normal, c.dr, c.band), marked) << "n = " << n;
    // Without marks: the same sums.
    expectSameSums(kernels::sse2::bandSums(c.pts.data(), n, c.ref, c.normal, c.dr, c.band), a, n, "no marks");
  }
}

TEST(GridPlaneKernels, LabelSumsAgreeBitForBit)
{
  std::mt19937 rng(2);
  for (int n = 0; n <= kMaxTail; ++n) {
    const Case c = makeCase(rng, n);
    std::vector<int> labels(n);
    std::uniform_int_distribution<int> label(0, 2), run(1, 9);
    for (int i = 0; i < n;) { // in runs, as in a cell
      const int l = label(rng), len = run(rng);
      for (int k = 0; k < len && i < n; ++k)
        labels[i++] = l;
    }
    for (int want = 0; want < 3; ++want) {
      const auto a = kernels::sse2::labelSums(c.pts.data(), n, c.ref, labels.data(), want);
      const auto b = kernels::scalar::labelSums(c.pts.data(), n, c.ref, labels.data(), want);
      expectSameSums(a, b, n, "labelSums");
      int count = 0;
      for (int l : labels)
        count += l == want;
      EXPECT_EQ(static_cast<int>(a.v[0]), count);
    }
  }
}

TEST(GridPlaneKernels, HypothesisScoresAgreeBitForBit)
{
  std::mt19937 rng(3);
  for (int n = 0; n <= kernels::kScorePoints; ++n) {
    const Case c = makeCase(rng, n);
    kernels::ScoreSet s;
    s.n = n;
    for (int i = 0; i < n; ++i) {
      s.x[i] = c.pts[i].x();
      s.y[i] = c.pts[i].y();
      s.z[i] = c.pts[i].z();
    }
    const float d = c.normal.dot(c.ref) + c.dr;
    for (bool msac : {true, false}) {
      int in_a = -1, in_b = -2;
      const double a = kernels::sse2::scoreHypothesis(s, c.normal, d, c.band, msac, in_a);
      const double b = kernels::scalar::scoreHypothesis(s, c.normal, d, c.band, msac, in_b);
      EXPECT_EQ(bits(a), bits(b)) << "n = " << n << (msac ? " msac" : " distance sum");
      EXPECT_EQ(in_a, in_b) << "n = " << n;
      EXPECT_GE(in_a, 0);
      EXPECT_LE(in_a, n);
    }
  }
}

TEST(GridPlaneKernels, HalfPlaneTestsAgree)
{
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (std::size_t n = 4; n <= 68; n += 4) {
    std::vector<float> nx(n), ny(n), c(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float a = static_cast<float>(2 * M_PI * static_cast<double>(i) / static_cast<double>(n));
      nx[i] = -std::cos(a); // inward normals of a regular polygon of radius about 0.8
      ny[i] = -std::sin(a);
      c[i] = -0.8f;
    }
    int inside = 0;
    for (int k = 0; k < 200; ++k) {
      const float qx = u(rng), qy = u(rng), margin = 0.05f * u(rng);
      const bool a = kernels::sse2::outsideAnyHalfPlane(nx.data(), ny.data(), c.data(), n, qx, qy, margin);
      const bool b = kernels::scalar::outsideAnyHalfPlane(nx.data(), ny.data(), c.data(), n, qx, qy, margin);
      EXPECT_EQ(a, b) << n << " half-planes, q = " << qx << ", " << qy;
      inside += !a;
    }
    EXPECT_GT(inside, 50); // both outcomes were tested
    EXPECT_LT(inside, 190);
  }
}

TEST(GridPlaneKernels, InlierBoundsAgreeBitForBit)
{
  std::mt19937 rng(5);
  for (int n = 0; n <= kMaxTail; ++n) {
    const Case c = makeCase(rng, n + 9);
    std::vector<int> in(n);
    std::uniform_int_distribution<int> any(0, n + 8);
    for (int& k : in)
      k = any(rng);
    const Eigen::Vector3f u = c.normal.unitOrthogonal();
    const kernels::PlaneFrame f{c.normal, u, c.normal.cross(u), c.ref, c.normal.dot(c.ref)};
    std::vector<int> in_a = in, in_b = in;
    kernels::InlierBounds a, b;
    const std::size_t kept_a = kernels::sse2::boundInliers(c.pts.data(), f, 0.01f, in_a.data(), in.size(), a);
    const std::size_t kept_b = kernels::scalar::boundInliers(c.pts.data(), f, 0.01f, in_b.data(), in.size(), b);
    ASSERT_EQ(kept_a, kept_b) << "n = " << n;
    EXPECT_EQ(in_a, in_b) << "n = " << n;
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(bits(a.lo[k]), bits(b.lo[k])) << "n = " << n;
      EXPECT_EQ(bits(a.hi[k]), bits(b.hi[k])) << "n = " << n;
    }
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(bits(a.box_min[k]), bits(b.box_min[k])) << "n = " << n;
      EXPECT_EQ(bits(a.box_max[k]), bits(b.box_max[k])) << "n = " << n;
    }
    EXPECT_EQ(bits(a.sq), bits(b.sq)) << "n = " << n;
    // The kept ones are exactly those within the distance, in their order.
    std::vector<int> expected;
    for (int k : in)
      if (std::abs(kernels::tail::dot3(c.normal, c.pts[k].x(), c.pts[k].y(), c.pts[k].z()) - f.d) <= 0.01f)
        expected.push_back(k);
    in_a.resize(kept_a);
    EXPECT_EQ(in_a, expected) << "n = " << n;
  }
}

TEST(GridPlaneKernels, TrimmingMasksAgree)
{
  std::mt19937 rng(6);
  for (int n = 0; n <= kMaxTail; ++n) {
    const Case c = makeCase(rng, 4);
    const Eigen::Vector3f* const q[4] = {&c.pts[0], &c.pts[1], &c.pts[2], &c.pts[3]};
    for (bool by_ray : {false, true}) {
      const kernels::TrimBound t{
        c.normal, Eigen::Vector3f(0.2f, 0.1f, 1.4f), c.normal.dot(c.ref) + c.dr, 0.015f, 0.0005f * n, 0.0004f, by_ray};
      std::size_t cap_a = 0, cap_b = 0;
      const int a = kernels::sse2::trimKeep4(q, t, cap_a), b = kernels::scalar::trimKeep4(q, t, cap_b);
      EXPECT_EQ(a, b) << "case " << n;
      EXPECT_EQ(cap_a, cap_b) << "case " << n;
      // The tail's test (the refit's scalar loop) keeps the same points.
      for (int l = 0; l < 4; ++l) {
        bool in_cap = false;
        EXPECT_EQ(kernels::tail::trimKeep(*q[l], t, in_cap), ((a >> l) & 1) != 0) << "case " << n << ", lane " << l;
      }
    }
  }
}

TEST(GridPlaneKernels, NearestTwoPlanesAgreeBitForBit)
{
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (int n_planes = 1; n_planes <= 27; ++n_planes) {
    const Case c = makeCase(rng, 4);
    std::vector<Eigen::Vector4f> planes(n_planes);
    for (auto& p : planes) { // planes through points near the four, in all directions
      const Eigen::Vector3f nrm = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
      const Eigen::Vector3f through(c.ref.x() + 0.02f * g(rng), c.ref.y() + 0.02f * g(rng), c.ref.z() + 0.02f * g(rng));
      p = Eigen::Vector4f(nrm.x(), nrm.y(), nrm.z(),
                          nrm.x() * through.x() + nrm.y() * through.y() + nrm.z() * through.z());
    }
    float f[12]; // the four points, packed
    for (int l = 0; l < 4; ++l)
      for (int a = 0; a < 3; ++a)
        f[3 * l + a] = c.pts[l][a];
    const kernels::NearestTwo a = kernels::sse2::nearestTwo4(f, planes.data(), n_planes, 0.05f);
    const kernels::NearestTwo b = kernels::scalar::nearestTwo4(f, planes.data(), n_planes, 0.05f);
    for (int l = 0; l < 4; ++l) {
      EXPECT_EQ(bits(a.best[l]), bits(b.best[l])) << n_planes << " planes, lane " << l;
      EXPECT_EQ(bits(a.second[l]), bits(b.second[l])) << n_planes << " planes, lane " << l;
      EXPECT_EQ(a.who[l], b.who[l]) << n_planes << " planes, lane " << l;
      EXPECT_LE(a.best[l], a.second[l]);
    }
  }
}

TEST(GridPlaneKernels, CellCoordinatesAgree)
{
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> near(-3.0f, 3.0f);
  std::uniform_int_distribution<int> kind(0, 9);
  const float inv = 1.0f / 0.2f, limit = 1048575.0f;
  for (int n = 0; n <= kMaxTail; ++n) {
    float f[12];
    for (int l = 0; l < 4; ++l)
      for (int a = 0; a < 3; ++a) {
        const int k = kind(rng);
        // Mostly in one cell (runs), some far, some on a cell border, some out of range or not finite.
        f[3 * l + a] = k < 5   ? 0.21f + 0.001f * static_cast<float>(l)
                       : k < 7 ? near(rng)
                       : k < 8 ? -0.4f
                       : k < 9 ? 3e6f
                               : std::numeric_limits<float>::quiet_NaN();
      }
    const std::int32_t last[3] = {1, n % 2, -2};
    std::int32_t ka[3][4], kb[3][4];
    int same_a = -1, same_b = -2;
    const int valid_a = kernels::sse2::cellCoords4(f, inv, limit, last, ka, same_a);
    const int valid_b = kernels::scalar::cellCoords4(f, inv, limit, last, kb, same_b);
    ASSERT_EQ(valid_a, valid_b) << "case " << n;
    EXPECT_EQ(same_a, same_b) << "case " << n;
    for (int l = 0; l < 4; ++l)
      if ((valid_a >> l) & 1)
        for (int a = 0; a < 3; ++a) {
          EXPECT_EQ(ka[a][l], kb[a][l]) << "case " << n << ", lane " << l;
          EXPECT_EQ(kb[a][l], static_cast<std::int32_t>(std::floor(f[3 * l + a] * inv)));
        }
  }
}

TEST(GridPlaneKernels, PointLoadsAgree)
{
  using Padded = pcl::PointXYZ; // PCL_ADD_POINT4D's layout
  struct Plain
  {
    float x, y, z;
  };
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> coord(-50.0f, 50.0f);
  std::uniform_int_distribution<int> kind(0, 7);
  const Eigen::Vector3f ref(12.5f, -3.25f, 1.125f);
  kernels::sse2::PointSum sum_a;
  kernels::scalar::PointSum sum_b;
  for (int n = 0; n <= kMaxTail; ++n) {
    Padded p{};
    for (int a = 0; a < 3; ++a) {
      const int k = kind(rng);
      p.data[a] = k == 0   ? std::numeric_limits<float>::quiet_NaN()
                  : k == 1 ? -std::numeric_limits<float>::infinity()
                           : coord(rng);
    }
    p.data[3] = std::numeric_limits<float>::quiet_NaN(); // the fourth lane is never read as a coordinate
    const Plain q{p.x, p.y, p.z};
    const auto va = kernels::sse2::loadXyz(p), vq = kernels::sse2::loadXyz(q);
    const auto vb = kernels::scalar::loadXyz(p);
    const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    EXPECT_EQ(kernels::sse2::isFinite(va), finite) << "case " << n;
    EXPECT_EQ(kernels::sse2::isFinite(vq), finite) << "case " << n;
    EXPECT_EQ(kernels::scalar::isFinite(vb), finite) << "case " << n;
    if (!finite)
      continue;
    float ca[3], cb[3];
    kernels::sse2::centreTo(va, ref, ca);
    kernels::scalar::centreTo(vb, ref, cb);
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(bits(ca[a]), bits(cb[a])) << "case " << n;
    sum_a.add(va);
    sum_b.add(vb);
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(bits(sum_a.value()[a]), bits(sum_b.value()[a])) << "case " << n;
  }
}

TEST(GridPlaneKernels, PointBoundsAndBoxTestsAgree)
{
  // The bounds of the finite points (the fourth lane, NaN here, never counts) and the closed box test, the same in
  // both twins, with the extremes of float and subnormals among the points.
  using Padded = pcl::PointXYZ;
  const float big = std::numeric_limits<float>::max(), tiny = std::numeric_limits<float>::denorm_min();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coord(-50.0f, 50.0f);
  std::uniform_int_distribution<int> kind(0, 9);
  const Eigen::Vector3f lo(-20.0f, -big, tiny), hi(20.0f, 30.0f, big);
  kernels::sse2::PointBounds bounds_a;
  kernels::scalar::PointBounds bounds_b;
  Eigen::Vector3f lowest = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), highest = -lowest;
  for (int n = 0; n <= kMaxTail; ++n) {
    Padded p{};
    for (int a = 0; a < 3; ++a) {
      const int k = kind(rng);
      p.data[a] = k == 0 ? big : k == 1 ? -big : k == 2 ? tiny : k == 3 ? -tiny : k == 4 ? lo[a] : coord(rng);
    }
    p.data[3] = std::numeric_limits<float>::quiet_NaN();
    const auto va = kernels::sse2::loadXyz(p);
    const auto vb = kernels::scalar::loadXyz(p);
    const Eigen::Vector3f x = p.getVector3fMap();
    const bool inside = (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
    EXPECT_EQ(kernels::sse2::inBox(va, lo, hi), inside) << "case " << n;
    EXPECT_EQ(kernels::scalar::inBox(vb, lo, hi), inside) << "case " << n;
    bounds_a.add(va);
    bounds_b.add(vb);
    lowest = lowest.cwiseMin(x);
    highest = highest.cwiseMax(x);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(bits(bounds_a.min()[a]), bits(lowest[a])) << "case " << n;
      EXPECT_EQ(bits(bounds_b.min()[a]), bits(lowest[a])) << "case " << n;
      EXPECT_EQ(bits(bounds_a.max()[a]), bits(highest[a])) << "case " << n;
      EXPECT_EQ(bits(bounds_b.max()[a]), bits(highest[a])) << "case " << n;
    }
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Padded bad(nan, 0.0f, 1.0f);
  EXPECT_FALSE(kernels::sse2::inBox(kernels::sse2::loadXyz(bad), lo, hi));
  EXPECT_FALSE(kernels::scalar::inBox(kernels::scalar::loadXyz(bad), lo, hi));
}

TEST(GridPlaneKernels, BandsAreOpenAndBoundsClosedAtTheirThreshold)
{
  // On the plane z = 0 the residual of a point is its z exactly: 0 x + (0 y + 1 z) - 0.
  const Eigen::Vector3f up = Eigen::Vector3f::UnitZ(), origin = Eigen::Vector3f::Zero();
  const float band = 0.05f, below = std::nextafter(band, 0.0f), above = std::nextafter(band, 1.0f);
  for (int n : {4, 5}) { // through the four lanes, and through the tail
    for (const auto& [z, in_band] : {std::pair{band, false}, {below, true}, {-band, false}, {-below, true}}) {
      std::vector<Eigen::Vector3f> pts(n, Eigen::Vector3f(0.1f, -0.2f, 0.0f));
      pts[n - 1].z() = z; // the last one is the tail's when n = 5
      const int expected = n - 1 + (in_band ? 1 : 0);
      EXPECT_EQ(static_cast<int>(kernels::sse2::bandSums(pts.data(), n, origin, up, 0.0f, band).v[0]), expected);
      EXPECT_EQ(static_cast<int>(kernels::scalar::bandSums(pts.data(), n, origin, up, 0.0f, band).v[0]), expected);
      EXPECT_EQ(kernels::sse2::bandCount(pts.data(), n, origin, up, 0.0f, band), expected) << "z = " << z;
      EXPECT_EQ(kernels::scalar::bandCount(pts.data(), n, origin, up, 0.0f, band), expected) << "z = " << z;
    }
    // A plane's bounds keep the points at max_dist (closed), not those one ulp beyond.
    for (const auto& [z, kept] : {std::pair{band, true}, {above, false}, {-band, true}, {-above, false}}) {
      std::vector<Eigen::Vector3f> pts(n, Eigen::Vector3f(0.1f, -0.2f, 0.0f));
      pts[n - 1].z() = z;
      std::vector<int> in(n);
      for (int k = 0; k < n; ++k)
        in[k] = k;
      const kernels::PlaneFrame f{up, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), origin, 0.0f};
      std::vector<int> in_b = in;
      kernels::InlierBounds a, b;
      EXPECT_EQ(kernels::sse2::boundInliers(pts.data(), f, band, in.data(), in.size(), a), n - 1 + (kept ? 1u : 0u));
      EXPECT_EQ(kernels::scalar::boundInliers(pts.data(), f, band, in_b.data(), in_b.size(), b),
                n - 1 + (kept ? 1u : 0u));
    }
  }
  // A hypothesis holds a point strictly within t (the inlier count of the adaptive termination).
  kernels::ScoreSet s;
  s.n = 5;
  for (int i = 0; i < 5; ++i) {
    s.x[i] = 0.1f * static_cast<float>(i);
    s.y[i] = 0.0f;
    s.z[i] = i < 2 ? band : below;
  }
  for (bool msac : {true, false}) {
    int in_a = 0, in_b = 0;
    kernels::sse2::scoreHypothesis(s, up, 0.0f, band, msac, in_a);
    kernels::scalar::scoreHypothesis(s, up, 0.0f, band, msac, in_b);
    EXPECT_EQ(in_a, 3) << (msac ? "msac" : "distance sum");
    EXPECT_EQ(in_b, 3) << (msac ? "msac" : "distance sum");
  }
}

#else

TEST(GridPlaneKernels, ScalarOnly)
{
  GTEST_SKIP() << "no SSE2 on this target: only the scalar kernels exist";
}

#endif

} // namespace
