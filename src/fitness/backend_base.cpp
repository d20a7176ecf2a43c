// Validation and job building common to all backends.
#include "fitness/backend_base.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"

namespace evorec::fitness {

void BackendBase::Evaluate(const std::vector<PoseQuery>& queries, bool reference_centric, bool exact, RunParams params,
                           std::vector<float>& fitness, std::vector<uint32_t>& inliers) {
  fitness.assign(queries.size(), 0.0f);
  inliers.assign(queries.size(), 0);
  if (queries.empty()) return;
  // SIGINT/SIGTERM: a huge batch takes seconds to prepare and run; the caller discards it.
  auto interrupted = [&] {
    if (!Interrupted()) return false;
    fitness.assign(queries.size(), std::numeric_limits<float>::infinity());
    return true;
  };
  if (interrupted()) return;
  params.field = strategy_ == Strategy::kField && !exact;
  // The CPU's reference-centric field is exact only out to the truncation's reach (the same
  // answers, most of the build's time saved); GPU texture paths keep exact fields.
  if (params.field)
    PrepareFields(reference_centric, reference_centric && kind() == BackendKind::kCpu
                                         ? std::sqrt(double(params.tau2))
                                         : 0.0);
  // Jobs grouped by reference, so consecutive jobs (threads, blocks) share one cloud's field in
  // the caches; results go back to the caller's order. Batches usually come grouped already.
  std::vector<size_t> order(queries.size());
  std::iota(order.begin(), order.end(), 0);
  auto by_reference = [&](size_t a, size_t b) { return queries[a].reference < queries[b].reference; };
  if (!std::is_sorted(order.begin(), order.end(), by_reference))
    std::stable_sort(order.begin(), order.end(), by_reference);
  if (interrupted()) return;
  std::vector<PoseQuery> sorted(queries.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = queries[order[i]];
  layout_.MakeJobs(sorted, reference_centric, params.visibility != 0, jobs_, params.max_query);
  if (interrupted()) return;
  std::vector<float> f(queries.size());
  std::vector<uint32_t> in(queries.size());
  Run(jobs_, params, f, in);
  for (size_t i = 0; i < order.size(); ++i) {
    fitness[order[i]] = f[i];
    inliers[order[i]] = in[i];
  }
}

void BackendBase::EvaluateTargetCentric(const std::vector<PoseQuery>& queries, std::vector<float>& fitness) {
  std::vector<uint32_t> unused;
  Evaluate(queries, false, false, RunParams{}, fitness, unused);
}

void BackendBase::EvaluateTargetCentricExact(const std::vector<PoseQuery>& queries, std::vector<float>& fitness,
                                             const std::vector<float>* inlier_distance,
                                             std::vector<uint32_t>* inliers) {
  std::vector<uint32_t> counts;
  Evaluate(queries, false, true, RunParams{}, fitness, counts);
  if (!inlier_distance || !inliers) return;
  if (inlier_distance->size() != queries.size())
    Fail(ExitCode::kSoftware, "fitness: " + std::to_string(inlier_distance->size()) + " inlier distances for " +
                                  std::to_string(queries.size()) + " queries");
  // The kernels count points within the truncation distance, which also truncates the fitness:
  // one more run per distinct distance (a reference's), whose fitness is not kept.
  inliers->assign(queries.size(), 0);
  std::vector<bool> done(queries.size(), false);
  std::vector<float> unused;
  for (size_t i = 0; i < queries.size(); ++i) {
    if (done[i]) continue;
    const float d = (*inlier_distance)[i];
    std::vector<size_t> same;
    std::vector<PoseQuery> group;
    for (size_t j = i; j < queries.size(); ++j) {
      if (!done[j] && (*inlier_distance)[j] == d) same.push_back(j), group.push_back(queries[j]), done[j] = true;
    }
    RunParams p;
    p.tau2 = d * d;
    Evaluate(group, false, true, p, unused, counts);
    for (size_t k = 0; k < same.size(); ++k) (*inliers)[same[k]] = counts[k];
  }
}

void BackendBase::EvaluateReferenceCentric(const std::vector<PoseQuery>& queries,
                                           const ReferenceCentricOptions& options, std::vector<float>& fitness,
                                           std::vector<uint32_t>& inliers) {
  if (!(options.tau > 0) || !std::isfinite(options.tau)) {
    Fail(ExitCode::kUsage, "fitness: tau must be a positive distance in metres, got " + std::to_string(options.tau));
  }
  RunParams p;
  p.tau2 = options.tau * options.tau;
  p.empty_value = p.tau2;
  p.visibility = options.visibility ? 1 : 0;
  for (int i = 0; i < 3; ++i) p.viewpoint[i] = options.viewpoint[i];
  Evaluate(queries, true, false, p, fitness, inliers);
}

void ShrinkBatchAfterOom(const std::string& api, const std::string& device, size_t n,
                         size_t bytes_per_pose, size_t& batch) {
  if (n == 1)
    Fail(ExitCode::kTempFail, api + ": cannot allocate the scratch buffers of even one pose (" +
                                  std::to_string(bytes_per_pose) + " bytes) on " + device +
                                  " (stage: evaluate)");
  batch = std::max<size_t>(1, n / 2);
  log::Warn(api + ": out of device memory for " + std::to_string(n) +
            " poses; retrying in batches of " + std::to_string(batch));
}

}  // namespace evorec::fitness
