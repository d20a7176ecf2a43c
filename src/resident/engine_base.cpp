// Validation, flattening of a run into kernel arrays, and unpacking of what the device returns,
// shared by the CUDA and OpenCL engines.
#include "resident/engine_base.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace evorec::resident {
namespace {

// The EVOREC_CFG_* / EVOREC_COEF_* indices of kernels_cl/search.cl.
enum Cfg {
  kSwarms,
  kPop,
  kMethod,
  kAdaptive,
  kGens,
  kChunks,
  kStagnation,
  kScene,
  kVisibility,
  kCfgCount
};
enum Coef {
  kOmega,
  kPhi1,
  kPhi2,
  kVmax,
  kF,
  kCr,
  kOmegaStart,
  kOmegaEnd,
  kThreshold,
  kTau2,
  kDivisor,
  kViewX,
  kViewY,
  kViewZ,
  kCoefCount
};

void Check(bool ok, const std::string& message) {
  if (!ok) Fail(ExitCode::kUsage, "device loop: " + message);
}

// The scene objective of particle k from its partials, as evorec_search_step_swarm absorbs it.
double SceneValue(const std::vector<float>& partial, size_t k, const HostRun& run, double points) {
  float sum = 0.0f, counted = 0.0f, inliers = 0.0f;
  for (int c = 0; c < run.chunks; ++c) {
    const float* v = partial.data() + (k * run.chunks + c) * EVOREC_PARTIAL;
    sum += v[0], counted += v[1], inliers += v[2];
  }
  const float tau2 = static_cast<float>(run.coef[kTau2]);
  const float fit = counted > 0.0f ? sum / counted : tau2;  // as evorec_reduce
  return double(fit) / run.coef[kDivisor] - double(inliers) / points;
}

}  // namespace

bool Supports(const optim::Params& params, std::string* why) {
  std::string reason;
  if (params.polish_iterations > 0) reason = "it has no Nelder-Mead polish (polish_iterations > 0)";
  if (params.time_budget_ms > 0) reason = "a run on the device cannot be cut short by a time budget";
  if (why) *why = reason;
  return reason.empty();
}

HostRun EngineBase::Prepare(const optim::Params& p, const std::vector<BatchSearch>& searches,
                            bool batch, bool keep_population,
                            const fitness::SceneObjective* scene) {
  std::string why;
  const bool supported = Supports(p, &why);
  Check(supported, why + "; hint: use the host loop (optim::Optimize)");
  const int min_population = p.method == optim::Method::kDe ? 3 : 1;
  Check(p.population >= min_population, "population must be at least " + std::to_string(min_population) +
                                            " (got " + std::to_string(p.population) + ")");
  Check(p.generations >= 0, "generations must be >= 0 (got " + std::to_string(p.generations) + ")");
  Check(p.stagnation_generations >= 0, "stagnation generations must be >= 0");
  Check(!std::isnan(p.fitness_threshold), "fitness threshold must not be NaN");
  Check(layout().has_target() || batch, "no target set; hint: call SetTarget first");
  Check(!(batch && scene), "a batch runs target-centric searches only");
  if (scene) {
    const float tau = scene->options.tau;
    Check(tau > 0 && std::isfinite(tau),
          "the scene objective's tau must be a positive distance, got " + std::to_string(tau));
    Check(scene->divisor > 0 && std::isfinite(scene->divisor),
          "the scene objective's divisor must be positive, got " + std::to_string(scene->divisor));
  }
  const int n_refs = static_cast<int>(layout().references());
  const int n_targets = static_cast<int>(layout().batch_targets());
  HostRun run;
  run.population = p.population;
  run.generations = p.generations;
  run.keep_population = keep_population;
  run.scene = scene != nullptr;
  run.references = n_refs;
  for (size_t k = 0; k < searches.size(); ++k) {
    const BatchSearch& search = searches[k];
    const std::string which = batch ? "search " + std::to_string(k) + " " : "";
    Check(search.swarm_reference.size() == search.boxes.size(),
          which + "one reference per box expected, got " +
              std::to_string(search.swarm_reference.size()) + " for " +
              std::to_string(search.boxes.size()) + " boxes");
    Check(!batch || (search.target >= 0 && search.target < n_targets),
          which + "names batch target " + std::to_string(search.target) + ", but " +
              std::to_string(n_targets) + " are uploaded; hint: call SetBatchTargets first");
    for (size_t j = 0; j < search.boxes.size(); ++j) {
      const int r = search.swarm_reference[j];
      Check(r >= 0 && r < n_refs, which + "box " + std::to_string(j) + " names reference " +
                                      std::to_string(r) + ", but " + std::to_string(n_refs) +
                                      " are uploaded");
      run.ref.push_back((batch ? search.target * n_refs : 0) + r);
      run.rng.push_back(static_cast<int>(static_cast<uint32_t>(search.seed & 0xffffffffu)));
      run.rng.push_back(static_cast<int>(static_cast<uint32_t>(search.seed >> 32)));
      run.rng.push_back(static_cast<int>(j));
      for (int d = 0; d < optim::kDim; ++d) {
        const double lo = search.boxes[j].lower[d], hi = search.boxes[j].upper[d];
        Check(std::isfinite(lo) && std::isfinite(hi) && lo < hi,
              which + "box " + std::to_string(j) + " dimension " + std::to_string(d) +
                  " needs finite lower < upper");
        run.lo.push_back(lo);
        run.hi.push_back(hi);
        run.per.push_back(search.boxes[j].periodic[d] ? 1 : 0);
      }
    }
  }
  run.swarms = static_cast<int>(run.ref.size());
  Check(run.particles() < (size_t(1) << 24), "swarms x population must stay below 2^24");
  // One identity query per reference gives each reference's job geometry (the scene objective:
  // its points and normals over the target's field; the kernels pose them forward).
  backend_.PrepareFields(run.scene);
  std::vector<fitness::PoseQuery> queries(n_refs);
  for (int r = 0; r < n_refs; ++r) queries[r].reference = r;
  int max_query = 0;
  if (batch) {
    for (int t = 0; t < n_targets; ++t) {
      std::vector<evorec_job> jobs;
      int most = 0;
      layout().MakeJobs(queries, false, false, jobs, most, t);
      run.tmpl.insert(run.tmpl.end(), jobs.begin(), jobs.end());
      max_query = std::max(max_query, most);
    }
  } else {
    layout().MakeJobs(queries, run.scene, run.scene && scene->options.visibility, run.tmpl,
                      max_query);
  }
  run.chunks = (max_query + EVOREC_CHUNK - 1) / EVOREC_CHUNK;
  for (const BatchSearch& search : searches) {
    if (search.boxes.empty()) continue;
    const int points = run.tmpl[size_t(batch ? search.target * n_refs : 0)].query_count;
    const size_t chunks = size_t(run.scene ? run.chunks : (points + EVOREC_CHUNK - 1) / EVOREC_CHUNK);
    run.search_blocks = std::max(run.search_blocks, search.boxes.size() * size_t(p.population) * chunks);
  }
  Check(run.blocks() < (size_t(1) << 31), "too many particles x target chunks for one launch");
  run.cfg.assign(kCfgCount, 0);
  run.cfg[kSwarms] = run.swarms;
  run.cfg[kPop] = p.population;
  run.cfg[kMethod] = p.method == optim::Method::kPsoGlobal ? 0 : (p.method == optim::Method::kPsoRing ? 1 : 2);
  run.cfg[kAdaptive] = p.adaptive ? 1 : 0;
  run.cfg[kGens] = p.generations;
  run.cfg[kChunks] = run.chunks;
  run.cfg[kStagnation] = p.stagnation_generations;
  run.cfg[kScene] = run.scene ? 1 : 0;
  run.cfg[kVisibility] = run.scene && scene->options.visibility ? 1 : 0;
  run.coef.assign(kCoefCount, 0.0);
  run.coef[kOmega] = p.omega;
  run.coef[kPhi1] = p.phi1;
  run.coef[kPhi2] = p.phi2;
  run.coef[kVmax] = p.vmax_fraction;
  run.coef[kF] = p.f;
  run.coef[kCr] = p.cr;
  run.coef[kOmegaStart] = p.omega_start;
  run.coef[kOmegaEnd] = p.omega_end;
  run.coef[kThreshold] = p.fitness_threshold;
  if (run.scene) {
    const float tau = scene->options.tau;
    run.coef[kTau2] = double(tau * tau);  // the float tau^2 the backend truncates at
    run.coef[kDivisor] = scene->divisor;
    run.coef[kViewX] = scene->options.viewpoint[0];
    run.coef[kViewY] = scene->options.viewpoint[1];
    run.coef[kViewZ] = scene->options.viewpoint[2];
  }
  return run;
}

