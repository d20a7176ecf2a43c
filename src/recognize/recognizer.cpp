#include "recognize/recognizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/deadline.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/metrics.h"
#include "core/parallel.h"
#include "geometry/pose_compare.h"
#include "geometry/principal_axes.h"
#include "optim/encoding.h"
#include "recognize/multistart.h"
#include "search/pose_search.h"

namespace evorec::recognize {
namespace {

// Sampling spacing and a few mm of sensor noise stay well inside 2.5 % of an object's size.
constexpr double kInlierDiameterFraction = 0.025;

// Drops points farther than `range` from the per-axis median, which one wild point cannot move
// (the mean, used for centring, can: a point at 1e30 would drag it there).
size_t DropFarPoints(Cloud& cloud, double range) {
  if (cloud.empty()) return 0;
  Eigen::Vector3d median;
  std::vector<float> axis(cloud.size());
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < cloud.size(); ++i) axis[i] = cloud.points[i][a];
    std::nth_element(axis.begin(), axis.begin() + long(axis.size() / 2), axis.end());
    median[a] = axis[axis.size() / 2];
  }
  const bool normals = cloud.has_normals();
  size_t w = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if ((cloud.points[i].cast<double>() - median).norm() > range) continue;
    cloud.points[w] = cloud.points[i];
    if (normals) cloud.normals[w] = cloud.normals[i];
    ++w;
  }
  const size_t dropped = cloud.size() - w;
  cloud.points.resize(w);
  if (normals) cloud.normals.resize(w);
  return dropped;
}

}  // namespace

double ViewTolerance(double diameter, double fitness) {
  return std::max(kInlierDiameterFraction * diameter, 2.0 * std::sqrt(std::max(0.0, fitness)));
}

std::vector<Point> Subsample(const std::vector<Point>& points, size_t max_points) {
  if (max_points == 0 || points.size() <= max_points) return points;
  std::vector<Point> out;
  out.reserve(max_points);
  // A fractional stride spreads the subsample over the whole file order (scan lines, faces).
  const double step = double(points.size()) / double(max_points);
  for (size_t i = 0; i < max_points; ++i) out.push_back(points[size_t(double(i) * step)]);
  return out;
}

Recognizer::Recognizer(const io::ModelDatabase& db, fitness::Backend& backend,
                       RecognizerOptions options)
    : db_(db), backend_(backend), options_(std::move(options)) {
  if (db.models.empty()) Fail(ExitCode::kDataErr, "model database '" + db.folder + "' is empty");
  double largest = 0.0;
  for (const io::Model& m : db.models) largest = std::max(largest, m.diameter);
  if (options_.covering_rotations > 0) covering_ = SpreadRotations(options_.covering_rotations);
  max_range_ = options_.max_range > 0 ? options_.max_range : std::max(1.0, 10.0 * largest);
  // kAuto stays on the host until the CUDA batches have been checked on a card (tenth session:
  // checked on PoCL only); then it becomes backend_.on_gpu().
  refine_on_backend_ = options_.refine_on == RecognizerOptions::RefineOn::kBackend;
  search::PoseSearchOptions so;
  so.device_loop = options_.device_loop;
  so.params = options_.search;
  std::string note;
  search_ = search::CreatePoseSearch(backend_, so, &note);
  if (!note.empty()) log::Warn(note);
  for (const io::Model& m : db.models) {
    Reference ref;
    ref.centroid = m.centroid;
    ref.diameter = m.diameter;
    Cloud centred = Translated(m.cloud, m.centroid);
    ref.points = Subsample(centred.points, options_.max_reference_points);
    ref.index = std::make_shared<const geometry::KdTree>(ref.points);
    ref.axes = geometry::PrincipalAxes(ref.points);
    ref.view_points = Subsample(ref.points, 1000);
    Cloud upload;
    upload.points = ref.points;
    search_->AddReference(upload);
    references_.push_back(std::move(ref));
  }
}

Recognizer::~Recognizer() = default;

// Finite, near points only; centred on their centroid and subsampled (ranking, ICP) and again
// for the search.
Recognizer::Prepared Recognizer::Prepare(const Cloud& input) const {
  Prepared p;
  Cloud target = input;
  p.dropped = DropNonFinite(target);
  const size_t far = DropFarPoints(target, max_range_);
  if (far > 0)
    p.warnings.push_back("dropped " + std::to_string(far) + " target points farther than " +
                         std::to_string(max_range_) + " m from the target's median (--max-range)");
  if (target.size() < 3)
    Fail(ExitCode::kDataErr,
         "target has " + std::to_string(target.size()) + " finite points; at least 3 are needed");
  p.centroid = Centroid(target);  // caller's frame: origin folded in
  p.centred = Translated(target, p.centroid);
  p.centred.points = Subsample(p.centred.points, options_.max_target_points);
  p.centred.normals.clear();
  p.search.points = Subsample(p.centred.points, options_.search_target_points);
  return p;
}

