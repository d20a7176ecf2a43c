#include "recognize/multistart.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "geometry/pose_compare.h"

namespace evorec::recognize {

double TargetCentricFitness(const NeighbourSearch& index, const std::vector<Point>& target,
                            const Pose& pose) {
  if (target.empty()) return 0.0;
  // Query in the reference's frame: one inverse transform per target point.
  const Pose inv = pose.Inverse();
  double sum = 0.0;
  for (const Point& p : target) {
    double d2 = 0.0;
    index.Nearest(inv * p.cast<double>(), &d2);
    sum += d2;
  }
  return sum / double(target.size());
}

double InlierFraction(const NeighbourSearch& index, const std::vector<Point>& target,
                      const Pose& pose, double tau) {
  if (target.empty()) return 0.0;
  const Pose inv = pose.Inverse();
  size_t inliers = 0;
  for (const Point& p : target) inliers += index.Nearest(inv * p.cast<double>(), nullptr, tau) >= 0;
  return double(inliers) / double(target.size());
}

IcpOptions TargetCentricIcp(int iterations, double min_improvement) {
  IcpOptions o;
  o.pairing = geometry::Pairing::kTargetToModel;
  o.max_iterations = iterations;
  o.min_improvement = min_improvement;
  return o;
}

IcpResult RefineIcp(const NeighbourSearch& index, const std::vector<Point>& reference,
                    const std::vector<Point>& target, const Pose& initial,
                    const IcpOptions& options) {
  IcpOptions o = options;
  o.grid = nullptr;
  return geometry::Icp({reference, target, &index}, initial, o);
}

std::vector<Pose> RotatedStarts(const Pose& pose, const Eigen::Matrix3d& axes,
                                const Eigen::Vector3d& pivot, double step_deg) {
  std::vector<Pose> out;
  if (!(step_deg > 0) || step_deg >= 360) return out;
  const int steps = int(std::floor(360.0 / step_deg + 1e-9));
  for (int a = 0; a < 3; ++a) {
    for (int k = 1; k < steps; ++k) {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(k * step_deg * M_PI / 180.0, axes.col(a).normalized())
              .toRotationMatrix();
      // p -> R (turn (p - pivot) + pivot) + t: the pivot keeps its place in the target.
      Pose p;
      p.R = pose.R * turn;
      p.t = pose.R * (pivot - turn * pivot) + pose.t;
      out.push_back(p);
    }
  }
  return out;
}

namespace {
double RadicalInverse(uint32_t i, uint32_t base) {
  double f = 1.0, r = 0.0;
  for (; i > 0; i /= base) {
    f /= double(base);
    r += f * double(i % base);
  }
  return r;
}

// Converged starts: the same pose twice.
bool SamePose(const Pose& p, const Pose& q) { return geometry::SamePose(p, q, {2.0, 2e-3}); }
}  // namespace

std::vector<Eigen::Matrix3d> SpreadRotations(int n) {
  std::vector<Eigen::Matrix3d> out;
  for (int i = 0; i < n; ++i) {
    if (i == 0) {
      out.push_back(Eigen::Matrix3d::Identity());
      continue;
    }
    const double u1 = RadicalInverse(uint32_t(i), 2), u2 = RadicalInverse(uint32_t(i), 3),
                 u3 = RadicalInverse(uint32_t(i), 5);
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    const Eigen::Quaterniond q(b * std::cos(2 * M_PI * u3), a * std::sin(2 * M_PI * u2),
                               a * std::cos(2 * M_PI * u2), b * std::sin(2 * M_PI * u3));
    out.push_back(q.normalized().toRotationMatrix());
  }
  return out;
}

std::vector<Pose> CoveringStarts(const std::vector<Point>& reference,
                                 const std::vector<Point>& target,
                                 const std::vector<Eigen::Matrix3d>& rotations) {
  std::vector<Pose> out;
  if (reference.empty() || target.empty()) return out;
  Eigen::Vector3d tc = Eigen::Vector3d::Zero();
  Eigen::Vector3d tlo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                  thi = -tlo;
  for (const Point& p : target) {
    tc += p.cast<double>();
    tlo = tlo.cwiseMin(p.cast<double>());
    thi = thi.cwiseMax(p.cast<double>());
  }
  tc /= double(target.size());
  const Eigen::Vector3d extent = thi - tlo;
  std::vector<Eigen::Vector3d> posed(reference.size());
  for (const Eigen::Matrix3d& R : rotations) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                    hi = -lo;
    for (size_t i = 0; i < reference.size(); ++i) {
      posed[i] = R * reference[i].cast<double>();
      mean += posed[i];
      lo = lo.cwiseMin(posed[i]);
      hi = hi.cwiseMax(posed[i]);
    }
    mean /= double(reference.size());
    Pose p;
    p.R = R;
    p.t = tc - mean;
    out.push_back(p);
    int axis = 0;
    double deficit = -1.0;
    for (int a = 0; a < 3; ++a) {
      const double d = (hi[a] - lo[a] - extent[a]) / std::max(hi[a] - lo[a], 1e-12);
      if (d > deficit) deficit = d, axis = a;
    }
    if (deficit <= 0.1) continue;
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      size_t n = 0;
      for (const Eigen::Vector3d& q : posed) {
        const bool in =
            side == 0 ? q[axis] <= lo[axis] + extent[axis] : q[axis] >= hi[axis] - extent[axis];
        if (in) sum += q, ++n;
      }
      if (n == 0) continue;
      p.t = tc - sum / double(n);
      out.push_back(p);
    }
  }
  return out;
}

