// SPDX-License-Identifier: BSD-3-Clause
// GridCells: cell numbers and positions in cell order, from one stream or several; the helpers of the core.
#include <roomscan/segmentation/grid_plane_core.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace {

/** Points in a 3 m box around the origin, some (every 97th) far outside the key range, some not finite. */
std::vector<Eigen::Vector3f>
randomPoints(int n, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    if (i % 97 == 13)
      pts.emplace_back(1e9f, 0.0f, 0.0f);
    else if (i % 101 == 7)
      pts.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);
    else if (i % 3 == 0 && i > 0)
      pts.push_back(pts.back() + Eigen::Vector3f(0.001f, 0.0f, 0.0f)); // runs of one cell, as along a scan line
    else
      pts.emplace_back(u(rng), u(rng), u(rng));
  }
  return pts;
}

/** Cells and positions of pts fed as the streams [cuts[j], cuts[j + 1]), each in batches of batch points. */
struct Result
{
  std::vector<std::uint64_t> keys;
  std::vector<int> start, pos;
};

Result
run(const std::vector<Eigen::Vector3f>& pts, const std::vector<int>& cuts, int batch)
{
  const int S = static_cast<int>(cuts.size()) - 1;
  roomscan::GridCells grid(0.2f, pts.size(), S);
  Result r;
  r.pos.resize(pts.size());
  for (int j = S - 1; j >= 0; --j) // streams are independent: feed them in any order
    for (int i = cuts[j]; i < cuts[j + 1]; i += batch)
      grid.assign(j, pts.data() + i, std::min(batch, cuts[j + 1] - i), r.pos.data() + i);
  grid.order(r.pos.data(), cuts, 2);
  r.keys = grid.keys();
  r.start = grid.start();
  return r;
}

TEST(GridCells, SeveralStreamsNumberTheCellsAndPlaceThePointsAsOneStreamDoes)
{
  const auto pts = randomPoints(20000, 3);
  const Result one = run(pts, {0, 20000}, 1024);
  for (const auto& [cuts, batch] : {std::pair{std::vector<int>{0, 1, 20000}, 5},
                                    {std::vector<int>{0, 6000, 6001, 13333, 20000}, 1024},
                                    {std::vector<int>{0, 0, 10000, 20000, 20000}, 3}}) {
    const Result many = run(pts, cuts, batch);
    EXPECT_EQ(many.keys, one.keys);
    EXPECT_EQ(many.start, one.start);
    EXPECT_EQ(many.pos, one.pos);
  }
}

TEST(GridCells, PositionsGroupThePointsByCellInTheirOrderWithThoseOutsideTheRangeLast)
{
  const auto pts = randomPoints(5000, 11);
  const Result r = run(pts, {0, 1700, 5000}, 64);
  const int C = static_cast<int>(r.keys.size());
  const int N = static_cast<int>(pts.size());
  std::vector<int> at(N, -1); // which point is at each position
  for (int i = 0; i < N; ++i) {
    ASSERT_GE(r.pos[i], 0);
    ASSERT_LT(r.pos[i], N);
    ASSERT_EQ(at[r.pos[i]], -1) << "two points at position " << r.pos[i];
    at[r.pos[i]] = i;
  }
  std::map<std::tuple<int, int, int>, int> cell_of_coords;
  for (int c = 0; c < C; ++c) {
    ASSERT_LT(r.start[c], r.start[c + 1]) << "cell " << c << " is empty";
    for (int k = r.start[c]; k < r.start[c + 1]; ++k) {
      const Eigen::Vector3f& q = pts[at[k]];
      const auto coords =
        std::make_tuple(static_cast<int>(std::floor(q.x() / 0.2f)), static_cast<int>(std::floor(q.y() / 0.2f)),
                        static_cast<int>(std::floor(q.z() / 0.2f)));
      const auto [it, inserted] = cell_of_coords.emplace(coords, c);
      EXPECT_EQ(it->second, c) << "point " << at[k] << " is in the wrong cell";
      if (k > r.start[c]) {
        EXPECT_LT(at[k - 1], at[k]) << "the points of a cell keep their order";
      }
    }
  }
  EXPECT_EQ(static_cast<int>(cell_of_coords.size()), C) << "every cell has its own coordinates";
  // Cells are numbered in the order of their first point.
  for (int c = 1; c < C; ++c)
    EXPECT_LT(at[r.start[c - 1]], at[r.start[c]]);
  int outside = 0;
  for (int k = r.start[C]; k < N; ++k) {
    const Eigen::Vector3f& q = pts[at[k]];
    EXPECT_TRUE(!std::isfinite(q.x()) || std::abs(q.x()) > 1e8f);
    ++outside;
  }
  int expected_outside = 0;
  for (const auto& q : pts)
    expected_outside += (!std::isfinite(q.x()) || std::abs(q.x()) > 1e8f) ? 1 : 0;
  EXPECT_EQ(outside, expected_outside);
}

