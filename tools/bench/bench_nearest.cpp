// The nearest table of evorec-bench: geometry::KdTree against the hash grid with ring
// search it replaced (kept here, verbatim, as the baseline) on an object-like surface, for
// queries near it, 1-10 cm off it (a wrong reference's exact fitness) and bounded (ICP).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

#include "bench.h"
#include "geometry/neighbours.h"

namespace evorec::bench {
namespace {

/// The nearest index before the kd-tree: a uniform hash grid of ~4 points per cell, rings grown
/// around the query's cell until the ring's distance passes the best one (or the bound).
class RingGrid {
 public:
  explicit RingGrid(const std::vector<Point>& points) {
    for (const Point& p : points) points_.push_back(p.cast<double>());
    if (points_.empty()) return;
    const Bounds b = ComputeBounds(points);
    const Eigen::Vector3d ext = b.Extent().cwiseMax(1e-9);
    const double area = 2.0 * (ext.x() * ext.y() + ext.y() * ext.z() + ext.z() * ext.x());
    cell_ = std::max({std::sqrt(4.0 * area / double(points_.size())), ext.maxCoeff() / 1048576.0, 1e-9});
    origin_ = b.min;
    for (int a = 0; a < 3; ++a) dims_[a] = int(std::floor(ext[a] / cell_)) + 1;
    for (size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector3d g = (points_[i] - origin_) / cell_;
      cells_[Key(int64_t(g.x()), int64_t(g.y()), int64_t(g.z()))].push_back(int(i));
    }
  }

  int Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist = 1e300) const {
    int best = -1;
    double best_d2 = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d g = (q - origin_) / cell_;
    int64_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = int64_t(std::clamp(std::floor(g[a]), -1.0, double(dims_[a])));
    const int max_ring = std::max({dims_.x(), dims_.y(), dims_.z()}) + 1;
    for (int r = 0; r <= max_ring; ++r) {
      const double ring_min = std::max(0, r - 1) * cell_;
      if (ring_min * ring_min > best_d2 || ring_min > max_dist) break;
      for (int64_t x = c[0] - r; x <= c[0] + r; ++x) {
        if (x < 0 || x >= dims_.x()) continue;
        for (int64_t y = c[1] - r; y <= c[1] + r; ++y) {
          if (y < 0 || y >= dims_.y()) continue;
          const bool x_or_y_edge = std::abs(x - c[0]) == r || std::abs(y - c[1]) == r;
          const int64_t z_step = (x_or_y_edge || r == 0) ? 1 : 2 * int64_t(r);
          for (int64_t z = c[2] - r; z <= c[2] + r; z += z_step) {
            if (z < 0 || z >= dims_.z()) continue;
            auto it = cells_.find(Key(x, y, z));
            if (it == cells_.end()) continue;
            for (int i : it->second) {
              const double d2 = (points_[i] - q).squaredNorm();
              if (d2 < best_d2) best_d2 = d2, best = i;
            }
          }
        }
      }
    }
    if (best >= 0 && best_d2 > max_dist * max_dist) best = -1;
    if (dist2) *dist2 = best_d2;
    return best;
  }

