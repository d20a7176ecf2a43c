// Nelder-Mead polish: improves a near-optimum, never worsens, is independent across swarms in a
// batch, respects bounds, and works through Optimize with either fitness layout.
#include <gtest/gtest.h>

#include "test_functions.h"

namespace evorec::optim {
namespace {

using testing::Function;

SwarmBatchFitness SphereBySwarm(const std::vector<Vec>& shifts, int* calls = nullptr) {
  return [shifts, calls](const std::vector<Vec>& x, const std::vector<int>& swarm,
                         std::vector<double>& f) {
    if (calls) ++*calls;
    for (size_t k = 0; k < x.size(); ++k)
      f[k] = testing::Evaluate(Function::kSphere, x[k], shifts[swarm[k]]);
  };
}

TEST(Polish, ImprovesANearOptimumOnTheSphere) {
  const Vec shift = testing::ShiftFor(1);
  Vec start = shift;
  for (int d = 0; d < kDim; ++d) start[d] += 0.01 * (d % 2 ? 1 : -1) * (d + 1);
  const double f0 = testing::Evaluate(Function::kSphere, start, shift);
  int calls = 0;
  PolishOptions options;
  options.iterations = 400;
  options.step = 0.002;
  const PolishResult r =
      Polish({start}, {f0}, {testing::CubeBox()}, SphereBySwarm({shift}, &calls), options);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_LT(r.f[0], 1e-12 * f0);  // f0 = 9.1e-3
  EXPECT_EQ(r.f[0], testing::Evaluate(Function::kSphere, r.x[0], shift));
  EXPECT_EQ(r.fitness_calls, calls);
  EXPECT_LE(r.evaluations, static_cast<uint64_t>(kDim + 4 * 400 + kDim * calls));
}

TEST(Polish, BatchedSimplicesMatchSeparateOnesAndNeverWorsen) {
  std::vector<Vec> shifts, starts;
  std::vector<double> f0;
  std::vector<Box> boxes;
  for (int s = 0; s < 3; ++s) {
    shifts.push_back(testing::ShiftFor(10 + s));
    Vec x = shifts.back();
    x[s] += 0.3;
    starts.push_back(x);
    f0.push_back(testing::Evaluate(Function::kSphere, x, shifts.back()));
    boxes.push_back(testing::CubeBox());
  }
  // swarm 3 starts at the optimum: polish must keep it
  shifts.push_back(testing::ShiftFor(20));
  starts.push_back(shifts.back());
  f0.push_back(0.0);
  boxes.push_back(testing::CubeBox());
  PolishOptions options;
  options.iterations = 150;
  const PolishResult all = Polish(starts, f0, boxes, SphereBySwarm(shifts), options);
  for (int s = 0; s < 4; ++s) {
    const PolishResult one =
        Polish({starts[s]}, {f0[s]}, {boxes[s]}, SphereBySwarm({shifts[s]}), options);
    EXPECT_EQ(one.x[0], all.x[s]);
    EXPECT_EQ(one.f[0], all.f[s]);
    EXPECT_LE(all.f[s], f0[s]);
  }
  EXPECT_EQ(all.x[3], starts[3]);
}

TEST(Polish, StaysInsideTheBoxAndWrapsPeriodicDims) {
  Box box = testing::CubeBox(1.0);
  box.periodic = {false, true, false, false, false, false};
  const Vec target = {1.5, 0.995, 0, 0, 0, 0};  // outside in dim 0, at the seam in dim 1
  bool inside = true;
  SwarmBatchFitness fit = [&](const std::vector<Vec>& x, const std::vector<int>&,
                              std::vector<double>& f) {
    for (size_t k = 0; k < x.size(); ++k) {
      double sum = 0;
      for (int d = 0; d < kDim; ++d) {
        inside &= x[k][d] >= -1 && (box.periodic[d] ? x[k][d] < 1 : x[k][d] <= 1);
        double diff = x[k][d] - target[d];
        if (box.periodic[d]) diff -= 2 * std::floor(diff / 2 + 0.5);
        sum += diff * diff;
      }
      f[k] = sum;
    }
  };
  const Vec start = {0.95, -0.98, 0.01, 0.01, -0.01, 0.02};  // 0.025 from target across the seam
  std::vector<double> f0(1);
  fit({start}, {0}, f0);
  PolishOptions options;
  options.iterations = 300;
  const PolishResult r = Polish({start}, f0, {box}, fit, options);
  EXPECT_TRUE(inside);
  EXPECT_NEAR(r.x[0][0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[0][1], 0.995, 1e-4);
  EXPECT_LT(r.f[0], 0.25 + 1e-8);  // (1.5 - 1)^2 is the constrained optimum
}

TEST(Polish, ThroughOptimizeItImprovesTheSearchWithEitherLayout) {
  const Vec shift = testing::ShiftFor(5);
  Params p = Params::Defaults(Method::kDe);
  const RunResult base =
      Optimize(p, {testing::CubeBox()}, testing::MakeFitness(Function::kRosenbrock, shift));
  p.polish_iterations = 300;
  const auto plain = testing::MakeFitness(Function::kRosenbrock, shift);
  const RunResult a = Optimize(p, {testing::CubeBox(), testing::CubeBox()}, plain);
  const RunResult b =
      Optimize(p, {testing::CubeBox(), testing::CubeBox()},
               SwarmBatchFitness([&](const std::vector<Vec>& x, const std::vector<int>&,
                                     std::vector<double>& f) { plain(x, f); }));
  EXPECT_EQ(a.swarms[0].search_best_f, base.swarms[0].best_f);
  EXPECT_LT(a.swarms[0].best_f, 0.01 * base.swarms[0].best_f);
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(a.swarms[s].best_f, b.swarms[s].best_f);
    EXPECT_EQ(a.swarms[s].best_x, b.swarms[s].best_x);
    EXPECT_EQ(a.swarms[s].best_f,
              testing::Evaluate(Function::kRosenbrock, a.swarms[s].best_x, shift));
  }
  EXPECT_GT(a.evaluations, b.evaluations);  // the plain layout pads polish batches
}

// With fewer particles than simplex points, the plain layout spreads a batch over several calls.
TEST(Polish, PlainLayoutSplitsBatchesLargerThanThePopulation) {
  Params p = Params::Defaults(Method::kPsoGlobal);
  p.population = 3;
  p.generations = 20;
  p.polish_iterations = 60;
  const std::vector<Vec> shifts = {testing::ShiftFor(1), testing::ShiftFor(2)};
  BatchFitness plain = [&](const std::vector<Vec>& x, std::vector<double>& f) {
    ASSERT_EQ(x.size(), 6u);
    for (size_t k = 0; k < x.size(); ++k)
      f[k] = testing::Evaluate(Function::kSphere, x[k], shifts[k / 3]);
  };
  const RunResult a = Optimize(p, {testing::CubeBox(), testing::CubeBox()}, plain);
  const RunResult b = Optimize(p, {testing::CubeBox(), testing::CubeBox()}, SphereBySwarm(shifts));
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(a.swarms[s].best_x, b.swarms[s].best_x);
    EXPECT_LT(a.swarms[s].best_f, a.swarms[s].search_best_f);
  }
}

}  // namespace
}  // namespace evorec::optim
