// The lockstep search loop: every generation each running swarm proposes its whole population,
// one batched fitness call evaluates them all, then each swarm updates on its own. The update
// arithmetic and the random stream live in kernels_cl/optim_math.h so a device loop matches.
#include "optim/optimizer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/interrupt.h"
#include "kernels_cl/optim_math.h"
#include "optim/batch.h"

namespace evorec::optim {

namespace detail {
PolishResult PolishWith(const std::vector<Vec>& starts, const std::vector<double>& start_f,
                        const std::vector<Box>& boxes, Evaluator& evaluator,
                        const PolishOptions& options);
}  // namespace detail

namespace {

void Check(bool ok, const std::string& message) {
  if (!ok) throw Error(ExitCode::kUsage, "optimizer: " + message);
}

void Validate(const Params& p, const std::vector<Box>& boxes) {
  const int min_population = p.method == Method::kDe ? 3 : 1;
  Check(p.population >= min_population,
        "population must be at least " + std::to_string(min_population) + " for " +
            MethodName(p.method) + " (got " + std::to_string(p.population) +
            "); hint: the paper uses 24");
  Check(p.generations >= 0, "generations must be >= 0 (got " + std::to_string(p.generations) + ")");
  Check(std::isfinite(p.phi1) && std::isfinite(p.phi2) && std::isfinite(p.omega),
        "PSO phi1, phi2 and omega must be finite");
  Check(p.cr >= 0 && p.cr <= 1, "DE cr must be in [0, 1] (got " + std::to_string(p.cr) + ")");
  Check(p.f > 0 && p.f <= 2, "DE f must be in (0, 2] (got " + std::to_string(p.f) + ")");
  Check(p.time_budget_ms >= 0,
        "time budget must be >= 0 ms (got " + std::to_string(p.time_budget_ms) + "); 0 means none");
  Check(!std::isnan(p.fitness_threshold), "fitness threshold must not be NaN");
  Check(p.stagnation_generations >= 0, "stagnation generations must be >= 0 (0 = off)");
  Check(p.vmax_fraction >= 0 && std::isfinite(p.vmax_fraction),
        "vmax_fraction must be finite and >= 0 (0 = no velocity clamp)");
  Check(std::isfinite(p.omega_start) && std::isfinite(p.omega_end),
        "omega_start and omega_end must be finite");
  Check(p.polish_iterations >= 0, "polish iterations must be >= 0 (0 = off)");
  Check(p.polish_step > 0 && p.polish_step <= 1, "polish step must be in (0, 1] of the range");
  for (size_t s = 0; s < boxes.size(); ++s) {
    for (int d = 0; d < kDim; ++d) {
      const double lo = boxes[s].lower[d], hi = boxes[s].upper[d];
      Check(std::isfinite(lo) && std::isfinite(hi) && lo < hi,
            "box " + std::to_string(s) + " dimension " + std::to_string(d) +
                " needs finite lower < upper (got [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "])");
    }
  }
}

// One swarm's state in flat row-major arrays (n x 6), the layout optim_math.h works on.
struct Swarm {
  double lo[kDim], hi[kDim];
  int periodic[kDim];
  std::vector<double> x, v, pbest, pbest_f;  // PSO (pbest_f doubles as DE's current fitness)
  std::vector<double> trial, fi, cri, trial_f_param, trial_cr_param;  // DE / jDE
  int best = 0;
  int stagnant = 0;
  bool running = true;
  SwarmResult result;
};

Vec Row(const std::vector<double>& a, int i) {
  Vec v;
  std::copy(a.begin() + i * kDim, a.begin() + (i + 1) * kDim, v.begin());
  return v;
}

RunResult Run(const Params& params, const std::vector<Box>& boxes, detail::Evaluator& evaluator,
              const Progress& progress) {
  Validate(params, boxes);
  const detail::Deadline deadline(params.time_budget_ms);
  const int n = params.population;
  const int n_swarms = static_cast<int>(boxes.size());
  const bool de = params.method == Method::kDe;
  RunResult run;
  if (n_swarms == 0) return run;

  std::vector<Swarm> swarms(n_swarms);
  for (int s = 0; s < n_swarms; ++s) {
    // Drawing a huge population takes seconds: SIGINT/SIGTERM stops it per swarm (the loop
    // below then ends before any evaluation).
    if (Interrupted()) break;
    Swarm& w = swarms[s];
    for (int d = 0; d < kDim; ++d) {
      w.lo[d] = boxes[s].lower[d];
      w.hi[d] = boxes[s].upper[d];
      w.periodic[d] = boxes[s].periodic[d] ? 1 : 0;
    }
    w.x.resize(n * kDim);
    w.v.assign(n * kDim, 0.0);
    w.pbest_f.assign(n, std::numeric_limits<double>::infinity());
    for (int i = 0; i < n; ++i) {
      evorec_init_particle(&w.x[i * kDim], de ? nullptr : &w.v[i * kDim], w.lo, w.hi,
                           params.vmax_fraction, params.seed, static_cast<evorec_u32>(s),
                           static_cast<evorec_u32>(i));
    }
    w.pbest = w.x;
    if (de) {
      w.trial = w.x;
      w.fi.assign(n, params.f);
      w.cri.assign(n, params.cr);
      w.trial_f_param = w.fi;
      w.trial_cr_param = w.cri;
    }
  }

  std::vector<Vec> points, pad(n_swarms);
  std::vector<int> owner;
  std::vector<double> values;
  // Evaluates the candidates (x for PSO, trial for DE) of the running swarms in one call.
  auto evaluate = [&](bool initial) {
    points.clear();
    owner.clear();
    for (int s = 0; s < n_swarms; ++s) {
      const Swarm& w = swarms[s];
      pad[s] = w.result.best_x;
      if (!w.running) continue;
      const std::vector<double>& cand = (de && !initial) ? w.trial : w.x;
      for (int i = 0; i < n; ++i) {
        points.push_back(Row(cand, i));
        owner.push_back(s);
      }
    }
    evaluator.Evaluate(points, owner, pad, values);
  };
  // Takes this generation's values, updates bests and the stopping rules of each swarm.
  auto absorb = [&](int generation) {
    size_t k = 0;
    double overall = std::numeric_limits<double>::infinity();
    for (int s = 0; s < n_swarms; ++s) {
      Swarm& w = swarms[s];
      if (w.running) {
        for (int i = 0; i < n; ++i, ++k) {
          const double fv = values[k];
          if (generation == 0) {
            w.pbest_f[i] = fv;
          } else if (de) {
            if (!(fv > w.pbest_f[i])) {  // DE keeps the trial on ties (drifts across plateaus)
              std::copy(w.trial.begin() + i * kDim, w.trial.begin() + (i + 1) * kDim,
                        w.x.begin() + i * kDim);
              w.pbest_f[i] = fv;
              w.fi[i] = w.trial_f_param[i];
              w.cri[i] = w.trial_cr_param[i];
            }
          } else if (fv < w.pbest_f[i]) {
            std::copy(w.x.begin() + i * kDim, w.x.begin() + (i + 1) * kDim,
                      w.pbest.begin() + i * kDim);
            w.pbest_f[i] = fv;
          }
        }
        w.best = evorec_argmin(w.pbest_f.data(), n);
        const double best_f = w.pbest_f[w.best];
        if (best_f < w.result.best_f) {
          w.stagnant = 0;
        } else {
          ++w.stagnant;
        }
        if (generation == 0 || best_f < w.result.best_f) {
          w.result.best_f = best_f;
          w.result.best_x = Row(de ? w.x : w.pbest, w.best);
        }
        w.result.history.push_back(w.result.best_f);
        w.result.generations = generation;
        if (w.result.best_f <= params.fitness_threshold) w.running = false;
        if (generation > 0 && params.stagnation_generations > 0 &&
            w.stagnant >= params.stagnation_generations) {
          w.running = false;
        }
      }
      overall = std::min(overall, w.result.best_f);
    }
    run.generations = generation;
    if (progress) progress(generation, overall);
  };

  bool started = false;
  for (int g = 0; g <= params.generations; ++g) {
    if (Interrupted()) {
      run.status = Status::kInterrupted;
      break;
    }
    if (g > 0 && deadline.Passed()) {
      run.status = Status::kTimeout;
      break;
    }
    if (std::none_of(swarms.begin(), swarms.end(), [](const Swarm& w) { return w.running; })) {
      break;
    }
    if (g > 0) {
      const double omega =
          params.adaptive ? params.omega_start + (params.omega_end - params.omega_start) * (g - 1) /
                                                     std::max(1, params.generations - 1)
                          : params.omega;
      for (int s = 0; s < n_swarms; ++s) {
        Swarm& w = swarms[s];
        if (!w.running) continue;
        const auto su = static_cast<evorec_u32>(s), gu = static_cast<evorec_u32>(g);
        for (int i = 0; i < n; ++i) {
          const auto iu = static_cast<evorec_u32>(i);
          if (de) {
            double fp = params.f, crp = params.cr;
            if (params.adaptive) {
              evorec_jde_adapt(w.fi[i], w.cri[i], params.seed, su, gu, iu, &fp, &crp);
            }
            w.trial_f_param[i] = fp;
            w.trial_cr_param[i] = crp;
            evorec_de_trial(w.x.data(), n, i, w.best, fp, crp, w.lo, w.hi, w.periodic, params.seed,
                            su, gu, &w.trial[i * kDim]);
          } else {
            const int nb = params.method == Method::kPsoRing
                               ? evorec_ring_best(w.pbest_f.data(), n, i)
                               : w.best;
            evorec_pso_particle(&w.x[i * kDim], &w.v[i * kDim], &w.pbest[i * kDim],
                                &w.pbest[nb * kDim], w.lo, w.hi, w.periodic, omega, params.phi1,
                                params.phi2, params.vmax_fraction, params.seed, su, gu, iu);
          }
        }
      }
    }
    // A huge swarm's update and batch take seconds: poll around them too (F7: stop within 1 s).
    // The first generation is always absorbed, so every swarm has a best to report.
    if (g > 0 && Interrupted()) {
      run.status = Status::kInterrupted;
      break;
    }
    evaluate(g == 0);
    if (g > 0 && Interrupted()) {
      run.status = Status::kInterrupted;
      break;
    }
    absorb(g);
    started = true;
  }

  for (Swarm& w : swarms) {
    w.result.search_best_f = w.result.best_f;
  }
  if (started && run.status == Status::kOk && params.polish_iterations > 0) {
    std::vector<Vec> starts;
    std::vector<double> start_f;
    for (const Swarm& w : swarms) {
      starts.push_back(w.result.best_x);
      start_f.push_back(w.result.best_f);
    }
    PolishOptions options;
    options.iterations = params.polish_iterations;
    options.step = params.polish_step;
    options.time_budget_ms = deadline.RemainingMs();
    const PolishResult polished = detail::PolishWith(starts, start_f, boxes, evaluator, options);
    for (int s = 0; s < n_swarms; ++s) {
      swarms[s].result.best_x = polished.x[s];
      swarms[s].result.best_f = polished.f[s];
    }
    run.status = polished.status;
  }
  for (Swarm& w : swarms) run.swarms.push_back(std::move(w.result));
  run.evaluations = evaluator.evaluations();
  run.fitness_calls = evaluator.calls();
  return run;
}

}  // namespace

