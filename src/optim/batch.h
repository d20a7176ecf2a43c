// Internal: one way to evaluate (point, swarm) lists through either fitness signature, counting
// calls and points, and the wall-clock deadline shared by search and polish.
#pragma once
#include <chrono>
#include <cstdint>
#include <vector>

#include "optim/optimizer.h"

namespace evorec::optim::detail {

class Evaluator {
 public:
  /// plain: full swarm-major layout of n_swarms * population slots per call.
  Evaluator(const BatchFitness& plain, int n_swarms, int population);
  explicit Evaluator(const SwarmBatchFitness& swarm_fitness);

  /// f[k] = fitness of x[k] for swarm swarm[k]; `pad[s]` fills unused slots of the plain layout.
  /// NaN becomes +infinity. Throws Error(kSoftware) when the fitness returns the wrong count.
  void Evaluate(const std::vector<Vec>& x, const std::vector<int>& swarm,
                const std::vector<Vec>& pad, std::vector<double>& f);

  uint64_t evaluations() const { return evaluations_; }
  int calls() const { return calls_; }

 private:
  void Call(const std::vector<Vec>& x, const std::vector<int>* swarm, std::vector<double>& f);

  const BatchFitness* plain_ = nullptr;
  const SwarmBatchFitness* swarm_fitness_ = nullptr;
  int n_swarms_ = 0;
  int population_ = 0;
  uint64_t evaluations_ = 0;
  int calls_ = 0;
};

/// A wall-clock budget; 0 ms means none.
class Deadline {
 public:
  explicit Deadline(double budget_ms);
  bool Passed() const;
  double RemainingMs() const;  ///< 0 when there is no budget

 private:
  std::chrono::steady_clock::time_point start_;
  double budget_ms_;
};

}  // namespace evorec::optim::detail
