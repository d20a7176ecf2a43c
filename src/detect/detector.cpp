// The detector's pipeline: preprocess -> seed swarms at clusters -> one lockstep optimization of
// every swarm of every model per round -> ICP -> verification -> greedy cross-model selection
// -> mask what was explained -> next round.
#include "detect/detector.h"

#include <Eigen/Eigenvalues>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/parallel.h"
#include "detect/grid_index.h"
#include "detect/icp.h"
#include "detect/preprocess.h"
#include "detect/range_image.h"
#include "detect/verify.h"
#include "optim/encoding.h"

namespace evorec::detect {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
// CPU time of the whole process (every thread), milliseconds.
double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

// A model prepared for the search: clouds centred on the model's centroid (double precision).
struct Slot {
  int model = 0;
  int reference = 0;
  Cloud search, verify, full;
  Eigen::Vector3d centroid;
  double radius = 0, diameter = 0;
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< principal axes (columns), model frame
};

// A hypothesis in the working frame: centred model -> centred scene.
struct Hypothesis {
  int slot = 0;
  int round = 0;
  Pose pose;
  Evidence evidence;
  bool passes = false;
  std::string why;  ///< rejection reason (Detection::rejected)
};

void Require(bool ok, const std::string& option, double value, const std::string& expected) {
  if (!ok)
    Fail(ExitCode::kUsage, option + " " + std::to_string(value) + " is invalid: expected " + expected);
}

Eigen::Vector3d MedianPoint(const std::vector<Point>& pts) {
  Eigen::Vector3d m;
  std::vector<float> v(pts.size());
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < pts.size(); ++i) v[i] = pts[i][a];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    m[a] = v[v.size() / 2];
  }
  return m;
}

std::vector<optim::Box> SeedBoxes(const std::vector<Point>& pts, const std::vector<int>& cluster,
                                  const Slot& slot, size_t min_points, int max_seeds,
                                  double min_fraction) {
  Bounds b;
  b.min = b.max = pts[cluster[0]].cast<double>();
  for (int i : cluster) {
    b.min = b.min.cwiseMin(pts[i].cast<double>());
    b.max = b.max.cwiseMax(pts[i].cast<double>());
  }
  // A cluster much smaller than the model cannot be most of a visible instance of it.
  if (b.Extent().norm() < min_fraction * slot.diameter) return {};
  const double pad = 0.5 * slot.radius;
  auto make = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    optim::Box box = optim::RigidBox(1.0);
    for (int a = 0; a < 3; ++a) box.lower[3 + a] = lo[a] - pad, box.upper[3 + a] = hi[a] + pad;
    return box;
  };
  std::vector<optim::Box> boxes;
  if (b.Extent().maxCoeff() <= 1.5 * slot.diameter) {
    // The centroid of an instance lies within the model radius of each of its points: the
    // box shrinks to where that holds for the cluster's extremes (with a margin for noise).
    const double reach = 1.1 * slot.radius;
    Eigen::Vector3d lo = b.min, hi = b.max;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(b.min[a] - pad, b.max[a] - reach) + pad;
      hi[a] = std::min(b.max[a] + pad, b.min[a] + reach) - pad;
      if (lo[a] > hi[a]) lo[a] = hi[a] = 0.5 * (b.min[a] + b.max[a]);
    }
    boxes.push_back(make(lo, hi));
    return boxes;
  }
  // A cluster larger than the model (several objects, or a big one): one seed per occupied
  // cell of a grid of the model's radius, the best-filled cells first.
  const double cell = slot.radius;
  std::map<std::array<int64_t, 3>, std::pair<Bounds, size_t>> cells;
  for (int i : cluster) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    std::array<int64_t, 3> k;
    for (int a = 0; a < 3; ++a) k[a] = int64_t(std::floor((p[a] - b.min[a]) / cell));
    auto [it, fresh] = cells.try_emplace(k, Bounds{p, p}, 0);
    it->second.first.min = it->second.first.min.cwiseMin(p);
    it->second.first.max = it->second.first.max.cwiseMax(p);
    ++it->second.second;
  }
  std::vector<std::pair<size_t, Bounds>> ranked;
  for (const auto& [k, v] : cells)
    if (v.second >= min_points) ranked.emplace_back(v.second, v.first);
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  if (int(ranked.size()) > max_seeds) ranked.resize(size_t(max_seeds));
  for (const auto& [count, cb] : ranked) boxes.push_back(make(cb.min, cb.max));
  return boxes;
}

