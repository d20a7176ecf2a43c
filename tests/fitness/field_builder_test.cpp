// The distance field on the geometry layer's kd-tree: every sample is the brute-force nearest
// squared distance, computed in double and rounded once to float (the field's own kd-tree
// before issue 17 computed it in float: within a few float ulps of this).
#include "fitness/field_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/neighbours.h"

namespace evorec::fitness {
namespace {

std::vector<Point> Ellipsoid(std::mt19937& rng, int n) {
  std::normal_distribution<double> g(0, 1);
  std::vector<Point> pts(static_cast<size_t>(n));
  for (Point& p : pts)
    p = (Eigen::Vector3d(g(rng), g(rng), g(rng))
             .normalized()
             .cwiseProduct(Eigen::Vector3d(0.05, 0.03, 0.02)))
            .cast<float>();
  return pts;
}

// Every sample against brute force, for both row kernels (AVX2 and portable) and a thread count
// that splits the blocks unevenly; dims that are no multiple of the block size (4) included.
TEST(FieldBuilder, EverySampleIsTheExactNearestDistanceRoundedOnce) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const std::vector<Point> pts = Ellipsoid(rng, 700);
  const FieldInfo info = PlanField(pts, 0.0037f);
  for (auto [threads, simd] : {std::pair{1, true}, {3, true}, {2, false}}) {
    SCOPED_TRACE(simd ? "simd" : "portable");
    const std::vector<float> field = BuildField(pts, info, threads, 0.0, simd);
    size_t i = 0;
    for (int z = 0; z < info.dims[2]; ++z)
      for (int y = 0; y < info.dims[1]; ++y)
        for (int x = 0; x < info.dims[0]; ++x, ++i) {
          const Eigen::Vector3d q(info.origin[0] + x * info.voxel, info.origin[1] + y * info.voxel,
                                  info.origin[2] + z * info.voxel);
          double best = INFINITY;
          for (const Point& p : pts)
            best = std::min(best, geometry::SquaredDistance(q, p.cast<double>()));
          ASSERT_EQ(field[i], static_cast<float>(best)) << x << " " << y << " " << z;
        }
  }
}

// With a reach (detect's target fields): a sample with no point within it holds reach^2, every
// other its exact distance, as with one bounded kd-tree query per sample.
TEST(FieldBuilder, SamplesBeyondTheReachHoldItsSquare) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const std::vector<Point> pts = Ellipsoid(rng, 500);
  const FieldInfo info = PlanField(pts, 0.003f);
  const double reach = 0.007;
  size_t capped = 0, exact = 0;
  for (bool simd : {true, false}) {
    const std::vector<float> field = BuildField(pts, info, 2, reach, simd);
    size_t i = 0;
    for (int z = 0; z < info.dims[2]; ++z)
      for (int y = 0; y < info.dims[1]; ++y)
        for (int x = 0; x < info.dims[0]; ++x, ++i) {
          const Eigen::Vector3d q(info.origin[0] + x * info.voxel, info.origin[1] + y * info.voxel,
                                  info.origin[2] + z * info.voxel);
          double best = INFINITY;
          for (const Point& p : pts)
            best = std::min(best, geometry::SquaredDistance(q, p.cast<double>()));
          const bool beyond = best > reach * reach;
          (beyond ? capped : exact)++;
          ASSERT_EQ(field[i], static_cast<float>(beyond ? reach * reach : best))
              << x << " " << y << " " << z;
        }
  }
  EXPECT_GT(capped, 0u);  // the box's corners lie beyond the reach,
  EXPECT_GT(exact, 0u);   // the samples near the surface within it
}

}  // namespace
}  // namespace evorec::fitness
