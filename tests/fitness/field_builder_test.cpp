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

TEST(FieldBuilder, EverySampleIsTheExactNearestDistanceRoundedOnce) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<Point> pts(700);
  for (Point& p : pts)
    p = (Eigen::Vector3d(g(rng), g(rng), g(rng))
             .normalized()
             .cwiseProduct(Eigen::Vector3d(0.05, 0.03, 0.02)))
            .cast<float>();
  const FieldInfo info = PlanField(pts, 0.004f);
  for (int threads : {1, 3}) {
    const std::vector<float> field = BuildField(pts, info, threads);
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

}  // namespace
}  // namespace evorec::fitness