std::vector<Pose> BestDistinct(const std::vector<IcpResult>& runs, int keep) {
  std::vector<size_t> order(runs.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return runs[a].fitness < runs[b].fitness; });
  std::vector<Pose> out;
  for (size_t i : order) {
    if (int(out.size()) >= keep) break;
    bool same = false;
    for (const Pose& q : out) same = same || SamePose(runs[i].pose, q);
    if (!same) out.push_back(runs[i].pose);
  }
  return out;
}

std::vector<Pose> ScreenStarts(const ClosestPointGrid& grid, const std::vector<Point>& reference,
                               const std::vector<Point>& target, const std::vector<Pose>& starts,
                               int keep, const IcpOptions& options) {
  std::vector<IcpResult> runs;
  runs.reserve(starts.size());
  for (const Pose& s : starts) runs.push_back(GridIcp(grid, reference, target, s, options));
  return BestDistinct(runs, keep);
}

IcpResult GridIcp(const ClosestPointGrid& grid, const std::vector<Point>& reference,
                  const std::vector<Point>& target, const Pose& initial,
                  const IcpOptions& options) {
  if (grid.empty()) return IcpResult{initial, std::numeric_limits<double>::infinity(), 0, 0};
  IcpOptions o = options;
  o.grid = &grid;
  return geometry::Icp({reference, target, nullptr}, initial, o);
}

std::vector<Point> CoarseTarget(const std::vector<Point>& target, size_t points) {
  if (points == 0 || target.size() <= points) return target;
  // Same fractional stride as the recognizer's subsample.
  std::vector<Point> coarse;
  const double step = double(target.size()) / double(points);
  for (size_t i = 0; i < points; ++i) coarse.push_back(target[size_t(double(i) * step)]);
  return coarse;
}

std::vector<Pose> PickPolished(const std::vector<IcpResult>& runs,
                               const MultiStartOptions& options) {
  std::vector<size_t> order(runs.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return runs[a].fitness < runs[b].fitness; });
  // Polish the best coarse results that are not the same pose twice (converged starts), and
  // with a view score the best explaining ones near the best fitness.
  std::vector<Pose> picked;
  auto pick = [&](const std::vector<size_t>& ranked, int n) {
    int added = 0;
    for (size_t i : ranked) {
      if (added >= n) break;
      bool same = false;
      for (const Pose& q : picked) same = same || SamePose(runs[i].pose, q);
      if (same) continue;
      picked.push_back(runs[i].pose);
      ++added;
    }
  };
  pick(order, std::max(1, options.polish));
  if (options.view && options.view_polish > 0) {
    std::vector<size_t> near;
    std::vector<double> score(runs.size(), 0.0);
    for (size_t i : order) {
      if (!(runs[i].fitness <= runs[order.front()].fitness * (1.0 + options.view_margin))) break;
      score[i] = options.view(runs[i].pose);
      near.push_back(i);
    }
    std::stable_sort(near.begin(), near.end(),
                     [&](size_t a, size_t b) { return score[a] < score[b]; });
    pick(near, options.view_polish);
  }
  return picked;
}