double Quality(const Hypothesis& h) { return double(h.evidence.explained.size()) * h.evidence.score; }
bool BetterExplains(const Hypothesis& a, const Hypothesis& b) { return Quality(a) > Quality(b); }

bool Conflicts(const Hypothesis& h, const std::vector<Hypothesis>& accepted, double max_overlap) {
  for (const Hypothesis& a : accepted) {
    const size_t shared = Overlap(h.evidence.explained, a.evidence.explained);
    const size_t smaller = std::min(h.evidence.explained.size(), a.evidence.explained.size());
    if (smaller == 0 || double(shared) > max_overlap * double(smaller)) return true;
  }
  return false;
}

bool SamePose(const Pose& a, const Pose& b, double radius) {
  if (!((a.t - b.t).norm() < 0.1 * radius)) return false;  // the cheap test first
  const double angle = Eigen::AngleAxisd(a.R.transpose() * b.R).angle();
  return angle < 10.0 * M_PI / 180.0;
}

}  // namespace

optim::Params DetectOptions::DefaultSearch() {
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.population = 24;
  p.generations = 50;
  p.stagnation_generations = 12;
  return p;
}

void ValidateOptions(const DetectOptions& o) {
  Require(std::isfinite(o.max_range) && o.max_range >= 0, "--max-range", o.max_range, "metres > 0");
  Require(std::isfinite(o.voxel) && o.voxel >= 0, "--voxel", o.voxel, "metres > 0");
  Require(std::isfinite(o.tau) && o.tau >= 0, "--tau", o.tau, "metres > 0");
  Require(std::isfinite(o.plane_threshold) && o.plane_threshold >= 0, "--plane-threshold",
          o.plane_threshold, "metres > 0");
  Require(o.min_score >= 0 && o.min_score <= 1, "--min-score", o.min_score, "a value in [0, 1]");
  Require(o.min_inlier_fraction >= 0 && o.min_inlier_fraction <= 1, "--min-inlier-fraction",
          o.min_inlier_fraction, "a value in [0, 1]");
  Require(std::isfinite(o.max_clutter_fraction) && o.max_clutter_fraction >= 0, "--max-clutter", o.max_clutter_fraction, ">= 0");
  Require(o.max_overlap > 0 && o.max_overlap <= 1, "--max-overlap", o.max_overlap, "a value in (0, 1]");
  Require(o.swarms_per_seed >= 1 && o.swarms_per_seed <= 256, "--swarms", o.swarms_per_seed, "1 .. 256");
  Require(o.max_instances >= 0, "--max-instances", o.max_instances, "an integer >= 0");
  Require(o.max_rounds >= 1 && o.max_rounds <= 100, "--rounds", o.max_rounds, "1 .. 100");
  Require(std::isfinite(o.time_budget_ms) && o.time_budget_ms >= 0, "--time-budget-ms",
          o.time_budget_ms, "milliseconds >= 0");
  Require(o.search.population >= 4 && o.search.population <= 100000, "--particles",
          o.search.population, "4 .. 100000");
  Require(o.search.generations >= 0 && o.search.generations <= 1000000, "--generations",
          o.search.generations, "0 .. 1000000");
  Require(o.min_cluster_fraction >= 0 && o.min_cluster_fraction <= 10, "--min-cluster-fraction",
          o.min_cluster_fraction, "0 .. 10");
  Require(std::isfinite(o.search_tau_factor) && o.search_tau_factor >= 1 && o.search_tau_factor <= 10,
          "--search-tau-factor", o.search_tau_factor, "1 .. 10");
  Require(o.spin_steps >= 0 && o.spin_steps <= 360, "--spin-steps", o.spin_steps, "0 .. 360");
  Require(o.slide_steps >= 0 && o.slide_steps <= 100, "--slide-steps", o.slide_steps, "0 .. 100");
  Require(o.spin_candidates >= 0 && o.spin_candidates <= 64, "--spin-candidates", o.spin_candidates, "0 .. 64");
  Require(std::isfinite(o.spin_margin) && o.spin_margin >= 0, "--spin-margin", o.spin_margin, ">= 0");
  Require(o.threads >= 0 && o.threads <= 4096, "--threads", o.threads, "0 (all cores) .. 4096");
  Require(o.search_points >= 10, "--search-points", double(o.search_points), ">= 10");
  Require(o.verify_points >= 10, "--verify-points", double(o.verify_points), ">= 10");
  if (o.crop) {
    const Bounds& c = *o.crop;
    if (!c.min.allFinite() || !c.max.allFinite() || (c.min.array() > c.max.array()).any())
      Fail(ExitCode::kUsage, "--crop: expected finite \"xmin ymin zmin xmax ymax zmax\" with min <= max");
  }
  if (o.viewpoint && !o.viewpoint->allFinite())
    Fail(ExitCode::kUsage, "--viewpoint: expected three finite numbers");
}