Params Params::Defaults(Method method) {
  Params p;
  p.method = method;
  p.population = 24;
  p.generations = 90;
  switch (method) {
    case Method::kPsoGlobal:
      p.phi1 = 1.8, p.phi2 = 0.7, p.omega = 0.72;
      break;
    case Method::kPsoRing:
      p.phi1 = 1.19, p.phi2 = 1.19, p.omega = 0.5;
      break;
    case Method::kDe:
      p.cr = 0.9, p.f = 0.5;
      break;
  }
  return p;
}

RunResult Optimize(const Params& params, const std::vector<Box>& boxes, const BatchFitness& fitness,
                   const Progress& progress) {
  detail::Evaluator evaluator(fitness, static_cast<int>(boxes.size()), params.population);
  return Run(params, boxes, evaluator, progress);
}

RunResult Optimize(const Params& params, const std::vector<Box>& boxes,
                   const SwarmBatchFitness& fitness, const Progress& progress) {
  detail::Evaluator evaluator(fitness);
  return Run(params, boxes, evaluator, progress);
}

std::array<int, 2> RingNeighbours(int i, int n) {
  if (n < 1 || i < 0 || i >= n) {
    throw Error(ExitCode::kSoftware, "optimizer: ring particle " + std::to_string(i) +
                                         " is outside a swarm of " + std::to_string(n));
  }
  return {evorec_ring_left(i, n), evorec_ring_right(i, n)};
}

Method ParseMethod(const std::string& name) {
  if (name == "pso" || name == "pso-global") return Method::kPsoGlobal;
  if (name == "pso-ring") return Method::kPsoRing;
  if (name == "de") return Method::kDe;
  throw Error(ExitCode::kUsage, "unknown optimizer method '" + name +
                                    "': expected one of pso, pso-global, pso-ring, de");
}

std::string MethodName(Method method) {
  switch (method) {
    case Method::kPsoGlobal:
      return "pso-global";
    case Method::kPsoRing:
      return "pso-ring";
    case Method::kDe:
      return "de";
  }
  return "unknown";
}

}  // namespace evorec::optim
