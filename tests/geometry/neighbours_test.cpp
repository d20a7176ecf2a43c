// Every NeighbourSearch against brute force in one parameterised suite: fresh random clouds each
// run (the seed is printed on failure), queries near the surface, off it and far away, bounded
// and unbounded, plus empty, one-point, duplicate, non-finite and far-outlier sets.
#include "geometry/neighbours.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>

namespace evorec::geometry {
namespace {

struct Kind {
  std::string name;
  std::function<std::unique_ptr<NeighbourSearch>(const std::vector<Point>&)> make;
};

class NeighbourSearchTest : public ::testing::TestWithParam<Kind> {
 protected:
  std::unique_ptr<NeighbourSearch> Make(const std::vector<Point>& pts) const {
    return GetParam().make(pts);
  }
};

// Every finite point within `bound` of q, nearest first, ties by index.
std::vector<Neighbour> Brute(const std::vector<Point>& pts, const Eigen::Vector3d& q,
                             double bound) {
  std::vector<Neighbour> all;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    const double d = SquaredDistance(q, pts[i].cast<double>());
    if (d <= bound * bound) all.push_back({int(i), d});
  }
  std::sort(all.begin(), all.end());
  return all;
}

// A random object-like surface (a noisy ellipsoid of random size) with some clutter.
std::vector<Point> Surface(std::mt19937& rng, size_t n) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0.02, 0.3);
  const Eigen::Vector3d axes(u(rng), u(rng), u(rng)), centre(g(rng), g(rng), g(rng));
  std::vector<Point> pts(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    d = d.normalized().cwiseProduct(axes) * (i % 10 == 0 ? 1.0 + 0.3 * std::abs(g(rng)) : 1.0);
    pts[i] = (centre + d).cast<float>();
  }
  return pts;
}

void ExpectSame(const std::vector<Neighbour>& got, const std::vector<Neighbour>& want,
                const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].index, want[i].index) << what << " rank " << i;
    EXPECT_EQ(got[i].dist2, want[i].dist2) << what << " rank " << i;
  }
}

// Nearest: the brute force's distance, at a point of that distance (ties may go either way).
void ExpectNearest(const NeighbourSearch& s, const std::vector<Point>& pts,
                   const Eigen::Vector3d& q, double bound, const std::vector<Neighbour>& want,
                   const std::string& what) {
  double d2 = 0;
  const int i = s.Nearest(q, &d2, bound);
  if (want.empty()) {
    EXPECT_EQ(i, -1) << what;
    return;
  }
  ASSERT_GE(i, 0) << what;
  EXPECT_EQ(d2, want[0].dist2) << what;
  EXPECT_EQ(SquaredDistance(q, pts[size_t(i)].cast<double>()), want[0].dist2) << what;
}

TEST_P(NeighbourSearchTest, MatchesBruteForceOnFreshRandomClouds) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (size_t n : {size_t(1), size_t(2), size_t(17), size_t(600), size_t(5000)}) {
    const std::vector<Point> pts = Surface(rng, n);
    const auto search = Make(pts);
    ASSERT_EQ(search->size(), n);
    std::vector<Neighbour> got;
    for (int k = 0; k < 60; ++k) {
      // Near a point, 1-10 cm off the surface, or far away.
      const Eigen::Vector3d base = pts[size_t(k * 7919) % n].cast<double>();
      const double scale = k % 3 == 0 ? 1e-3 : k % 3 == 1 ? 0.05 : 5.0;
      const Eigen::Vector3d q = base + scale * Eigen::Vector3d(g(rng), g(rng), g(rng));
      const std::string what = "n=" + std::to_string(n) + " query " + std::to_string(k);
      const std::vector<Neighbour> all = Brute(pts, q, NeighbourSearch::kUnbounded);
      ExpectNearest(*search, pts, q, NeighbourSearch::kUnbounded, all, what);
      const double bound = 0.02 + 0.01 * (k % 5);
      const std::vector<Neighbour> near = Brute(pts, q, bound);
      ExpectNearest(*search, pts, q, bound, near, what + " bounded");
      for (size_t kk : {size_t(1), size_t(5), size_t(32)}) {
        search->KNearest(q, kk, got);
        ExpectSame(got, {all.begin(), all.begin() + long(std::min(kk, all.size()))}, what + " k");
        search->KNearest(q, kk, got, bound);
        ExpectSame(got, {near.begin(), near.begin() + long(std::min(kk, near.size()))},
                   what + " bounded k");
      }
      search->Radius(q, bound, got);
      ExpectSame(got, near, what + " radius");
    }
  }
}

TEST_P(NeighbourSearchTest, EmptyOnePointAndBounds) {
  const auto empty = Make({});
  std::vector<Neighbour> got;
  double d2 = 0;
  EXPECT_EQ(empty->Nearest({0, 0, 0}, &d2), -1);
  EXPECT_TRUE(std::isinf(d2));
  empty->KNearest({0, 0, 0}, 3, got);
  EXPECT_TRUE(got.empty());
  empty->Radius({0, 0, 0}, 1.0, got);
  EXPECT_TRUE(got.empty());

  const std::vector<Point> pts = {{0, 0, 0}, {0.01f, 0, 0}, {0.5f, 0.5f, 0.5f}};
  const auto s = Make(pts);
  EXPECT_EQ(s->Nearest({0.009, 0, 0}, &d2), 1);
  EXPECT_EQ(s->Nearest({0.25, 0.25, 0.25}, &d2, 0.1), -1);  // nothing within the bound
  EXPECT_EQ(s->Nearest({0, 0, 0}, &d2, -1.0), -1);
  EXPECT_EQ(s->Nearest(pts[1].cast<double>(), &d2, 0.0), 1);  // a point exactly at the bound
  const double at = std::sqrt(SquaredDistance({0, 0, 0}, pts[1].cast<double>()));
  s->Radius({0, 0, 0}, at, got);  // inclusive
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].index, 1);
  s->KNearest({0, 0, 0}, 10, got);
  EXPECT_EQ(got.size(), 3u);
  s->KNearest({0, 0, 0}, 0, got);
  EXPECT_TRUE(got.empty());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s->Nearest({nan, 0, 0}, &d2), -1);
}

