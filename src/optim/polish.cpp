// Nelder-Mead polish of many start points in lockstep. Each iteration evaluates all four
// candidate points (reflection, expansion, outside and inside contraction) speculatively, so a
// device backend pays one batched call per iteration instead of up to three dependent ones.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/error.h"
#include "core/interrupt.h"
#include "kernels_cl/optim_math.h"
#include "optim/batch.h"
#include "optim/optimizer.h"

namespace evorec::optim {
namespace detail {
namespace {

constexpr int kVertices = kDim + 1;

struct Simplex {
  std::array<Vec, kVertices> p;  // unwrapped in periodic dims (a simplex never straddles a seam)
  std::array<double, kVertices> f;
  bool active = true;
};

// Clamps bounded dims (the vertex stays in the box); periodic dims stay unwrapped.
Vec Clamp(Vec x, const Box& box) {
  for (int d = 0; d < kDim; ++d) {
    if (!box.periodic[d]) x[d] = std::clamp(x[d], box.lower[d], box.upper[d]);
  }
  return x;
}
Vec Wrap(Vec x, const Box& box) {
  for (int d = 0; d < kDim; ++d) {
    if (box.periodic[d]) x[d] = evorec_wrap(x[d], box.lower[d], box.upper[d]);
  }
  return x;
}

void Sort(Simplex& s) {
  std::array<int, kVertices> order;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return s.f[a] < s.f[b]; });
  Simplex sorted = s;
  for (int k = 0; k < kVertices; ++k) {
    sorted.p[k] = s.p[order[k]];
    sorted.f[k] = s.f[order[k]];
  }
  s = sorted;
}

bool Converged(const Simplex& s, const Box& box) {
  if (s.f[kVertices - 1] - s.f[0] <= 1e-15 * std::abs(s.f[0])) return true;
  double diameter = 0;
  for (int k = 1; k < kVertices; ++k) {
    for (int d = 0; d < kDim; ++d) {
      diameter =
          std::max(diameter, std::abs(s.p[k][d] - s.p[0][d]) / (box.upper[d] - box.lower[d]));
    }
  }
  return diameter < 1e-15;
}

Vec Along(const Vec& c, const Vec& worst, double t) {  // c + t (c - worst)
  Vec r;
  for (int d = 0; d < kDim; ++d) r[d] = c[d] + t * (c[d] - worst[d]);
  return r;
}

}  // namespace