 private:
  int64_t Key(int64_t x, int64_t y, int64_t z) const {
    return (x * int64_t(dims_.y()) + y) * int64_t(dims_.z()) + z;
  }
  std::vector<Eigen::Vector3d> points_;
  double cell_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Ones();
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

volatile double g_sink;  // keeps the timed queries from being optimized away

struct Options {
  int points = 4000;
  int queries = 4000;
  std::vector<double> sizes = {0.1, 0.2};
  double budget = 0.3;  // seconds per measured case
  unsigned seed = 1;
};

/// Seconds per call of `f`, repeated for at least `budget` seconds (the best of 3 passes).
template <class F>
double TimePerCall(F&& f, double budget) {
  f();  // warm-up
  double best = 1e300;
  for (int pass = 0; pass < 3; ++pass) {
    int n = 0;
    const double t0 = Now();
    double t = t0;
    while (n == 0 || t - t0 < budget / 3) {
      f();
      ++n;
      t = Now();
    }
    best = std::min(best, (t - t0) / n);
  }
  return best;
}

struct Workload {
  std::string name;
  std::vector<Eigen::Vector3d> q = {};
  double max_dist = 1e300;
};

int Run(const Options& o) {
  std::printf(
      "## nearest: one nearest neighbour on an object-like surface of %d points, %d queries per "
      "row, one thread; old = the hash grid with ring search, new = geometry::KdTree\n\n",
      o.points, o.queries);
  std::printf("| object | workload | median nearest mm | old us/query | new us/query | new vs old | "
              "found old / new | max rel. diff |\n|---|---|---|---|---|---|---|---|\n");
  for (double size : o.sizes) {
    std::mt19937 rng(o.seed);
    const Cloud obj = RandomObject(rng, o.points, size);
    const double diameter = Diameter(obj.points);
    const RingGrid old_index(obj.points);
    const geometry::KdTree new_index(obj.points);
    // Near: surface points moved by ~0.3 % of the size. Far: points on the rays from the
    // centroid through surface points whose nearest surface point is 1-10 cm away, inside the
    // object or around it (like a wrong reference's target points under its best pose).
    std::uniform_int_distribution<int> pick(0, o.points - 1);
    std::normal_distribution<double> g(0, 1);
    std::uniform_real_distribution<double> inner(0.0, 0.9), outer(1.0, 3.0);
    const Eigen::Vector3d c = Centroid(obj.points);
    std::vector<Workload> rows = {{"near (0.3 % noise)"}, {"far inside"}, {"far around"}};
    for (int k = 0; k < 3; ++k) {
      for (int tries = 0; int(rows[k].q.size()) < o.queries && tries < 1000 * o.queries; ++tries) {
        const Eigen::Vector3d p = obj.points[pick(rng)].cast<double>();
        Eigen::Vector3d q = p + 0.003 * size * Eigen::Vector3d(g(rng), g(rng), g(rng));
        if (k > 0) q = c + (k == 1 ? inner(rng) : outer(rng)) * (p - c);
        double d2 = 0;
        old_index.Nearest(q, &d2);
        if (k == 0 || (d2 >= 0.01 * 0.01 && d2 <= 0.1 * 0.1)) rows[k].q.push_back(q);
      }
    }
    // Wrong object: another object of the same size under a random pose (1 cm shift).
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    RandomPose(rng, M_PI, 0.01, R, t);
    rows.push_back({"wrong object"});
    for (const Point& p : RandomObject(rng, o.queries, size).points)
      rows.back().q.push_back(R * p.cast<double>() + t + c);
    for (int k = 0; k < 4; ++k) {
      rows.push_back(rows[k]);
      rows.back().name += ", bounded";
      rows.back().max_dist = 0.025 * diameter;
    }

    char label[64];
    std::snprintf(label, sizeof label, "%.0f cm (d %.1f cm)", size * 100, diameter * 100);
    const double old_build = TimePerCall([&] { RingGrid idx(obj.points); }, o.budget);
    const double new_build = TimePerCall([&] { geometry::KdTree idx(obj.points); }, o.budget);
    std::printf("| %s | build the index (ms) | | %.3f | %.3f | %.2fx | | |\n", label, old_build * 1e3,
                new_build * 1e3, old_build / new_build);
    for (const Workload& w : rows) {
      if (w.q.empty()) continue;  // an object too small for 1 cm inside
      double sink = 0;
      const double t_old = TimePerCall([&] {
        for (const auto& q : w.q) sink += old_index.Nearest(q, nullptr, w.max_dist);
      }, o.budget);
      const double t_new = TimePerCall([&] {
        for (const auto& q : w.q) sink += new_index.Nearest(q, nullptr, w.max_dist);
      }, o.budget);
      // Same answers: found or not, and the same nearest distance (ties may pick another point).
      int found_old = 0, found_new = 0;
      double max_rel = 0;
      std::vector<double> dist;
      for (const auto& q : w.q) {
        double a = 0, b = 0;
        old_index.Nearest(q, &a);
        dist.push_back(std::sqrt(a));
        const bool fa = old_index.Nearest(q, &a, w.max_dist) >= 0;
        const bool fb = new_index.Nearest(q, &b, w.max_dist) >= 0;
        found_old += fa;
        found_new += fb;
        if (fa && fb) max_rel = std::max(max_rel, std::abs(a - b) / std::max(b, 1e-300));
        else if (fa != fb) max_rel = std::numeric_limits<double>::infinity();
      }
      g_sink = sink;
      const double n = double(w.q.size());
      std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
      std::printf("| %s | %s%s | %.1f | %.3f | %.3f | %.1fx | %d / %d | %.1e |\n", label,
                  w.name.c_str(), w.max_dist < 1e300 ? " (2.5 % of d)" : "", dist[dist.size() / 2] * 1e3,
                  t_old / n * 1e6, t_new / n * 1e6, t_old / t_new, found_old, found_new, max_rel);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace

Table MakeNearestTable() {
  auto options = std::make_shared<Options>();
  return {"nearest", [options](CLI::App& sub, bool& quick) -> TableRunner {
            Options& o = *options;
            sub.add_option("--points", o.points, "points on the surface")->capture_default_str();
            sub.add_option("--queries", o.queries, "queries per row")->capture_default_str();
            sub.add_option("--sizes", o.sizes, "object sizes in metres")->delimiter(',');
            sub.add_option("--budget", o.budget, "seconds per measured case")->capture_default_str();
            sub.add_option("--seed", o.seed, "random seed of the surface and the queries");
            return [options, &quick]() {
              Options o = *options;
              if (quick) o.budget = std::min(o.budget, 0.03);
              return Run(o);
            };
          }};
}

}  // namespace evorec::bench