ResidentResult EngineBase::Run(const optim::Params& params, const std::vector<optim::Box>& boxes,
                               const std::vector<int>& swarm_reference, bool keep_population,
                               const fitness::SceneObjective* scene) {
  if (boxes.empty()) return {};
  return RunPrepared(
      Prepare(params, {{boxes, swarm_reference, 0, params.seed}}, false, keep_population, scene));
}

ResidentResult EngineBase::RunBatch(const optim::Params& params,
                                    const std::vector<BatchSearch>& searches) {
  const HostRun run = Prepare(params, searches, true, false, nullptr);
  if (run.swarms == 0) return {};
  return RunPrepared(run);
}

ResidentResult EngineBase::RunPrepared(const HostRun& run) {
  ResidentResult result;
  const bool keep_population = run.keep_population;
  const auto t0 = std::chrono::steady_clock::now();
  RawResult raw;
  Execute(run, raw);
  result.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const int G = run.generations;
  for (int s = 0; s < run.swarms; ++s) {
    optim::SwarmResult sw;
    for (int d = 0; d < optim::kDim; ++d) sw.best_x[d] = raw.res_x[size_t(s) * optim::kDim + d];
    sw.best_f = raw.res_f[s];
    sw.search_best_f = sw.best_f;
    sw.generations = raw.gens_run[s];
    sw.history.assign(raw.hist.begin() + size_t(s) * (G + 1), raw.hist.begin() + size_t(s) * (G + 1) + sw.generations + 1);
    result.generations = std::max(result.generations, sw.generations);
    result.evaluations += uint64_t(sw.generations + 1) * uint64_t(run.population);
    result.swarms.push_back(std::move(sw));
  }
  if (keep_population) {
    const size_t n = run.particles();
    result.population.resize(n);
    result.population_f.resize(n);
    for (size_t k = 0; k < n; ++k) {
      for (int d = 0; d < optim::kDim; ++d) result.population[k][d] = raw.cand[k * optim::kDim + d];
      const double count = run.tmpl[run.ref[k / run.population]].query_count;
      if (run.scene) {
        result.population_f[k] = SceneValue(raw.partial, k, run, count);
        continue;
      }
      float sum = 0.0f;
      for (int c = 0; c < run.chunks; ++c) sum += raw.partial[k * run.chunks + c];
      result.population_f[k] = static_cast<float>(sum / count);
    }
  }
  return result;
}

}  // namespace evorec::resident
