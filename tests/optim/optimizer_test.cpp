// Optimizer contracts: names and defaults, ring topology, bounds, determinism, swarm
// independence, the two fitness layouts, stopping rules and input validation.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/error.h"
#include "core/interrupt.h"
#include "kernels_cl/optim_math.h"
#include "optim/encoding.h"
#include "test_functions.h"

namespace evorec::optim {
namespace {

using testing::CubeBox;
using testing::Function;
using testing::MakeFitness;

const Method kMethods[] = {Method::kPsoGlobal, Method::kPsoRing, Method::kDe};

TEST(Optimizer, MethodNames) {
  EXPECT_EQ(ParseMethod("pso"), Method::kPsoGlobal);
  EXPECT_EQ(ParseMethod("pso-global"), Method::kPsoGlobal);
  EXPECT_EQ(ParseMethod("pso-ring"), Method::kPsoRing);
  EXPECT_EQ(ParseMethod("de"), Method::kDe);
  for (Method m : kMethods) EXPECT_EQ(ParseMethod(MethodName(m)), m);
  try {
    ParseMethod("cma-es");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    const std::string what = e.what();
    EXPECT_NE(what.find("'cma-es'"), std::string::npos);
    EXPECT_NE(what.find("pso, pso-global, pso-ring, de"), std::string::npos);
  }
}

TEST(Optimizer, DefaultsAreThePapersTable1) {
  const Params g = Params::Defaults(Method::kPsoGlobal);
  EXPECT_EQ(g.phi1, 1.8);
  EXPECT_EQ(g.phi2, 0.7);
  EXPECT_EQ(g.omega, 0.72);
  const Params r = Params::Defaults(Method::kPsoRing);
  EXPECT_EQ(r.method, Method::kPsoRing);
  EXPECT_EQ(r.phi1, 1.19);
  EXPECT_EQ(r.phi2, 1.19);
  EXPECT_EQ(r.omega, 0.5);
  const Params d = Params::Defaults(Method::kDe);
  EXPECT_EQ(d.cr, 0.9);
  EXPECT_EQ(d.f, 0.5);
  for (const Params& p : {g, r, d}) {
    EXPECT_EQ(p.population, 24);
    EXPECT_EQ(p.generations, 90);
    EXPECT_FALSE(p.adaptive);
    EXPECT_EQ(p.polish_iterations, 0);
  }
}

TEST(Optimizer, RingNeighboursAreTheAdjacentParticles) {
  for (int n : {3, 5, 24}) {
    for (int i = 0; i < n; ++i) {
      const auto nb = RingNeighbours(i, n);
      EXPECT_EQ(nb[0], i == 0 ? n - 1 : i - 1);
      EXPECT_EQ(nb[1], i == n - 1 ? 0 : i + 1);
    }
  }
  EXPECT_EQ(RingNeighbours(0, 24), (std::array<int, 2>{23, 1}));
  EXPECT_EQ(RingNeighbours(23, 24), (std::array<int, 2>{22, 0}));
  EXPECT_THROW(RingNeighbours(24, 24), Error);
  // The neighbourhood best looks only at i-1, i, i+1: a better particle two away is ignored.
  std::vector<double> f(24, 5.0);
  f[10] = 1.0;
  EXPECT_EQ(evorec_ring_best(f.data(), 24, 11), 10);
  EXPECT_EQ(evorec_ring_best(f.data(), 24, 9), 10);
  EXPECT_EQ(evorec_ring_best(f.data(), 24, 12), 12);
  f[0] = 0.5;
  EXPECT_EQ(evorec_ring_best(f.data(), 24, 23), 0);  // wrap-around
  EXPECT_EQ(evorec_ring_best(f.data(), 24, 1), 0);
}

// All evaluated points lie inside the box; the optimum sits outside the bounded dims and next
// to the seam of the periodic ones, so clamping and wrapping both happen.
TEST(Optimizer, BoundsAlwaysHold) {
  Box box = CubeBox(1.0);
  box.periodic = {false, true, true, false, true, false};
  const Vec target = {1.7, 0.98, -0.99, -3.0, 0.999, 0.2};
  for (Method m : kMethods) {
    Params p = Params::Defaults(m);
    p.generations = 200;
    p.adaptive = m == Method::kDe;  // plain DE often stalls early on a sphere (benchmark_test)
    p.polish_iterations = 100;
    int clamped = 0, outside = 0;
    SwarmBatchFitness fitness = [&](const std::vector<Vec>& x, const std::vector<int>&,
                                    std::vector<double>& f) {
      for (size_t k = 0; k < x.size(); ++k) {
        double sum = 0;
        for (int d = 0; d < kDim; ++d) {
          const bool in =
              box.periodic[d] ? (x[k][d] >= -1 && x[k][d] < 1) : (x[k][d] >= -1 && x[k][d] <= 1);
          outside += !in;
          clamped += !box.periodic[d] && std::abs(x[k][d]) == 1.0;
          sum += std::pow(evorec_delta(x[k][d], target[d], -1, 1, box.periodic[d]), 2);
        }
        f[k] = sum;
      }
    };
    const RunResult r = Optimize(p, {box, box}, fitness);
    EXPECT_EQ(outside, 0) << MethodName(m);
    EXPECT_GT(clamped, 0) << MethodName(m);
    // The periodic optimum across the seam is found (|x - target| measured the short way).
    for (const SwarmResult& s : r.swarms) {
      EXPECT_NEAR(s.best_x[0], 1.0, 1e-6) << MethodName(m);
      EXPECT_NEAR(s.best_x[3], -1.0, 1e-6) << MethodName(m);
      for (int d : {1, 2, 4}) {
        EXPECT_LT(std::abs(evorec_delta(s.best_x[d], target[d], -1, 1, 1)), 1e-3) << MethodName(m);
      }
    }
  }
}

TEST(Optimizer, SameSeedSameRunOtherSeedOtherRun) {
  const Vec shift = testing::ShiftFor(3);
  for (Method m : kMethods) {
    for (bool adaptive : {false, true}) {
      Params p = Params::Defaults(m);
      p.adaptive = adaptive;
      p.seed = 99;
      const auto fit = MakeFitness(Function::kRastrigin, shift);
      const RunResult a = Optimize(p, {CubeBox(), CubeBox()}, fit);
      const RunResult b = Optimize(p, {CubeBox(), CubeBox()}, fit);
      for (int s = 0; s < 2; ++s) {
        EXPECT_EQ(a.swarms[s].history, b.swarms[s].history);
        EXPECT_EQ(a.swarms[s].best_x, b.swarms[s].best_x);
      }
      EXPECT_NE(a.swarms[0].history, a.swarms[1].history);  // swarms have their own streams
      p.seed = 100;
      const RunResult c = Optimize(p, {CubeBox(), CubeBox()}, fit);
      EXPECT_NE(a.swarms[0].history, c.swarms[0].history);
    }
  }
}

// Adding swarms (with other boxes, stopping at other times) leaves swarm 0 bit-identical, with
// either fitness layout.
TEST(Optimizer, AddingSwarmsLeavesTheFirstSwarmIdentical) {
  const Vec shift = testing::ShiftFor(4);
  for (Method m : kMethods) {
    Params p = Params::Defaults(m);
    p.stagnation_generations = 15;
    const auto plain = MakeFitness(Function::kRastrigin, shift);
    SwarmBatchFitness by_swarm = [&](const std::vector<Vec>& x, const std::vector<int>&,
                                     std::vector<double>& f) { plain(x, f); };
    const RunResult one = Optimize(p, {CubeBox()}, plain);
    const RunResult many = Optimize(p, {CubeBox(), CubeBox(2.0), CubeBox(), CubeBox(0.5)}, plain);
    const RunResult many_swarm =
        Optimize(p, {CubeBox(), CubeBox(2.0), CubeBox(), CubeBox(0.5)}, by_swarm);
    EXPECT_EQ(one.swarms[0].history, many.swarms[0].history) << MethodName(m);
    EXPECT_EQ(one.swarms[0].best_x, many.swarms[0].best_x) << MethodName(m);
    for (int s = 0; s < 4; ++s) {
      EXPECT_EQ(many.swarms[s].history, many_swarm.swarms[s].history) << MethodName(m);
    }
    EXPECT_NE(many.swarms[0].history, many.swarms[2].history);  // same box, own stream
  }
}

TEST(Optimizer, PlainLayoutIsSwarmMajorAndCountsEvaluations) {
  Params p = Params::Defaults(Method::kPsoGlobal);
  p.population = 5;
  p.generations = 7;
  std::vector<Box> boxes = {CubeBox(1), CubeBox(10), CubeBox(100)};
  int calls = 0;
  BatchFitness fit = [&](const std::vector<Vec>& x, std::vector<double>& f) {
    ++calls;
    ASSERT_EQ(x.size(), 15u);
    for (size_t k = 0; k < x.size(); ++k) {
      const double half = boxes[k / 5].upper[0];
      for (double v : x[k]) ASSERT_LE(std::abs(v), half);
      f[k] = x[k][0] * x[k][0];
    }
  };
  const RunResult r = Optimize(p, boxes, fit);
  EXPECT_EQ(calls, 8);
  EXPECT_EQ(r.fitness_calls, 8);
  EXPECT_EQ(r.evaluations, 15u * 8);
  EXPECT_EQ(r.generations, 7);
  for (const SwarmResult& s : r.swarms) {
    EXPECT_EQ(s.generations, 7);
    EXPECT_EQ(s.history.size(), 8u);
    for (size_t g = 1; g < s.history.size(); ++g) EXPECT_LE(s.history[g], s.history[g - 1]);
  }
}

TEST(Optimizer, ThresholdStopsASwarmAndOnlyRunningSwarmsAreEvaluated) {
  Params p = Params::Defaults(Method::kPsoGlobal);
  p.generations = 500;
  p.fitness_threshold = 1e-6;
  const Vec shift = testing::ShiftFor(1);
  std::vector<size_t> sizes;
  SwarmBatchFitness fit = [&](const std::vector<Vec>& x, const std::vector<int>& swarm,
                              std::vector<double>& f) {
    sizes.push_back(x.size());
    for (size_t k = 0; k < x.size(); ++k) {
      // swarm 1 is the sphere scaled up, so it needs more generations to reach the threshold
      f[k] = testing::Evaluate(Function::kSphere, x[k], shift) * (swarm[k] == 1 ? 1e6 : 1.0);
    }
  };
  const RunResult r = Optimize(p, {CubeBox(), CubeBox()}, fit);
  EXPECT_EQ(r.status, Status::kOk);
  for (const SwarmResult& s : r.swarms) {
    EXPECT_LE(s.best_f, 1e-6);
    EXPECT_GT(s.history[s.history.size() - 2], 1e-6);  // stopped at the first generation below
    EXPECT_LT(s.generations, 500);
  }
  EXPECT_LT(r.swarms[0].generations, r.swarms[1].generations);
  EXPECT_EQ(r.generations, r.swarms[1].generations);
  EXPECT_EQ(sizes.front(), 48u);
  EXPECT_EQ(sizes.back(), 24u);
}

TEST(Optimizer, StagnationStopsAFlatSwarm) {
  for (Method m : kMethods) {
    Params p = Params::Defaults(m);
    p.stagnation_generations = 12;
    BatchFitness flat = [](const std::vector<Vec>& x, std::vector<double>& f) {
      for (size_t k = 0; k < x.size(); ++k) f[k] = 1.0;
    };
    const RunResult r = Optimize(p, {CubeBox()}, flat);
    EXPECT_EQ(r.status, Status::kOk);
    EXPECT_EQ(r.swarms[0].generations, 12) << MethodName(m);
  }
}

TEST(Optimizer, TimeBudgetGivesTimeoutWithTheBestSoFar) {
  Params p = Params::Defaults(Method::kDe);
  p.generations = 100000;
  p.time_budget_ms = 40;
  const auto sphere = MakeFitness(Function::kSphere, testing::ShiftFor(2));
  BatchFitness slow = [&](const std::vector<Vec>& x, std::vector<double>& f) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    sphere(x, f);
  };
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = Optimize(p, {CubeBox()}, slow);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.status, Status::kTimeout);
  EXPECT_GT(r.generations, 0);
  EXPECT_LT(r.generations, 100000);
  EXPECT_LT(ms, 40 + 200);  // stops within a generation or so (generous for a loaded machine)
  EXPECT_TRUE(std::isfinite(r.swarms[0].best_f));
  EXPECT_EQ(r.swarms[0].best_f, r.swarms[0].history.back());
}