DetectResult Detect(const io::ModelDatabase& db, const Cloud& input, const DetectOptions& o,
                    fitness::Backend& backend, const DetectProgress& progress) {
  const auto t0 = Clock::now();
  ValidateOptions(o);
  if (db.models.empty())
    Fail(ExitCode::kDataErr, "models '" + db.folder + "': the database holds no model; expected "
                             "model files (PLY, PCD, OBJ, STL, XYZ) or a models.json");
  DetectResult res;
  auto warn = [&](const std::string& w) { res.warnings.push_back(w); };
  Cloud s = input;
  res.dropped = DropNonFinite(s);
  if (res.dropped.nan + res.dropped.inf)
    warn("dropped " + std::to_string(res.dropped.nan) + " NaN and " + std::to_string(res.dropped.inf) +
         " infinite scene points");
  res.sensor_known = o.viewpoint.has_value() || s.sensor_origin.has_value();
  const Eigen::Vector3d vp = o.viewpoint ? *o.viewpoint : s.sensor_origin.value_or(Eigen::Vector3d::Zero());

  // Range first, so that a far outlier cannot inflate the voxel grid or the working frame.
  if (!s.empty()) {
    const bool user = o.max_range > 0;
    const double range = user ? o.max_range : 1000.0;
    const size_t n = DropBeyondRange(s, user ? vp : Eigen::Vector3d(s.origin + MedianPoint(s.points)), range);
    res.dropped_range = n;
    if (n)
      warn("dropped " + std::to_string(n) + " points farther than " + std::to_string(range) + " m " +
           (user ? "from the viewpoint (--max-range)" : "from the scene's median point (set --max-range)"));
  }
  if (o.crop) CropBox(s, *o.crop);
  if (o.voxel > 0 && !s.empty()) {
    std::string w;
    s = VoxelDownsample(s, o.voxel, &w);
    if (!w.empty()) warn(w);
  }
  if (o.sor && !s.empty()) StatisticalOutlierRemoval(s);
  res.scene = s;
  if (s.size() < 3) {
    warn("the scene has no usable points (" + std::to_string(s.size()) + " after preprocessing): nothing to detect");
    res.timing.total = res.timing.prepare = MsSince(t0);
    return res;
  }

  // Working frame: the scene centred in double precision (scenes at 1e6 m stay exact in float).
  const Eigen::Vector3d offset = Centroid(s);  // caller's frame (the scene's origin folded in)
  const Cloud local = Translated(s, offset);
  const Eigen::Vector3d vp_local = vp - offset;
  const double spacing = MedianSpacing(local.points);
  std::vector<double> diameters;
  for (const io::Model& m : db.models)
    diameters.push_back(m.diameter > 0 ? m.diameter : Diameter(m.cloud.points));
  std::vector<double> sorted_d = diameters;
  std::nth_element(sorted_d.begin(), sorted_d.begin() + sorted_d.size() / 2, sorted_d.end());
  const double median_d = sorted_d[sorted_d.size() / 2];
  const double tau = o.tau > 0 ? o.tau : std::max(0.05 * median_d, 2.5 * spacing);
  res.tau = tau;
  const double scene_diag = ComputeBounds(local.points).Extent().norm();
  if (median_d > 2.0 * scene_diag || median_d * 1000.0 < scene_diag)
    warn("the models' median diameter is " + std::to_string(median_d) + " m but the scene spans " +
         std::to_string(scene_diag) + " m: are they in the same units?");

  std::optional<RangeImage> range;
  if (res.sensor_known && o.free_space) range.emplace(local.points, vp_local);

  // Objects = the scene without its support plane; `full_index` maps back to res.scene.
  std::vector<int> full_index;
  Cloud objects;
  {
    std::vector<bool> keep(local.size(), true);
    if (o.remove_plane) {
      PlaneOptions po;
      po.threshold = o.plane_threshold > 0 ? o.plane_threshold : std::max(0.5 * tau, 1.5 * spacing);
      po.seed = o.seed;
      const std::optional<Plane> plane = FindDominantPlane(local, po);
      if (!plane) warn("--remove-plane: no dominant plane found; the scene is used as is");
      else
        for (size_t i = 0; i < local.size(); ++i)
          keep[i] = std::abs(plane->Distance(local.points[i].cast<double>())) > po.threshold;
    }
    for (size_t i = 0; i < local.size(); ++i)
      if (keep[i]) full_index.push_back(int(i)), objects.points.push_back(local.points[i]);
  }

  // Models, centred on their centroids, uploaded once.
  std::vector<Slot> slots;
  for (size_t m = 0; m < db.models.size(); ++m) {
    Cloud mc = db.models[m].cloud;
    if (!mc.has_normals()) EstimateNormals(mc, 12, mc.sensor_origin);
    Slot slot;
    slot.model = int(m);
    slot.centroid = db.models[m].centroid;
    const Cloud centred = Translated(mc, slot.centroid);
    slot.search = DownsampleTo(centred, o.search_points);
    slot.verify = DownsampleTo(centred, o.verify_points);
    if (o.generator) slot.full = centred;
    for (const Point& p : centred.points) slot.radius = std::max(slot.radius, double(p.norm()));
    slot.diameter = diameters[m];
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Point& p : slot.verify.points) cov += p.cast<double>() * p.cast<double>().transpose();
    slot.axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors();
    slot.reference = backend.AddReference(slot.search);
    slots.push_back(std::move(slot));
  }
  res.timing.prepare = MsSince(t0);

  const GridIndex grid(objects.points, tau);
  const GridIndex& fine_grid = grid;
  VerifyContext ctx;
  ctx.scene = &objects.points;
  ctx.grid = &grid;
  ctx.range = range ? &*range : nullptr;
  ctx.viewpoint = vp_local;
  ctx.tau = tau;
  ctx.clutter_radius = o.clutter_radius_tau * tau;
  ctx.clutter_weight = o.clutter_weight;
  // Generous: a sparse surface split into fragments loses its seeds, while merged objects
  // only get grid seeds.
  const double cluster_tolerance = std::max(3.0 * spacing, tau);
  std::vector<int> labels(objects.size(), -1);
  {
    const auto components = EuclideanClusters(objects.points, cluster_tolerance, 1);
    for (size_t c = 0; c < components.size(); ++c)
      for (int i : components[c]) labels[size_t(i)] = int(c);
  }
  ctx.labels = &labels;
  VerifyContext quick_ctx = ctx;
  quick_ctx.clutter_radius = 0;
  // The search uses a wider truncation than verification: wider basins let the swarms find
  // a rotation from afar; ICP and verification then work at tau.
  const double search_tau = o.search_tau_factor * tau;
  fitness::ReferenceCentricOptions rco;
  rco.tau = float(search_tau);
  rco.visibility = true;
  for (int a = 0; a < 3; ++a) rco.viewpoint[a] = float(vp_local[a]);

  const int threads = o.threads;
  std::vector<fitness::PoseQuery> queries;
  std::vector<float> fit;
  std::vector<uint32_t> inl;
  std::vector<bool> taken(objects.size(), false);
  std::vector<Hypothesis> accepted, rejected, pool;
  const size_t max_instances = o.max_instances > 0 ? size_t(o.max_instances) : SIZE_MAX;
  for (int round = 0; round < o.max_rounds && accepted.size() < max_instances; ++round) {
    if (Interrupted()) {
      res.status = optim::Status::kInterrupted;
      break;
    }
    const double left_ms = o.time_budget_ms > 0 ? o.time_budget_ms - MsSince(t0) : 0.0;
    if (o.time_budget_ms > 0 && left_ms <= 0) {
      res.status = optim::Status::kTimeout;
      break;
    }
    Cloud rest;
    for (size_t i = 0; i < objects.size(); ++i)
      if (!taken[i]) rest.points.push_back(objects.points[i]);
    if (rest.size() < o.min_inliers) break;
    const auto t_search = Clock::now();
    backend.SetTarget(rest);

    // Seeds: per model, the clusters of what is left.
    const auto clusters = EuclideanClusters(rest.points, cluster_tolerance, o.min_inliers);
    // Proposals (slot, pose), best first: the swarms' best poses, or the external generator's.
    std::vector<std::pair<int, Pose>> proposals;
    if (o.generator) {
      GeneratorInput gi;
      gi.rest = &rest.points;
      gi.viewpoint = vp_local;
      for (const Slot& slot : slots) {
        gi.models.push_back(&slot.verify);
        gi.full.push_back(&slot.full);
        gi.diameters.push_back(slot.diameter);
        gi.centroids.push_back(slot.centroid);
      }
      gi.offset = offset;
      gi.tau = tau;
      gi.spacing = spacing;
      gi.round = round;
      for (const PoseHypothesis& h : o.generator(gi))
        if (h.model >= 0 && h.model < int(slots.size())) proposals.emplace_back(h.model, h.pose);
      res.rounds = round + 1;
      res.timing.search += MsSince(t_search);
      if (Interrupted()) {
        res.status = optim::Status::kInterrupted;
        break;
      }
      if (proposals.empty()) break;
    } else {
    std::vector<optim::Box> boxes;
    std::vector<int> box_slot;
    for (size_t k = 0; k < slots.size(); ++k)
      for (const auto& cluster : clusters)
        for (const optim::Box& b : SeedBoxes(rest.points, cluster, slots[k], o.min_inliers,
                                                      o.max_seeds_per_cluster, o.min_cluster_fraction))
          for (int r = 0; r < o.swarms_per_seed; ++r) boxes.push_back(b), box_slot.push_back(int(k));
    if (boxes.empty()) break;
    res.swarms += int(boxes.size());

    optim::Params params = o.search;
    params.seed = o.seed + 0x9E3779B97F4A7C15ULL * uint64_t(round);
    params.time_budget_ms = o.time_budget_ms > 0 ? left_ms : 0.0;
    const optim::SwarmBatchFitness batch = [&](const std::vector<optim::Vec>& x,
                                               const std::vector<int>& swarm, std::vector<double>& f) {
      queries.resize(x.size());
      for (size_t k = 0; k < x.size(); ++k)
        queries[k] = fitness::QueryFor(slots[box_slot[swarm[k]]].reference, optim::DecodeRigid(x[k]));
      backend.EvaluateReferenceCentric(queries, rco, fit, inl);
      f.resize(x.size());
      // Mean truncated distance of the visible points, minus the share of the model that lies
      // on the scene: a pose showing only a sliver of the model must not win by fitting it.
      for (size_t k = 0; k < x.size(); ++k) {
        const double n = double(slots[box_slot[swarm[k]]].search.size());
        f[k] = double(fit[k]) / (search_tau * search_tau) - double(inl[k]) / n;
      }
    };
    const optim::RunResult run = optim::Optimize(params, boxes, batch, [&](int g, double best) {
      if (progress) progress(round, g, best);
    });
    res.evaluations += run.evaluations;
    res.generations += run.generations;
    res.rounds = round + 1;
    res.timing.search += MsSince(t_search);
    if (run.status == optim::Status::kInterrupted || Interrupted()) {
      res.status = optim::Status::kInterrupted;
      break;
    }
    if (run.status == optim::Status::kTimeout) res.status = optim::Status::kTimeout;
    std::vector<size_t> order(boxes.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return run.swarms[a].best_f < run.swarms[b].best_f; });
    for (size_t s_i : order) {
      Pose pose = optim::DecodeRigid(run.swarms[s_i].best_x);
      pose.t = Eigen::Vector3d(run.swarms[s_i].best_x[3], run.swarms[s_i].best_x[4], run.swarms[s_i].best_x[5]);
      proposals.emplace_back(box_slot[s_i], pose);
    }
    // Principal-axis proposals: a cluster about the size of a model, with the model's axes
    // laid along the cluster's (every sign, the two longest either way). An upright mallet
    // whose swarms settle on its head with the handle astray is caught this way.
    if (o.axis_proposals)
      for (const auto& cluster : clusters) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int i : cluster) c += rest.points[size_t(i)].cast<double>();
        c /= double(cluster.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        Bounds b{c, c};
        for (int i : cluster) {
          const Eigen::Vector3d d = rest.points[size_t(i)].cast<double>() - c;
          cov += d * d.transpose();
          b.min = b.min.cwiseMin(c + d), b.max = b.max.cwiseMax(c + d);
        }
        const Eigen::Matrix3d A = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors();
        for (size_t k = 0; k < slots.size(); ++k) {
          const Slot& slot = slots[k];
          const double extent = b.Extent().norm();
          if (extent < o.min_cluster_fraction * slot.diameter || b.Extent().maxCoeff() > 1.5 * slot.diameter) continue;
          for (int swap = 0; swap < 2; ++swap) {
            Eigen::Matrix3d As = A;
            if (swap) As.col(1).swap(As.col(2));
            for (int sign = 0; sign < 4; ++sign) {
              Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
              D(1, 1) = (sign & 1) ? -1 : 1;
              D(2, 2) = (sign & 2) ? -1 : 1;
              Pose p;
              p.R = As * D * slot.axes.transpose();
              if (p.R.determinant() < 0) p.R = As * D * Eigen::Vector3d(-1, 1, 1).asDiagonal() * slot.axes.transpose();
              // The visible half lies towards the sensor: the centroid sits a bit behind.
              const Eigen::Vector3d away = (c - vp_local).normalized();
              p.t = c + 0.3 * slot.radius * away;
              proposals.emplace_back(int(k), p);
            }
          }
        }
      }
    }

    // Refine and verify each proposal, skipping repeats of a pose already refined. Each
    // proposal is refined on its own (on `threads` threads), and the results are merged in the
    // proposals' order, so they do not depend on the thread count.
    const auto t_refine = Clock::now();
    const double cpu_refine = CpuMs();
    // Cells of tau: a nearest query scans about (2 r + cell)^3 around q, so cells as small as
    // the final correspondence radius cost far fewer distances than cells of max_dist_start.
    const GridIndex rest_grid(rest.points, tau);
    IcpOptions icp;
    icp.max_dist_start = std::max(2.0 * tau, search_tau);
    icp.max_dist_end = 0.7 * tau;
    icp.viewpoint = vp_local;
    icp.iterations = 12;  // a coarse pull-in for screening; accepted poses get a fine ICP later
    struct Item {
      int slot = 0;
      Pose proposed;
      Hypothesis h;
      bool skipped = false, screened = false, spin = false;
      std::vector<Pose> turns;  ///< the turned and shifted poses, then the pose itself
      size_t first_query = 0;   ///< of `turns` in the batched call
    };
    std::vector<Item> items;
    {
      std::vector<std::pair<int, Pose>> seen;
      for (const auto& [k, proposed] : proposals) {
        bool repeat = false;
        for (const auto& [sk, sp] : seen)
          if (sk == k && SamePose(sp, proposed, slots[size_t(k)].radius)) {
            repeat = true;
            break;
          }
        if (repeat) continue;
        seen.emplace_back(k, proposed);
        Item it;
        it.slot = k;
        it.proposed = proposed;
        items.push_back(std::move(it));
      }
    }
    // Stage 1: coarse ICP, the sparse screen, verification, and the turns to try.
    ParallelFor(items.size(), threads, [&](size_t i) {
      Item& it = items[i];
      // Best swarms first, so a budget cut still refines the most promising (about one per
      // cluster) hypotheses.
      if ((o.time_budget_ms > 0 && i >= clusters.size() && MsSince(t0) > o.time_budget_ms) || Interrupted()) {
        it.skipped = true;
        return;
      }
      const Slot& slot = slots[size_t(it.slot)];
      Pose pose = it.proposed;
      if (o.icp) pose = RefineIcp(slot.search, pose, rest.points, rest_grid, icp).pose;
      Hypothesis& h = it.h;
      h.round = round;
      h.slot = it.slot;
      h.pose = pose;
      // Most swarms end on clutter: a cheap check with the sparse model screens them out.
      h.evidence = Verify(slot.search, pose, quick_ctx);
      if (h.evidence.inlier_fraction < 0.4) {
        h.why = "screen";
        it.screened = true;
        return;
      }
      h.evidence = Verify(slot.verify, pose, ctx, &slot.search);
      if (o.spin_steps <= 0 || h.evidence.inlier_fraction < 0.5) return;
      // Right place, wrong turn (a handle or spout on the far side): the pose turned about
      // each principal axis, all in one batched call below; ICP and verify the best turns.
      it.spin = true;
      for (int a = 0; a < 3; ++a)
        for (int step = 1; step <= o.spin_steps; ++step) {
          const double angle = 2.0 * M_PI * step / (o.spin_steps + 1);
          Pose t = pose;
          t.R = pose.R * Eigen::AngleAxisd(angle, slot.axes.col(a)).toRotationMatrix();
          it.turns.push_back(t);
        }
      // Right turn, wrong place along an axis (a mallet's head slides along its own axis
      // and the thin handle barely moves the fitness): shifts along each principal axis.
      for (int a = 0; a < 3; ++a)
        for (int step = -o.slide_steps; step <= o.slide_steps; ++step) {
          if (step == 0) continue;
          Pose t = pose;
          t.t = pose.t + pose.R * slot.axes.col(a) * (0.75 * slot.radius * step / o.slide_steps);
          it.turns.push_back(t);
        }
      it.turns.push_back(pose);
    });
    // A budget cut or an interrupt keeps the refined prefix, as a sequential loop would.
    for (size_t i = 0; i < items.size(); ++i)
      if (items[i].skipped) {
        if (o.time_budget_ms > 0 && !Interrupted()) res.status = optim::Status::kTimeout;
        items.resize(i);
        break;
      }
    // Stage 2: every hypothesis' turns and shifts in one call (the backend is not shared
    // between threads; one large batch also suits a GPU better than one small call each).
    queries.clear();
    for (Item& it : items) {
      if (!it.spin) continue;
      it.first_query = queries.size();
      const int reference = slots[size_t(it.slot)].reference;
      for (const Pose& t : it.turns) queries.push_back(fitness::QueryFor(reference, t));
    }
    if (!queries.empty()) backend.EvaluateReferenceCentric(queries, rco, fit, inl);
    // Stage 3: the best turns refined and judged by the verification score, then the thresholds.
    ParallelFor(items.size(), threads, [&](size_t i) {
      Item& it = items[i];
      if (it.screened) return;
      const Slot& slot = slots[size_t(it.slot)];
      Hypothesis& h = it.h;
      if (it.spin) {
        const size_t n = it.turns.size();
        auto objective = [&](size_t q) {
          const size_t j = it.first_query + q;
          return double(fit[j]) / (search_tau * search_tau) - double(inl[j]) / double(slot.search.size());
        };
        // The search objective only ranks the turns: a handle seen edge-on moves it little,
        // so the best few turns are refined and judged by the verification score.
        std::vector<size_t> rank;
        for (size_t q = 0; q + 1 < n; ++q)
          if (objective(q) < objective(n - 1) + o.spin_margin) rank.push_back(q);
        std::stable_sort(rank.begin(), rank.end(), [&](size_t a, size_t b) { return objective(a) < objective(b); });
        if (rank.size() > size_t(o.spin_candidates)) rank.resize(size_t(o.spin_candidates));
        const Pose start = h.pose;
        for (size_t q : rank) {
          const Pose turned = o.icp ? RefineIcp(slot.search, it.turns[q], rest.points, rest_grid, icp).pose : it.turns[q];
          if (SamePose(turned, start, slot.radius)) continue;
          Evidence e = Verify(slot.verify, turned, ctx, &slot.search);
          if (e.score > h.evidence.score) h.pose = turned, h.evidence = std::move(e);
        }
        it.turns.clear();
        it.turns.shrink_to_fit();
      }
      if (o.icp && o.polish && h.evidence.inlier_fraction >= 0.75 && h.evidence.score >= 0.25 &&
          h.evidence.score < o.min_score) {
        // A near miss (a thin handle, a cylinder that slides along its axis) pulled in with
        // the denser model before the thresholds judge it.
        IcpOptions fine = icp;
        fine.max_dist_start = 2.0 * tau;
        fine.max_dist_end = 0.4 * tau;
        fine.iterations = 30;
        const Pose refined = RefineIcp(slot.verify, h.pose, rest.points, rest_grid, fine).pose;
        Evidence e = Verify(slot.verify, refined, ctx, &slot.search);
        if (e.score > h.evidence.score) h.pose = refined, h.evidence = std::move(e);
      }
      const Evidence& e = h.evidence;
      const size_t expected = e.visible - e.occluded;
      h.passes = e.score >= o.min_score && e.inlier_fraction >= o.min_inlier_fraction &&
                 e.clutter_fraction <= o.max_clutter_fraction &&
                 e.inliers >= o.min_inliers &&
                 double(expected) >= o.min_expected_fraction * double(e.visible);
      if (!h.passes) h.why = "thresholds";
    });
    std::vector<Hypothesis> round_h;
    for (Item& it : items) {
      if (it.screened) rejected.push_back(std::move(it.h));
      else round_h.push_back(std::move(it.h));
    }
    items.clear();
    // Cross-model selection: the hypothesis explaining the most scene points well goes first;
    // one that shares most of its points with an accepted one is explained away.
    std::stable_sort(round_h.begin(), round_h.end(), BetterExplains);
    size_t fresh = 0;
    for (Hypothesis& h : round_h) {
      if (!h.passes || accepted.size() >= max_instances || Conflicts(h, accepted, o.max_overlap)) {
        if (h.why.empty()) h.why = accepted.size() >= max_instances ? "limit" : "conflict";
        rejected.push_back(std::move(h));
        continue;
      }
      if (o.icp) {
        // Final fit with the denser model and a tighter correspondence radius.
        IcpOptions fine = icp;
        fine.max_dist_start = tau;
        fine.max_dist_end = 0.4 * tau;
        fine.iterations = 30;
        const Slot& slot = slots[size_t(h.slot)];
        const Pose refined = RefineIcp(slot.verify, h.pose, objects.points, fine_grid, fine).pose;
        Evidence e = Verify(slot.verify, refined, ctx, &slot.search);
        if (e.score >= h.evidence.score) h.pose = refined, h.evidence = std::move(e);
      }
      // Explain away: every scene point near the posed model is taken.
      std::vector<int> near;
      for (const Point& p : slots[size_t(h.slot)].verify.points) {
        grid.Radius(h.pose * p.cast<double>(), 1.5 * tau, near);
        for (int j : near) taken[size_t(j)] = true;
      }
      accepted.push_back(h);
      pool.push_back(std::move(h));
      ++fresh;
    }
    // A later round may find what an earlier one explained with the wrong model (a small box
    // on a corner of a big object): rejected hypotheses that pass compete in the final pass.
    for (const Hypothesis& h : rejected)
      if (h.passes && h.round == round) pool.push_back(h);
    res.timing.refine += MsSince(t_refine);
    res.timing.refine_cpu += CpuMs() - cpu_refine;
    if (fresh == 0 || res.status == optim::Status::kTimeout) break;
  }

  // The final selection over every round's passing hypotheses.
  std::stable_sort(pool.begin(), pool.end(), BetterExplains);
  accepted.clear();
  std::vector<Hypothesis> lost;  // passed a round but lost the final selection
  for (const Hypothesis& h : pool) {
    if (accepted.size() < max_instances && !Conflicts(h, accepted, o.max_overlap)) accepted.push_back(h);
    else if (h.why.empty())  // accepted in its round (the others are in `rejected` already)
      lost.push_back(h), lost.back().why = accepted.size() >= max_instances ? "limit" : "final-conflict";
  }
  auto to_detection = [&](const Hypothesis& h) {
    const Slot& slot = slots[size_t(h.slot)];
    Detection d;
    d.model_index = slot.model;
    d.model = db.models[size_t(slot.model)].name;
    // p_scene = R (p - c) + t' + offset = R p + (t' - R c + offset).
    d.pose.R = h.pose.R;
    d.pose.t = h.pose.t - h.pose.R * slot.centroid + offset;
    d.score = h.evidence.score;
    d.fitness = h.evidence.fitness;
    d.inlier_fraction = h.evidence.inlier_fraction;
    d.rmse = h.evidence.rmse;
    d.inliers = h.evidence.inliers;
    d.free_space = h.evidence.free_space;
    d.clutter_fraction = h.evidence.clutter_fraction;
    for (int j : h.evidence.explained) d.scene_points.push_back(full_index[size_t(j)]);
    d.round = h.round;
    d.rejected = h.why;
    return d;
  };
  if (res.status != optim::Status::kInterrupted) {
    for (const Hypothesis& h : accepted) res.detections.push_back(to_detection(h));
    std::stable_sort(rejected.begin(), rejected.end(), [](const Hypothesis& a, const Hypothesis& b) {
      return a.evidence.score > b.evidence.score;
    });
    for (size_t i = 0; i < rejected.size() && i < 10; ++i) res.candidates.push_back(to_detection(rejected[i]));
    if (o.keep_rejected) {
      for (const Hypothesis& h : rejected) res.rejected.push_back(to_detection(h));
      for (const Hypothesis& h : lost) res.rejected.push_back(to_detection(h));
    }
    std::stable_sort(res.detections.begin(), res.detections.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
  }
  res.timing.total = MsSince(t0);
  return res;
}

}  // namespace evorec::detect