// A target of SearchAhead's batch: what Prepare made of it, kept for its Recognize, which would
// make the same of the same input (Prepare depends on the points and the origin only).
struct Recognizer::Ahead {
  std::vector<Point> points;  ///< the input's, to know it again
  Eigen::Vector3d origin;
  Prepared prepared;
  search::SearchResult found;
};

bool Recognizer::device_loop() const { return search_->name() == "device"; }

search::SearchRequest Recognizer::Request() const {
  const int swarms = std::max(1, options_.swarms);
  search::SearchRequest request;
  request.params = options_.search;
  request.boxes.assign(references_.size() * size_t(swarms),
                       optim::RigidBox(options_.translation_range));
  for (size_t s = 0; s < request.boxes.size(); ++s)
    request.swarm_reference.push_back(int(s) / swarms);
  return request;
}

void Recognizer::SearchAhead(const std::vector<const Cloud*>& targets) {
  ahead_.clear();
  if (!device_loop()) return;
  for (const Cloud* t : targets) {
    try {
      ahead_.push_back({t->points, t->origin, Prepare(*t), {}});
    } catch (const Error&) {  // its own Recognize fails the same way
    }
  }
  if (ahead_.empty()) return;
  std::vector<Cloud> clouds;
  for (const Ahead& a : ahead_) clouds.push_back(a.prepared.search);
  const std::vector<uint64_t> seeds(clouds.size(), options_.search.seed);
  std::vector<search::SearchResult> found = search_->RunBatch(Request(), clouds, seeds);
  for (size_t k = 0; k < ahead_.size(); ++k) ahead_[k].found = std::move(found[k]);
}

bool Recognizer::TakeAhead(const Cloud& input, Prepared& prepared, search::SearchResult& found) {
  const std::vector<Point>& want = input.points;
  for (auto it = ahead_.begin(); it != ahead_.end(); ++it) {
    if (it->points.size() != want.size() || it->origin != input.origin ||
        std::memcmp(it->points.data(), want.data(), want.size() * sizeof(Point)) != 0)
      continue;
    prepared = std::move(it->prepared);
    found = std::move(it->found);
    ahead_.erase(it);
    return true;
  }
  return false;
}

// The search (or its batch's, SearchAhead); the best swarm per reference, in centroid frames.
search::SearchResult Recognizer::Search(const Cloud& search_target, search::SearchResult* ahead,
                                        const optim::Progress& progress,
                                        std::vector<Candidate>& cands,
                                        std::vector<Pose>& centred_pose) {
  const int n_refs = int(references_.size());
  const int swarms = std::max(1, options_.swarms);
  search::SearchResult found;
  bool searched = true;
  if (ahead) {
    found = std::move(*ahead);
  } else {
    search::SearchRequest request = Request();
    request.progress = progress;
    request.params.time_budget_ms = deadline_.RemainingMs();  // what loading and preparing left
    search_->SetTarget(search_target);
    try {
      found = search_->Run(request);
    } catch (const DeadlinePassed&) {  // the budget ran out before the first generation
      searched = false;
      found.run.status = optim::Status::kTimeout;
    }
  }
  cands.assign(n_refs, Candidate());
  centred_pose.assign(n_refs, Pose());
  for (int r = 0; r < n_refs; ++r) {
    cands[r].model = db_.models[r].name;
    cands[r].model_index = r;
    if (!searched) continue;  // centroid on centroid, unrotated: the only guess there is
    int best = r * swarms;
    for (int s = 1; s < swarms; ++s)
      if (found.run.swarms[size_t(r * swarms + s)].best_f < found.run.swarms[size_t(best)].best_f)
        best = r * swarms + s;
    cands[r].fitness = found.run.swarms[size_t(best)].best_f;
    centred_pose[r] = found.best[size_t(best)];
  }
  return found;
}

// Exact target-centric fitness of every reference's pose (the search may have used the field's
// approximation): one brute-force batch on a GPU backend, else the kd-trees.
void Recognizer::RankExact(const Cloud& scored, const std::vector<Pose>& centred_pose,
                           std::vector<Candidate>& cands) {
  const int n_refs = int(references_.size());
  if (backend_.on_gpu()) {
    std::vector<fitness::PoseQuery> queries(n_refs);
    std::vector<float> values;
    for (int r = 0; r < n_refs; ++r) queries[r] = fitness::QueryFor(r, centred_pose[r]);
    backend_.EvaluateTargetCentricExact(queries, values);
    for (int r = 0; r < n_refs; ++r) cands[r].fitness = values[r];
    return;
  }
  ParallelFor(n_refs, options_.threads, [&](int r) {
    cands[r].fitness = TargetCentricFitness(*references_[r].index, scored.points, centred_pose[r]);
  });
}