void SortByFitness(std::vector<IcpResult>& results) {
  std::stable_sort(results.begin(), results.end(),
                   [](const IcpResult& a, const IcpResult& b) { return a.fitness < b.fitness; });
}

std::vector<IcpResult> MultiStartIcpAll(const NeighbourSearch& index, const ClosestPointGrid& grid,
                                        const std::vector<Point>& reference,
                                        const std::vector<Point>& target,
                                        const std::vector<Pose>& starts,
                                        const MultiStartOptions& options) {
  if (starts.empty()) return {IcpResult{Pose(), TargetCentricFitness(index, target, Pose()), 0}};
  const std::vector<Point> coarse = CoarseTarget(target, options.coarse_points);
  std::vector<IcpResult> runs;
  runs.reserve(starts.size());
  for (const Pose& s : starts)
    runs.push_back(grid.empty() ? RefineIcp(index, reference, coarse, s, options.coarse)
                                : GridIcp(grid, reference, coarse, s, options.coarse));
  std::vector<IcpResult> out;
  for (const Pose& p : PickPolished(runs, options)) {
    // Grid pairs rank the polished poses (one reference, one grid: the same bias for all).
    IcpResult fine = grid.empty() ? RefineIcp(index, reference, target, p, options.fine)
                                  : GridIcp(grid, reference, target, p, options.fine);
    if (options.exact && !grid.empty())
      fine = RefineIcp(index, reference, target, fine.pose, options.fine);
    out.push_back(fine);
  }
  SortByFitness(out);
  return out;
}

IcpResult MultiStartIcp(const NeighbourSearch& index, const ClosestPointGrid& grid,
                        const std::vector<Point>& reference, const std::vector<Point>& target,
                        const std::vector<Pose>& starts, const MultiStartOptions& options) {
  if (starts.empty()) return IcpResult{Pose(), TargetCentricFitness(index, target, Pose()), 0};
  // Rank the polished results on the grid, then (with `exact`) finish only the best.
  MultiStartOptions grid_only = options;
  grid_only.exact = false;
  const std::vector<IcpResult> all =
      MultiStartIcpAll(index, grid, reference, target, starts, grid_only);
  IcpResult best = all.front();
  if (options.exact && !grid.empty())
    best = RefineIcp(index, reference, target, best.pose, options.fine);
  return best;
}

double UnexplainedFraction(const NeighbourSearch& target_index, const std::vector<Point>& target,
                           const std::vector<Point>& reference, const Pose& pose, double tau) {
  if (reference.empty() || target.empty()) return 0.0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Point& p : target) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  // counts[0]: no cut; counts[1 + 2a + s]: the cut beyond the extent along +axis a (s = 0) or
  // -axis a (s = 1) excuses the missing points beyond it.
  size_t counts[7] = {0, 0, 0, 0, 0, 0, 0};
  for (const Point& r : reference) {
    const Eigen::Vector3d q = pose * r.cast<double>();
    if (target_index.Nearest(q, nullptr, tau) >= 0) continue;
    ++counts[0];
    for (int a = 0; a < 3; ++a) {
      counts[1 + 2 * a] += q[a] < hi[a] - tau;
      counts[2 + 2 * a] += q[a] > lo[a] + tau;
    }
  }
  return double(*std::min_element(counts, counts + 7)) / double(reference.size());
}

}  // namespace evorec::recognize
