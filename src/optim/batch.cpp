// Fitness adapters: the plain layout pads every swarm to `population` slots per call, so a
// caller indexing x by s*population+i always finds its swarm where it expects it.
#include "optim/batch.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace evorec::optim::detail {

Evaluator::Evaluator(const BatchFitness& plain, int n_swarms, int population)
    : plain_(&plain), n_swarms_(n_swarms), population_(population) {}

Evaluator::Evaluator(const SwarmBatchFitness& swarm_fitness) : swarm_fitness_(&swarm_fitness) {}

void Evaluator::Call(const std::vector<Vec>& x, const std::vector<int>* swarm,
                     std::vector<double>& f) {
  f.assign(x.size(), std::numeric_limits<double>::quiet_NaN());
  if (plain_) {
    (*plain_)(x, f);
  } else {
    (*swarm_fitness_)(x, *swarm, f);
  }
  if (f.size() != x.size()) {
    throw Error(ExitCode::kSoftware, "optimizer: the fitness returned " + std::to_string(f.size()) +
                                         " values for " + std::to_string(x.size()) +
                                         " points; hint: fill one value per point");
  }
  for (double& v : f) {
    if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
  }
  evaluations_ += x.size();
  ++calls_;
}

void Evaluator::Evaluate(const std::vector<Vec>& x, const std::vector<int>& swarm,
                         const std::vector<Vec>& pad, std::vector<double>& f) {
  f.assign(x.size(), std::numeric_limits<double>::infinity());
  if (x.empty()) return;
  if (swarm_fitness_) {
    Call(x, &swarm, f);
    return;
  }
  // Plain layout: the k-th point of swarm s in this request goes to call k / population,
  // slot s * population + k % population.
  std::vector<int> rank(x.size());
  std::vector<int> count(n_swarms_, 0);
  for (size_t k = 0; k < x.size(); ++k) rank[k] = count[swarm[k]]++;
  const int max_count = *std::max_element(count.begin(), count.end());
  const int n_calls = (max_count + population_ - 1) / population_;
  std::vector<Vec> slots(static_cast<size_t>(n_swarms_) * population_);
  std::vector<double> values;
  for (int c = 0; c < n_calls; ++c) {
    for (int s = 0; s < n_swarms_; ++s) {
      std::fill(slots.begin() + s * population_, slots.begin() + (s + 1) * population_, pad[s]);
    }
    for (size_t k = 0; k < x.size(); ++k) {
      if (rank[k] / population_ == c) slots[swarm[k] * population_ + rank[k] % population_] = x[k];
    }
    Call(slots, nullptr, values);
    for (size_t k = 0; k < x.size(); ++k) {
      if (rank[k] / population_ == c) f[k] = values[swarm[k] * population_ + rank[k] % population_];
    }
  }
}

Deadline::Deadline(double budget_ms)
    : start_(std::chrono::steady_clock::now()), budget_ms_(budget_ms) {}

double Deadline::RemainingMs() const {
  if (budget_ms_ <= 0) return 0;
  const double used =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  return std::max(budget_ms_ - used, 1e-9);
}

bool Deadline::Passed() const {
  if (budget_ms_ <= 0) return false;
  const double used =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  return used >= budget_ms_;
}

}  // namespace evorec::optim::detail