PolishResult PolishWith(const std::vector<Vec>& starts, const std::vector<double>& start_f,
                        const std::vector<Box>& boxes, Evaluator& evaluator,
                        const PolishOptions& options) {
  if (starts.size() != boxes.size() || start_f.size() != boxes.size()) {
    throw Error(ExitCode::kSoftware, "polish: " + std::to_string(starts.size()) + " starts, " +
                                         std::to_string(start_f.size()) + " values and " +
                                         std::to_string(boxes.size()) +
                                         " boxes; hint: pass one of each per swarm");
  }
  if (options.iterations < 0 || !(options.step > 0 && options.step <= 1)) {
    throw Error(ExitCode::kUsage, "polish: iterations must be >= 0 and step in (0, 1] (got " +
                                      std::to_string(options.iterations) + ", " +
                                      std::to_string(options.step) + ")");
  }
  const uint64_t evals_before = evaluator.evaluations();
  const int calls_before = evaluator.calls();
  const Deadline deadline(options.time_budget_ms);
  const int n = static_cast<int>(starts.size());
  PolishResult result;
  result.x = starts;
  result.f = start_f;

  std::vector<Simplex> simplices(n);
  std::vector<Vec> points, pad(n);
  std::vector<int> owner;
  std::vector<double> values;
  auto call = [&]() {
    for (int s = 0; s < n; ++s) pad[s] = Wrap(simplices[s].p[0], boxes[s]);
    evaluator.Evaluate(points, owner, pad, values);
  };

  // Initial simplex: the start plus one step along each axis (inwards at an upper bound).
  points.clear();
  owner.clear();
  for (int s = 0; s < n; ++s) {
    Simplex& sx = simplices[s];
    const Box& box = boxes[s];
    sx.p[0] = Clamp(starts[s], box);
    sx.f[0] = start_f[s];
    for (int d = 0; d < kDim; ++d) {
      Vec q = sx.p[0];
      const double step = options.step * (box.upper[d] - box.lower[d]);
      q[d] += (box.periodic[d] || q[d] + step <= box.upper[d]) ? step : -step;
      sx.p[d + 1] = q;
      points.push_back(Wrap(q, box));
      owner.push_back(s);
    }
  }
  if (options.iterations > 0 && !Interrupted()) {
    call();
    for (int s = 0, k = 0; s < n; ++s) {
      for (int d = 0; d < kDim; ++d) simplices[s].f[d + 1] = values[k++];
      Sort(simplices[s]);
    }
  } else {
    if (options.iterations > 0) result.status = Status::kInterrupted;
    for (Simplex& sx : simplices) sx.active = false;
  }

  std::vector<int> shrink;
  for (int it = 0; it < options.iterations; ++it) {
    if (Interrupted()) {
      result.status = Status::kInterrupted;
      break;
    }
    if (deadline.Passed()) {
      result.status = Status::kTimeout;
      break;
    }
    points.clear();
    owner.clear();
    for (int s = 0; s < n; ++s) {
      Simplex& sx = simplices[s];
      if (!sx.active) continue;
      Vec c{};
      for (int k = 0; k < kDim; ++k) {
        for (int d = 0; d < kDim; ++d) c[d] += sx.p[k][d] / kDim;
      }
      const Vec& worst = sx.p[kDim];
      for (double t : {1.0, 2.0, 0.5, -0.5}) {  // reflection, expansion, contractions
        points.push_back(Clamp(Along(c, worst, t), boxes[s]));
        owner.push_back(s);
      }
    }
    if (points.empty()) break;
    std::vector<Vec> candidates = points;
    for (size_t k = 0; k < points.size(); ++k) points[k] = Wrap(points[k], boxes[owner[k]]);
    call();
    shrink.clear();
    for (size_t k = 0; k < candidates.size(); k += 4) {
      Simplex& sx = simplices[owner[k]];
      const double fr = values[k], fe = values[k + 1], foc = values[k + 2], fic = values[k + 3];
      int take = -1;
      if (fr < sx.f[0]) {
        take = fe < fr ? 1 : 0;
      } else if (fr < sx.f[kDim - 1]) {
        take = 0;
      } else if (fr < sx.f[kDim]) {
        take = foc <= fr ? 2 : -1;
      } else {
        take = fic < sx.f[kDim] ? 3 : -1;
      }
      if (take >= 0) {
        sx.p[kDim] = candidates[k + take];
        sx.f[kDim] = values[k + take];
      } else {
        shrink.push_back(owner[k]);
      }
    }
    if (!shrink.empty()) {
      points.clear();
      owner.clear();
      for (int s : shrink) {
        Simplex& sx = simplices[s];
        for (int k = 1; k < kVertices; ++k) {
          for (int d = 0; d < kDim; ++d) sx.p[k][d] = sx.p[0][d] + 0.5 * (sx.p[k][d] - sx.p[0][d]);
          points.push_back(Wrap(sx.p[k], boxes[s]));
          owner.push_back(s);
        }
      }
      call();
      size_t k = 0;
      for (int s : shrink) {
        for (int v = 1; v < kVertices; ++v) simplices[s].f[v] = values[k++];
      }
    }
    for (int s = 0; s < n; ++s) {
      Simplex& sx = simplices[s];
      if (!sx.active) continue;
      Sort(sx);
      if (Converged(sx, boxes[s])) sx.active = false;
    }
  }

  for (int s = 0; s < n; ++s) {
    const Simplex& sx = simplices[s];
    if (sx.f[0] < result.f[s]) {
      result.x[s] = Wrap(sx.p[0], boxes[s]);
      result.f[s] = sx.f[0];
    }
  }
  result.evaluations = evaluator.evaluations() - evals_before;
  result.fitness_calls = evaluator.calls() - calls_before;
  return result;
}

}  // namespace detail

PolishResult Polish(const std::vector<Vec>& starts, const std::vector<double>& start_f,
                    const std::vector<Box>& boxes, const SwarmBatchFitness& fitness,
                    const PolishOptions& options) {
  detail::Evaluator evaluator(fitness);
  return detail::PolishWith(starts, start_f, boxes, evaluator, options);
}

}  // namespace evorec::optim