TEST(GridCells, MisuseIsAnErrorNotACorruptGrid)
{
  EXPECT_THROW(roomscan::GridCells(0.2f, 10, 0), std::invalid_argument);
  roomscan::GridCells grid(0.2f, 10, 2);
  const std::vector<Eigen::Vector3f> pts(4, Eigen::Vector3f(0.1f, 0.1f, 0.1f));
  std::vector<int> cell(4);
  EXPECT_THROW(grid.assign(2, pts.data(), 4, cell.data()), std::logic_error);
  grid.assign(0, pts.data(), 2, cell.data());
  grid.assign(1, pts.data() + 2, 2, cell.data() + 2);
  EXPECT_THROW(grid.order(cell.data(), {0, 4}), std::logic_error); // two streams need three bounds
  grid.order(cell.data(), {0, 2, 4});
  EXPECT_EQ(grid.size(), 1);
  EXPECT_EQ(cell, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_THROW(grid.order(cell.data(), {0, 2, 4}), std::logic_error);
  EXPECT_THROW(grid.assign(0, pts.data(), 1, cell.data()), std::logic_error);
}

TEST(CollectInliers, EveryPlaneGetsItsLabelledIndicesAscendingAcrossBlocksAndThreads)
{
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> l(-1, 3);
  std::vector<int> label(200003); // more than three blocks of 65536
  for (auto& v : label)
    v = l(rng);
  for (int threads : {1, 2}) {
    std::vector<roomscan::Plane> planes(5); // plane 4 has no point
    planes[2].inliers = {7, 8, 9};          // replaced, not appended to
    roomscan::collectInliers(label.data(), label.size(), planes, threads);
    std::vector<pcl::Indices> expected(5);
    for (std::size_t i = 0; i < label.size(); ++i)
      if (label[i] >= 0)
        expected[label[i]].push_back(static_cast<pcl::index_t>(i));
    for (int k = 0; k < 5; ++k)
      EXPECT_EQ(planes[k].inliers, expected[k]) << "plane " << k << ", " << threads << " thread(s)";
  }
}

} // namespace

TEST(KthSmallest, AgreesWithNthElementOnRandomSortedReversedAndTiedInput)
{
  std::mt19937 rng(7);
  std::vector<float> v, scratch;
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = 1 + rng() % (trial < 200 ? 70 : 5000);
    // Residual-like values; every fourth trial draws from a few values only (ties with the pivot), and the
    // last two kinds are already ordered (the worst case of a poor pivot).
    std::uniform_real_distribution<float> u(0.0f, 0.05f);
    std::vector<float> in(n);
    for (auto& x : in)
      x = trial % 4 == 1 ? static_cast<float>(rng() % 3) : u(rng);
    if (trial % 4 == 2)
      std::sort(in.begin(), in.end());
    if (trial % 4 == 3)
      std::sort(in.rbegin(), in.rend());
    for (const std::size_t k : {std::size_t(0), n / 2, n - 1, static_cast<std::size_t>(rng() % n)}) {
      std::vector<float> ref = in;
      std::nth_element(ref.begin(), ref.begin() + static_cast<std::ptrdiff_t>(k), ref.end());
      v = in;
      ASSERT_EQ(roomscan::detail::kthSmallest(v, k, scratch), ref[k]) << "n " << n << " k " << k << " trial " << trial;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1600);
}