TEST(Optimizer, InterruptStopsWithinAGeneration) {
  Params p = Params::Defaults(Method::kPsoRing);
  p.polish_iterations = 50;
  const RunResult r = Optimize(p, {CubeBox()}, MakeFitness(Function::kSphere, testing::ShiftFor(2)),
                               [](int generation, double) {
                                 if (generation == 5) RequestInterrupt();
                               });
  ClearInterrupt();
  EXPECT_EQ(r.status, Status::kInterrupted);
  EXPECT_EQ(r.generations, 5);
  EXPECT_EQ(r.swarms[0].history.size(), 6u);
  EXPECT_TRUE(std::isfinite(r.swarms[0].best_f));
  EXPECT_EQ(r.swarms[0].best_f, r.swarms[0].search_best_f);  // no polish after an interrupt
}

TEST(Optimizer, NanFitnessNeverWins) {
  for (Method m : kMethods) {
    Params p = Params::Defaults(m);
    p.generations = 30;
    BatchFitness fit = [](const std::vector<Vec>& x, std::vector<double>& f) {
      for (size_t k = 0; k < x.size(); ++k) {
        f[k] = x[k][0] < 0 ? std::nan("") : x[k][0];  // NaN on the better-looking half
      }
    };
    const RunResult r = Optimize(p, {CubeBox()}, fit);
    EXPECT_GE(r.swarms[0].best_x[0], 0.0) << MethodName(m);
    EXPECT_LT(r.swarms[0].best_f, 0.5) << MethodName(m);
  }
}

