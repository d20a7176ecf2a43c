// Success rates on the 6-D sphere, Rosenbrock and Rastrigin functions (optimum shifted per seed
// inside [-5, 5]^6), 20 seeds per case. Each case states its budget, its success criterion and
// the least success rate it must keep; the measured rate is printed and recorded.
#include <gtest/gtest.h>

#include <cstdio>

#include "test_functions.h"

namespace evorec::optim {
namespace {

using testing::Function;

struct Case {
  Method method;
  Function function;
  bool adaptive;
  int polish_iterations;
  int generations;
  double success_f;  ///< a run succeeds when its best f < success_f
  double min_rate;   ///< least fraction of the 20 seeds that must succeed
};

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  const Case& c = info.param;
  std::string name = MethodName(c.method) + "_" + testing::FunctionName(c.function) +
                     (c.adaptive ? "_adaptive" : "") + (c.polish_iterations ? "_polish" : "");
  for (char& ch : name) {
    if (ch == '-') ch = '_';
  }
  return name;
}

class SuccessRate : public ::testing::TestWithParam<Case> {};

TEST_P(SuccessRate, MeetsItsStatedRate) {
  const Case& c = GetParam();
  const int seeds = 20;
  int success = 0;
  double worst = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    Params p = Params::Defaults(c.method);
    p.seed = static_cast<uint64_t>(seed);
    p.generations = c.generations;
    p.adaptive = c.adaptive;
    p.polish_iterations = c.polish_iterations;
    const Vec shift = testing::ShiftFor(static_cast<uint64_t>(seed));
    const RunResult r = Optimize(p, {testing::CubeBox()}, testing::MakeFitness(c.function, shift));
    const double f = r.swarms[0].best_f;
    success += f < c.success_f;
    worst = std::max(worst, f);
  }
  const double rate = static_cast<double>(success) / seeds;
  std::printf("[ rate     ] %s %s%s%s: %d generations, f < %g in %d/%d seeds (worst %.3g)\n",
              MethodName(c.method).c_str(), testing::FunctionName(c.function).c_str(),
              c.adaptive ? " adaptive" : "", c.polish_iterations ? " +polish" : "", c.generations,
              c.success_f, success, seeds, worst);
  RecordProperty("success_rate", std::to_string(rate));
  EXPECT_GE(rate, c.min_rate);
}

// Criteria: sphere f < 1e-12 is |x - x*| < 1e-6. Rosenbrock and Rastrigin f < 1: below every
// non-global local minimum of Rastrigin (>= 0.995) and of 6-D Rosenbrock (~3.7), i.e. the run
// found the global basin. With polish, f < 1e-10 is the optimum itself.
// DE target-to-best/1 with the paper's F = 0.5 and 24 individuals converges prematurely on
// about half of the sphere seeds (an independent implementation does the same), hence its
// looser sphere tolerance; jDE (adaptive) removes that.
INSTANTIATE_TEST_SUITE_P(
    Optim, SuccessRate,
    ::testing::Values(Case{Method::kPsoGlobal, Function::kSphere, false, 0, 300, 1e-12, 1.0},
                      Case{Method::kPsoRing, Function::kSphere, false, 0, 300, 1e-12, 1.0},
                      Case{Method::kDe, Function::kSphere, false, 0, 300, 1e-4, 0.7},
                      Case{Method::kPsoGlobal, Function::kSphere, true, 0, 300, 1e-12, 1.0},
                      Case{Method::kPsoRing, Function::kSphere, true, 0, 300, 1e-12, 1.0},
                      Case{Method::kDe, Function::kSphere, true, 0, 300, 1e-12, 1.0},
                      Case{Method::kPsoGlobal, Function::kRosenbrock, false, 0, 1000, 1.0, 0.4},
                      Case{Method::kPsoRing, Function::kRosenbrock, false, 0, 1000, 1.0, 0.4},
                      Case{Method::kDe, Function::kRosenbrock, false, 0, 1000, 1.0, 0.1},
                      Case{Method::kDe, Function::kRosenbrock, true, 0, 1000, 1.0, 0.6},
                      Case{Method::kPsoGlobal, Function::kRosenbrock, false, 1000, 300, 1e-10, 0.8},
                      Case{Method::kPsoRing, Function::kRosenbrock, false, 1000, 300, 1e-10, 0.7},
                      Case{Method::kDe, Function::kRosenbrock, false, 1000, 300, 1e-10, 0.7},
                      Case{Method::kPsoGlobal, Function::kRastrigin, false, 0, 1000, 1.0, 0.45},
                      Case{Method::kPsoRing, Function::kRastrigin, false, 0, 3000, 1.0, 0.3},
                      Case{Method::kDe, Function::kRastrigin, false, 0, 1000, 1.0, 0.8},
                      Case{Method::kDe, Function::kRastrigin, true, 0, 1000, 1.0, 0.9}),
    CaseName);

}  // namespace
}  // namespace evorec::optim
