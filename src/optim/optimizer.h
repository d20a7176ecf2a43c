// Population-based optimizers (PSO global/ring, DE) over a batched fitness: many independent
// swarms advance in lockstep so that one fitness call evaluates every particle of every swarm.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace evorec::optim {

constexpr int kDim = 6;
using Vec = std::array<double, kDim>;

enum class Method { kPsoGlobal, kPsoRing, kDe };

/// Search box of one swarm; periodic dimensions wrap instead of being clamped.
struct Box {
  Vec lower{};
  Vec upper{};
  std::array<bool, kDim> periodic{};
};

/// Parameters; `Defaults(method)` gives the paper's Table 1.
struct Params {
  Method method = Method::kPsoGlobal;
  int population = 24;
  int generations = 90;
  double phi1 = 1.8, phi2 = 0.7, omega = 0.72;  ///< PSO (global defaults; ring: 1.19, 1.19, 0.5)
  double cr = 0.9, f = 0.5;                     ///< DE target-to-best/1/exp
  uint64_t seed = 1;
  double time_budget_ms = 0;  ///< 0 = none
  double fitness_threshold = -std::numeric_limits<double>::infinity();  ///< stop when reached
  int stagnation_generations = 0;  ///< stop a swarm after this many generations without gain; 0 = off
  bool adaptive = false;           ///< self-adapting parameters (beyond the paper)

  static Params Defaults(Method method);
};

/// Evaluates x (all swarms' particles, swarm-major: swarm s particle i at s*population+i) and
/// fills f with one value each. Must be deterministic for a given x.
using BatchFitness = std::function<void(const std::vector<Vec>& x, std::vector<double>& f)>;

struct SwarmResult {
  Vec best_x{};
  double best_f = std::numeric_limits<double>::infinity();
  int generations = 0;          ///< generations this swarm ran
  std::vector<double> history;  ///< best fitness after each generation
};

enum class Status { kOk, kTimeout, kInterrupted };

struct RunResult {
  std::vector<SwarmResult> swarms;
  Status status = Status::kOk;
  int generations = 0;
  uint64_t evaluations = 0;
};

/// Called after every generation with (generation, best fitness over all swarms).
using Progress = std::function<void(int generation, double best)>;

/// Runs one optimization per box, all in lockstep; swarm s draws from the counter-based RNG
/// stream (seed, s), so adding swarms never changes another swarm's numbers.
RunResult Optimize(const Params& params, const std::vector<Box>& boxes, const BatchFitness& fitness,
                   const Progress& progress = {});

Method ParseMethod(const std::string& name);  ///< "pso", "pso-global", "pso-ring", "de"
std::string MethodName(Method method);        ///< "pso-global", "pso-ring", "de"

}  // namespace evorec::optim