TEST(Optimizer, RejectsBadParametersAndBoxes) {
  auto expect_usage = [](Params p, std::vector<Box> boxes, const std::string& needle) {
    try {
      Optimize(p, boxes, MakeFitness(Function::kSphere, Vec{}));
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage);
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  Params de = Params::Defaults(Method::kDe);
  de.population = 2;
  expect_usage(de, {CubeBox()}, "population");
  Params g = Params::Defaults(Method::kPsoGlobal);
  g.generations = -1;
  expect_usage(g, {CubeBox()}, "generations");
  Params cr = Params::Defaults(Method::kDe);
  cr.cr = 1.5;
  expect_usage(cr, {CubeBox()}, "cr");
  Box flat = CubeBox();
  flat.upper[4] = flat.lower[4];
  expect_usage(Params::Defaults(Method::kPsoRing), {CubeBox(), flat}, "box 1 dimension 4");
  // No boxes: nothing to do, no fitness call.
  EXPECT_TRUE(Optimize(Params{}, {},
                       BatchFitness([](const std::vector<Vec>&, std::vector<double>&) { FAIL(); }))
                  .swarms.empty());
}

TEST(Optimizer, WrongValueCountIsAnInternalError) {
  BatchFitness bad = [](const std::vector<Vec>& x, std::vector<double>& f) {
    f.resize(x.size() - 1);
  };
  try {
    Optimize(Params{}, {CubeBox()}, bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kSoftware);
  }
}

// The rigid encoding end to end: recover a rotation+translation from point correspondences.
TEST(Optimizer, RecoversARigidPoseThroughTheEncoding) {
  const Pose truth = Pose::FromAxisAngle({0.4, -2.0, 1.1}, {0.03, -0.05, 0.07});
  const std::vector<Eigen::Vector3d> pts = {
      {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}, {0.05, 0.05, -0.05}};
  BatchFitness fit = [&](const std::vector<Vec>& x, std::vector<double>& f) {
    for (size_t k = 0; k < x.size(); ++k) {
      const Pose p = DecodeRigid(x[k]);
      double sum = 0;
      for (const auto& q : pts) sum += ((p * q) - (truth * q)).squaredNorm();
      f[k] = sum;
    }
  };
  Params p = Params::Defaults(Method::kPsoGlobal);
  p.generations = 200;
  const std::vector<Box> restarts(4, RigidBox(0.1));  // restarts are simply more swarms
  const RunResult r = Optimize(p, restarts, fit);
  double best = std::numeric_limits<double>::infinity();
  Vec best_x{};
  for (const SwarmResult& s : r.swarms) {
    if (s.best_f < best) best = s.best_f, best_x = s.best_x;
  }
  const Pose found = DecodeRigid(best_x);
  EXPECT_LT((found.R - truth.R).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((found.t - truth.t).norm(), 1e-4);
}

}  // namespace
}  // namespace evorec::optim