TEST_P(NeighbourSearchTest, SkipsNonFiniteAndOrdersTiesByIndex) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Point> pts = {{nan, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const auto s = Make(pts);
  EXPECT_EQ(s->size(), 4u);
  std::vector<Neighbour> got;
  s->KNearest({0, 0, 0}, 3, got);  // four points at distance 1: the three lowest indices
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].index, 1);
  EXPECT_EQ(got[1].index, 2);
  EXPECT_EQ(got[2].index, 3);
  s->Radius({1, 0, 0}, 0.0, got);  // the duplicates, both
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].index, 1);
  EXPECT_EQ(got[1].index, 3);
  EXPECT_EQ(Make(std::vector<Point>(3, {nan, nan, nan}))->Nearest({0, 0, 0}, nullptr), -1);
}

// A far outlier and far queries: still exact (the grid coarsens rather than overflowing).
TEST_P(NeighbourSearchTest, FarOutliersAndFarQueries) {
  std::mt19937 rng(11);
  std::vector<Point> pts = Surface(rng, 2000);
  pts.push_back({1e30f, 0, 0});
  pts.push_back({-3e4f, 2e4f, 1e4f});
  const auto s = Make(pts);
  std::vector<Neighbour> got;
  for (const Eigen::Vector3d& q :
       std::vector<Eigen::Vector3d>{Eigen::Vector3d(1e29, 0, 0), Eigen::Vector3d(0, 0, 1e6),
                                    pts[5].cast<double>(), Eigen::Vector3d(-3e4, 2e4, 1e4 + 1)}) {
    const std::vector<Neighbour> all = Brute(pts, q, NeighbourSearch::kUnbounded);
    ExpectNearest(*s, pts, q, NeighbourSearch::kUnbounded, all, "far");
    s->KNearest(q, 4, got);
    ExpectSame(got, {all.begin(), all.begin() + 4}, "far");
  }
}

INSTANTIATE_TEST_SUITE_P(
    Implementations, NeighbourSearchTest,
    ::testing::Values(Kind{"KdTree",
                           [](const std::vector<Point>& p) {
                             return MakeNeighbourSearch(SearchKind::kKdTree, p);
                           }},
                      Kind{"GridFromDensity",
                           [](const std::vector<Point>& p) {
                             return MakeNeighbourSearch(SearchKind::kGrid, p);
                           }},
                      Kind{"GridFine",
                           [](const std::vector<Point>& p) {
                             return MakeNeighbourSearch(SearchKind::kGrid, p, 0.002);
                           }},
                      Kind{"GridCoarse",
                           [](const std::vector<Point>& p) {
                             return MakeNeighbourSearch(SearchKind::kGrid, p, 0.2);
                           }}),
    [](const ::testing::TestParamInfo<Kind>& info) { return info.param.name; });

// The grid's two cell layouts (a dense array over a compact box, a hash over a long thin one)
// give the brute force's answers, radius and k-nearest lists in its order.
TEST(GridSearch, DenseAndHashedCellsMatchBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1), jitter(-0.002, 0.002);
  std::vector<Point> compact = Surface(rng, 3000), line;
  for (int i = 0; i < 5000; ++i) {  // the box's cells are capped at 64 x, dense ones at 16 x
    const double s = u(rng);
    line.push_back(Eigen::Vector3f(float(s + jitter(rng)), float(s + jitter(rng)), float(s)));
  }
  const GridSearch dense(compact, 0.01), hashed(line, 0.001);
  EXPECT_TRUE(dense.dense());
  EXPECT_FALSE(hashed.dense());
  for (const auto* cfg : {&compact, &line}) {
    const std::vector<Point>& pts = *cfg;
    const GridSearch& s = cfg == &compact ? dense : hashed;
    std::vector<Neighbour> got;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d q = pts[size_t(k) * 7 % pts.size()].cast<double>() +
                                Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)) * 10.0;
      for (double bound : {0.005, 0.03, NeighbourSearch::kUnbounded}) {
        const std::vector<Neighbour> all = Brute(pts, q, bound);
        ExpectNearest(s, pts, q, bound, all, "nearest");
        s.KNearest(q, 5, got, bound);
        ExpectSame(got, {all.begin(), all.begin() + long(std::min<size_t>(5, all.size()))}, "knn");
      }
      s.Radius(q, 0.02, got);
      ExpectSame(got, Brute(pts, q, 0.02), "radius");
    }
  }
}

TEST(KdTree, Moves) {
  const std::vector<Point> pts = {{0, 0, 0}, {1, 0, 0}};
  KdTree index(pts);
  const KdTree moved(std::move(index));
  double d2 = 0;
  EXPECT_EQ(moved.Nearest({0.9, 0, 0}, &d2), 1);
}

}  // namespace
}  // namespace evorec::geometry
