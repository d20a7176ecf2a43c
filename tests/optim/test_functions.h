// Benchmark functions for the optimizer tests: 6-D sphere, Rosenbrock and Rastrigin with their
// optimum shifted to a seed-dependent point inside the box [-5, 5]^6.
#pragma once
#include <cmath>
#include <random>
#include <string>

#include "optim/optimizer.h"

namespace evorec::optim::testing {

enum class Function { kSphere, kRosenbrock, kRastrigin };

inline std::string FunctionName(Function f) {
  switch (f) {
    case Function::kSphere:
      return "sphere";
    case Function::kRosenbrock:
      return "rosenbrock";
    case Function::kRastrigin:
      return "rastrigin";
  }
  return "?";
}

/// f(x) with its global minimum 0 at x = shift.
inline double Evaluate(Function fn, const Vec& x, const Vec& shift) {
  double sum = 0;
  switch (fn) {
    case Function::kSphere:
      for (int d = 0; d < kDim; ++d) sum += (x[d] - shift[d]) * (x[d] - shift[d]);
      break;
    case Function::kRosenbrock:
      for (int d = 0; d + 1 < kDim; ++d) {
        const double z0 = x[d] - shift[d] + 1, z1 = x[d + 1] - shift[d + 1] + 1;
        sum += 100 * (z1 - z0 * z0) * (z1 - z0 * z0) + (1 - z0) * (1 - z0);
      }
      break;
    case Function::kRastrigin:
      sum = 10.0 * kDim;
      for (int d = 0; d < kDim; ++d) {
        const double z = x[d] - shift[d];
        sum += z * z - 10 * std::cos(2 * M_PI * z);
      }
      break;
  }
  return sum;
}

inline Box CubeBox(double half_width = 5.0) {
  Box box;
  box.lower.fill(-half_width);
  box.upper.fill(half_width);
  return box;
}

/// Optimum location for a seed: uniform in [-2.5, 2.5]^6 (well inside the box).
inline Vec ShiftFor(uint64_t seed) {
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  Vec s;
  for (double& v : s) v = u(rng);
  return s;
}

inline BatchFitness MakeFitness(Function fn, const Vec& shift) {
  return [fn, shift](const std::vector<Vec>& x, std::vector<double>& f) {
    for (size_t k = 0; k < x.size(); ++k) f[k] = Evaluate(fn, x[k], shift);
  };
}

}  // namespace evorec::optim::testing
