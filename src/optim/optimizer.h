// Population-based optimizers (PSO global/ring, DE) over a batched fitness: many independent
// swarms advance in lockstep so that one fitness call evaluates every particle of every swarm.
// Restarts are simply more swarms: pass the same box several times (each gets its own stream).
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

/// Search box of one swarm; periodic dimensions wrap into [lower, upper) instead of being clamped.
struct Box {
  Vec lower{};
  Vec upper{};
  std::array<bool, kDim> periodic{};
};

/// Parameters; `Defaults(method)` gives the paper's Table 1. Generation 0 evaluates the initial
/// population; generations 1..`generations` each update and evaluate it once.
struct Params {
  Method method = Method::kPsoGlobal;           ///< algorithm
  int population = 24;                          ///< particles (individuals) per swarm
  int generations = 90;                         ///< update steps after the initial evaluation
  double phi1 = 1.8, phi2 = 0.7, omega = 0.72;  ///< PSO (global defaults; ring: 1.19, 1.19, 0.5)
  double cr = 0.9, f = 0.5;                     ///< DE target-to-best/1/exp
  uint64_t seed = 1;                            ///< Philox key: fixes the whole run
  double time_budget_ms = 0;  ///< wall-clock budget for the whole call, 0 = none (-> kTimeout)
  /// a swarm stops once its best <= this
  double fitness_threshold = -std::numeric_limits<double>::infinity();
  /// stop a swarm after this many generations without a strict gain of its best; 0 = off
  int stagnation_generations = 0;
  /// beyond the paper: jDE self-adaptive F/Cr (DE), inertia omega_start -> omega_end (PSO)
  bool adaptive = false;
  double vmax_fraction = 0.2;  ///< PSO |v_d| <= vmax_fraction * range_d; 0 = no clamp
  /// adaptive PSO: inertia decreasing linearly from omega_start to omega_end over generations
  double omega_start = 0.9, omega_end = 0.4;
  int polish_iterations = 0;  ///< beyond the paper: Nelder-Mead iterations on each best; 0 = off
  double polish_step = 0.01;  ///< Nelder-Mead initial simplex edge, as a fraction of each range

  static Params Defaults(Method method);
};

/// Evaluates x (all swarms' particles, swarm-major: swarm s particle i at s*population+i) and
/// fills f with one value each. Must be deterministic for a given x. Every call holds all
/// swarms: the slots of a stopped swarm hold its best point and their values are ignored (use
/// SwarmBatchFitness to evaluate only the running swarms); polish batches use the same layout,
/// padded likewise. NaN counts as +infinity.
using BatchFitness = std::function<void(const std::vector<Vec>& x, std::vector<double>& f)>;
/// Evaluates x[k] for swarm swarm[k] (running swarms only, any count per swarm) into f[k].
using SwarmBatchFitness = std::function<void(
    const std::vector<Vec>& x, const std::vector<int>& swarm, std::vector<double>& f)>;

struct SwarmResult {
  Vec best_x{};                                             ///< best point found (after polish)
  double best_f = std::numeric_limits<double>::infinity();  ///< its fitness
  int generations = 0;                                      ///< update generations this swarm ran
  std::vector<double> history;  ///< best fitness after each generation, [0] = initial population
  double search_best_f = std::numeric_limits<double>::infinity();  ///< best before polish
};

enum class Status { kOk, kTimeout, kInterrupted };

struct RunResult {
  std::vector<SwarmResult> swarms;  ///< one per box, in box order
  Status status = Status::kOk;      ///< kTimeout / kInterrupted still carry the best so far
  int generations = 0;              ///< lockstep generations run (the longest swarm)
  uint64_t evaluations = 0;         ///< points handed to the fitness (search and polish)
  int fitness_calls = 0;            ///< batched fitness calls (search and polish)
};

/// Called after every generation with (generation, best fitness over all swarms).
using Progress = std::function<void(int generation, double best)>;

/// Runs one optimization per box, all in lockstep; swarm s draws from the counter-based RNG
/// stream (seed, s), so adding swarms never changes another swarm's numbers.
RunResult Optimize(const Params& params, const std::vector<Box>& boxes, const BatchFitness& fitness,
                   const Progress& progress = {});
/// The same run, but each call evaluates only the particles of the swarms still running.
RunResult Optimize(const Params& params, const std::vector<Box>& boxes,
                   const SwarmBatchFitness& fitness, const Progress& progress = {});

/// Options of the Nelder-Mead polish.
struct PolishOptions {
  int iterations = 100;       ///< Nelder-Mead iterations per start point
  double step = 0.01;         ///< initial simplex edge as a fraction of each box range
  double time_budget_ms = 0;  ///< 0 = none
};
/// Result of Polish: one point per start, never worse than the start.
struct PolishResult {
  std::vector<Vec> x;           ///< polished points
  std::vector<double> f;        ///< their fitness
  uint64_t evaluations = 0;     ///< points evaluated
  int fitness_calls = 0;        ///< batched calls
  Status status = Status::kOk;  ///< kTimeout / kInterrupted when cut short
};
/// Nelder-Mead from starts[s] (fitness start_f[s]) inside boxes[s], all simplices in lockstep:
/// each iteration evaluates reflection, expansion and both contractions of every simplex in
/// one fitness call (a shrink takes one more). Periodic dims are wrapped only for evaluation.
PolishResult Polish(const std::vector<Vec>& starts, const std::vector<double>& start_f,
                    const std::vector<Box>& boxes, const SwarmBatchFitness& fitness,
                    const PolishOptions& options = {});

/// Ring topology K = 1: the two neighbours {i-1, i+1} (mod n) of particle i.
std::array<int, 2> RingNeighbours(int i, int n);

Method ParseMethod(const std::string& name);  ///< "pso", "pso-global", "pso-ring", "de"
std::string MethodName(Method method);        ///< "pso-global", "pso-ring", "de"

}  // namespace evorec::optim