// Inlier fractions, the poses back in the caller's frame, best first (the view check's choice
// leads when it made one).
void Recognizer::Finish(const Prepared& p, const Cloud& scored,
                        const std::vector<Pose>& centred_pose, int view_winner,
                        std::vector<Candidate>& cands) {
  const int n_refs = int(references_.size());
  const bool rank_on_device = backend_.on_gpu();
  std::vector<uint32_t> inliers;
  if (rank_on_device) {
    std::vector<float> distance(n_refs), values;
    std::vector<fitness::PoseQuery> queries(n_refs);
    for (int r = 0; r < n_refs; ++r) {
      queries[r] = fitness::QueryFor(r, centred_pose[r]);
      distance[r] = float(kInlierDiameterFraction * references_[r].diameter);
    }
    backend_.EvaluateTargetCentricExact(queries, values, &distance, &inliers);
  }
  ParallelFor(n_refs, options_.threads, [&](int r) {
    // Undo the centroid frames: p_target = R (p_model - c_R) + t + c_T.
    const Pose& m = centred_pose[r];
    Candidate& c = cands[r];
    c.pose.R = m.R;
    c.pose.t = m.t + p.centroid - m.R * references_[r].centroid;
    c.rmse = std::sqrt(std::max(0.0, c.fitness));
    c.inlier_fraction = rank_on_device
                            ? double(inliers[r]) / double(p.centred.size())
                            : InlierFraction(*references_[r].index, scored.points, m,
                                             kInlierDiameterFraction * references_[r].diameter);
    c.score = c.inlier_fraction;
  });
  std::stable_sort(cands.begin(), cands.end(),
                   [](const Candidate& a, const Candidate& b) { return a.fitness < b.fitness; });
  if (view_winner >= 0) {
    auto it = std::find_if(cands.begin(), cands.end(),
                           [&](const Candidate& c) { return c.model_index == view_winner; });
    std::rotate(cands.begin(), it, it + 1);
  }
}

RecognizeResult Recognizer::Recognize(const Cloud& input, const optim::Progress& progress) {
  RecognizeResult result;
  deadline_ =
      options_.deadline.active() ? options_.deadline : Deadline(options_.search.time_budget_ms);
  auto t0 = std::chrono::steady_clock::now();
  Prepared p;
  search::SearchResult ahead;
  const bool batched = !ahead_.empty() && TakeAhead(input, p, ahead);
  if (!batched) p = Prepare(input);
  result.dropped = p.dropped;
  result.warnings = p.warnings;
  result.timing.prepare = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  std::vector<Candidate> cands;
  std::vector<Pose> centred_pose;
  const search::SearchResult found =
      Search(p.search, batched ? &ahead : nullptr, progress, cands, centred_pose);
  result.timing.search = MsSince(t0);  // ~0 for a search SearchAhead's batch ran
  result.status = found.run.status;
  result.generations = found.run.generations;
  result.evaluations = found.run.evaluations;
  result.device_loop = found.device_loop;
  // On a GPU the exact ranking is one brute-force batch on the backend (the CPU's exact nearest
  // queries for ten references took ~70 ms on the H100's host); it needs the whole target there.
  if (backend_.on_gpu()) backend_.SetTarget(p.centred);

  // Multi-start refinement of every reference on grid pairs (cheap), then the exact ranking,
  // then ICP of the most promising references, so a near-miss of the search cannot lose the
  // ranking to a reference that merely converged better.
  t0 = std::chrono::steady_clock::now();
  const bool usable = result.status != optim::Status::kInterrupted;
  std::unique_ptr<geometry::KdTree> seen;  // the target, for the view check's scores
  if (options_.refine && options_.view_margin > 0 && usable && !deadline_.Passed())
    seen = std::make_unique<geometry::KdTree>(p.centred.points);
  std::vector<std::vector<IcpResult>> alternatives(references_.size());
  if (options_.refine && options_.multistart_step_deg > 0 && usable && !deadline_.Passed())
    alternatives = MultiStart(p.centred, seen.get(), found.run, cands, centred_pose);
  // Out of time: the ranking and scores on the search's subsample, 4x fewer queries.
  const Cloud& scored = deadline_.Passed() ? p.search : p.centred;
  RankExact(scored, centred_pose, cands);
  std::vector<Hypothesis> ambiguous;  // in centroid frames
  const int view_winner =
      options_.refine && usable
          ? RefineBest(p.centred, seen.get(), alternatives, centred_pose, cands, ambiguous)
          : -1;
  result.timing.refine = MsSince(t0);

  Finish(p, scored, centred_pose, view_winner, cands);
  result.candidates = std::move(cands);
  // A stage skipped or cut for the deadline: the best result so far, marked as such.
  if (deadline_.Passed() && result.status == optim::Status::kOk)
    result.status = optim::Status::kTimeout;
  for (const Hypothesis& h : ambiguous) {
    const Reference& ref = references_[h.ref];
    AlternativePose a;
    a.pose.R = h.pose.R;
    a.pose.t = h.pose.t + p.centroid - h.pose.R * ref.centroid;
    a.fitness = h.fitness;
    a.unexplained = h.unexplained;
    result.ambiguous.push_back(a);
  }
  return result;
}

}  // namespace evorec::recognize
