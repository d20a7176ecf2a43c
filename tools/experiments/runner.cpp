// Runs experiment jobs: builds the seeded target, recognizes it with an evolutionary method or
// the FPFH baseline, and scores the result against the generator's ground truth.
#include "runner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "core/deadline.h"
#include "core/error.h"
#include "core/metrics.h"
#include "eval/bop_metrics.h"
#include "eval/target_view.h"
#include "fitness/backend.h"
#include "io/cloud_io.h"
#include "recognize/multistart.h"
#include "recognize/recognizer.h"
#include "scene/models.h"
#ifdef EVOREC_HAVE_PCL
#include "baseline/fpfh.h"
#endif

namespace evorec::experiments {
namespace {

constexpr double kSuccessReDeg = 5.0;
constexpr double kSuccessTeM = 0.005;
constexpr double kSuccessAddsFraction = 0.1;

Pose TruthPose(const nlohmann::ordered_json& truth) {
  const auto& obj = truth.at("objects").at(0);
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = obj.at("R").at(3 * r + c).get<double>();
    p.t[r] = obj.at("t").at(r).get<double>();
  }
  return p;
}

/// A backend with one recognizer over it; `db` must outlive the recognizer, hence one owner.
struct Engine {
  io::ModelDatabase db;
  std::unique_ptr<fitness::Backend> backend;
  std::unique_ptr<recognize::Recognizer> recognizer;
};

/// Proper rotations (model frame, about the centroid) that map a built-in model onto itself:
/// the mallet turns 180 degrees about z, boxes about each axis, the cube has all 24.
std::vector<Eigen::Matrix3d> SymmetryGroup(const std::string& name) {
  std::vector<Eigen::Matrix3d> group;
  const bool box = name.rfind("box_", 0) == 0;
  for (int perm = 0; perm < 6; ++perm) {
    static const int kPerm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1},
                                    {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    if (perm > 0 && name != "box_cube") break;
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) S(r, kPerm[perm][r]) = (signs >> r & 1) ? -1.0 : 1.0;
      if (S.determinant() < 0) continue;
      const bool identity = S.isApprox(Eigen::Matrix3d::Identity());
      const bool z_turn = S.isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix());
      if (identity || box || (name == "mallet" && z_turn)) group.push_back(S);
    }
  }
  return group;
}

/// RE up to the model's symmetries: the smallest angle to any equivalent true rotation.
double SymmetricRotationErrorDeg(const Pose& est, const Pose& truth, const std::string& model) {
  double best = 180.0;
  for (const Eigen::Matrix3d& S : SymmetryGroup(model)) {
    Pose t = truth;
    t.R = truth.R * S;
    best = std::min(best, RotationErrorDeg(est, t));
  }
  return best;
}

}  // namespace

void WarmUp(fitness::Backend& backend, int references) {
  // Backends build a reference's distance field on its first evaluation; doing it here keeps
  // the build out of the timed searches.
  Cloud probe;
  probe.points = {Point(0, 0, 0), Point(0.01f, 0, 0), Point(0, 0.01f, 0)};
  backend.SetTarget(probe);
  std::vector<fitness::PoseQuery> queries{size_t(references)};
  for (int r = 0; r < references; ++r) queries[size_t(r)].reference = r;
  std::vector<float> values;
  backend.EvaluateTargetCentric(queries, values);
}

namespace {

std::string EngineKey(const Job& j) {
  return (j.all_references ? std::string("all") : std::to_string(j.model)) + "|" + j.method + "|" +
         std::to_string(j.max_target_points) + "|" + std::to_string(j.search_target_points) + "|" +
         std::to_string(j.field_voxel) + "|" + std::to_string(j.field_samples) + "|" +
         std::to_string(j.generations) + "|" +
         std::to_string(j.particles) + "|" + std::to_string(j.swarms) + "|" +
         (j.refine ? "icp" : "none") + "|" + std::to_string(int(j.backend)) +
         (j.device_loop ? "|device" : "");
}

class Worker {
 public:
  explicit Worker(const ModelSet& models) : models_(models) {}

  Row Run(const Job& job) {
    if (job.model < 0 || size_t(job.model) >= models_.db.models.size())
      Fail(ExitCode::kUsage, "experiment job: model index " + std::to_string(job.model) +
                                 " is outside the built-in set of " +
                                 std::to_string(models_.db.models.size()));
    scene::TargetOptions to;
    to.seed = job.target_seed;
    to.points = job.target_points;
    to.noise = job.noise;
    to.noise_kind = scene::NoiseKind::kUniform;
    to.occlusion = job.occlusion;
    to.occlusion_axis = 2;
    to.occlusion_model = job.occlusion_model;
    const scene::Scene target = scene::MakeTarget(models_.scene[size_t(job.model)], to);
    const Pose truth = TruthPose(target.truth);

    Row row;
    row.job = job;
    Pose true_model_pose;  // the estimate for the target's own model
    const bool fpfh = job.method == "fpfh" || job.method == "fpfh-prerejective";
    if (fpfh) {
      RunFpfh(job, target.cloud, row, true_model_pose);
    } else {
      RunEvolutionary(job, target.cloud, row, true_model_pose);
    }
    const io::Model& m = models_.db.models[size_t(job.model)];
    const auto& pts = models_.metric_points[size_t(job.model)];
    row.re_raw_deg = RotationErrorDeg(true_model_pose, truth);
    row.re_deg = SymmetricRotationErrorDeg(true_model_pose, truth, m.name);
    row.te_m = TranslationError(true_model_pose, truth, m.centroid);
    row.add_m = Add(true_model_pose, truth, pts);
    row.adds_m = AddS(true_model_pose, truth, pts);
    row.model = m.name;
    row.diameter_m = m.diameter;
    row.symmetric = m.symmetric;
    row.correct = row.recognized == m.name;
    const bool pose_ok = (row.re_deg < kSuccessReDeg && row.te_m < kSuccessTeM) ||
                         (m.symmetric && row.adds_m < kSuccessAddsFraction * m.diameter);
    row.pose_ok = row.correct && pose_ok;
    // The objective at the truth, over the recognizer's subsample of the target.
    const geometry::KdTree index(m.cloud.points);
    const std::vector<Point> seen =
        recognize::Subsample(target.cloud.points, job.max_target_points);
    row.truth_fitness = recognize::TargetCentricFitness(index, seen, truth);
    const geometry::KdTree seen_index(seen);
    const std::vector<Point> view_points = recognize::Subsample(m.cloud.points, 1000);
    const double tau = recognize::ViewTolerance(m.diameter, row.truth_fitness);
    row.unexplained =
        recognize::UnexplainedFraction(seen_index, seen, view_points, true_model_pose, tau);
    row.truth_unexplained =
        recognize::UnexplainedFraction(seen_index, seen, view_points, truth, tau);
    ScoreAsEval(target, truth, row);
    return row;
  }

 private:
  void RunEvolutionary(const Job& job, const Cloud& target, Row& row, Pose& true_pose) {
    Engine& e = EngineFor(job);
    e.recognizer->SetSeed(job.search_seed);  // engines are shared across seeds
    const auto t0 = std::chrono::steady_clock::now();
    const recognize::RecognizeResult r = e.recognizer->Recognize(target);
    row.time_ms = MsSince(t0);
    row.generations = r.generations;
    row.status = r.status == optim::Status::kOk ? "ok" : "timeout";
    const recognize::Candidate& best = r.candidates.at(0);
    row.recognized = best.model;
    row.fitness = best.fitness;
    row.ambiguous = r.ambiguous.size();
    answer_ = {best.model, best.score, best.pose};
    answer_.ambiguous = !r.ambiguous.empty();
    for (const auto& a : r.ambiguous) answer_.alternatives.push_back(a.pose);
    for (const auto& c : r.candidates)
      if (c.model == models_.db.models[size_t(job.model)].name) true_pose = c.pose;
  }

  Engine& EngineFor(const Job& job) {
    const std::string key = EngineKey(job);
    auto it = engines_.find(key);
    if (it != engines_.end()) return *it->second;
    auto e = std::make_unique<Engine>();
    e->db.folder = "builtin";
    if (job.all_references) {
      e->db.models = models_.db.models;
    } else {
      e->db.models = {models_.db.models[size_t(job.model)]};
    }
    fitness::BackendOptions bo;
    bo.kind = job.backend;
    bo.strategy = fitness::Strategy::kField;
    bo.threads = 1;  // parallelism comes from the worker pool
    bo.field_voxel = float(job.field_voxel);
    bo.field_samples = job.field_samples;
    e->backend = fitness::CreateBackend(bo);
    recognize::RecognizerOptions ro;
    ro.search = optim::Params::Defaults(optim::ParseMethod(job.method));
    ro.search.population = job.particles;
    ro.search.generations = job.generations;
    ro.search.seed = job.search_seed;
    ro.swarms = job.swarms;
    ro.refine = job.refine;
    ro.device_loop = job.device_loop;
    ro.threads = 1;  // parallelism comes from the worker pool
    ro.max_target_points = job.max_target_points;
    ro.search_target_points =
        job.search_target_points > 0 ? job.search_target_points : job.max_target_points;
    e->recognizer = std::make_unique<recognize::Recognizer>(e->db, *e->backend, ro);
    WarmUp(*e->backend, int(e->db.models.size()));
    return *engines_.emplace(key, std::move(e)).first->second;
  }

  void RunFpfh(const Job& job, const Cloud& target, Row& row, Pose& true_pose) {
#ifdef EVOREC_HAVE_PCL
    baseline::FpfhOptions o;
    o.variant =
        job.method == "fpfh" ? baseline::FpfhVariant::kSacIa : baseline::FpfhVariant::kPrerejective;
    o.iterations = job.fpfh_iterations;
    o.icp_iterations = job.fpfh_icp;
    o.seed = job.search_seed;
    o.threads = 1;
    // PCL draws from the process-wide std::rand: with one worker a seed repeats a run exactly,
    // with several the draws interleave (each run stays a valid random run). Serializing the
    // runs instead would idle the other workers for most of the recognition experiment.
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<baseline::FpfhCandidate> ranked;
    if (job.all_references) {
      ranked = baseline::RecognizeFpfh(Named(), target, o);
    } else {
      const io::Model& m = models_.db.models[size_t(job.model)];
      ranked.push_back({m.name, size_t(job.model), baseline::AlignFpfh(m.cloud, target, o)});
    }
    row.time_ms = MsSince(t0);
    const baseline::FpfhCandidate& best = ranked.at(0);
    row.recognized = best.result.found ? best.name : "none";
    answer_ = {row.recognized, best.result.fitness, best.result.pose};
    row.fitness = best.result.fitness;
    row.status = best.result.found ? "ok" : "not_found";
    const io::Model& truth_model = models_.db.models[size_t(job.model)];
    // Without a hypothesis the only estimate left is "centroids coincide, no rotation".
    true_pose = Pose();
    true_pose.t = Centroid(target.points) - truth_model.centroid;
    for (const auto& c : ranked)
      if (c.name == truth_model.name && c.result.found) true_pose = c.result.pose;
#else
    (void)job, (void)target, (void)row, (void)true_pose;
    Fail(ExitCode::kUnavailable,
         "method " + job.method + " needs the PCL baseline, which this build lacks");
#endif
  }

#ifdef EVOREC_HAVE_PCL
  const std::vector<baseline::NamedCloud>& Named() {
    if (named_.empty())
      for (const auto& m : models_.db.models) named_.push_back({m.name, m.cloud});
    return named_;
  }
  std::vector<baseline::NamedCloud> named_;
#endif

  // evorec eval on the answer: its success criteria and BOP's AR, the target's camera made as
  // eval makes it for a generated truth file.
  void ScoreAsEval(const scene::Scene& target, const Pose& truth_pose, Row& row) const {
    eval::Truth truth;
    truth.path = "generated";
    truth.objects.push_back(
        {row.model, truth_pose, target.truth["objects"][0]["visible_fraction"].get<double>()});
    std::vector<Eigen::Vector3d> cloud;
    for (size_t i = 0; i < target.cloud.size(); ++i) cloud.push_back(Absolute(target.cloud, i));
    truth.camera = eval::GeneratedTargetCamera(nlohmann::json::parse(target.truth.dump()), cloud);
    eval::Result result;
    result.command = "recognize";
    if (answer_.model != "none") result.detections.push_back(answer_);
    const eval::SceneEval s = eval::Evaluate(truth, result, models_.eval);
    row.add_ok = s.objects.at(0).success;
    row.aware_ok = s.objects.at(0).ambiguity_aware_success;
    const nlohmann::ordered_json ar = eval::ArJson(s.bop);
    row.ar_vsd = ar["ar_vsd"].get<double>();
    row.ar_mssd = ar["ar_mssd"].get<double>();
    row.ar_mspd = ar["ar_mspd"].get<double>();
    row.ar = ar["ar"].get<double>();
  }

  const ModelSet& models_;
  eval::Detection answer_;  ///< the last run's answer as a result file would hold it
  std::map<std::string, std::unique_ptr<Engine>> engines_;
};

std::string Num(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

ModelSet MakeModelSet(size_t points_per_model) {
  ModelSet set;
  set.db.folder = "builtin";
  io::ModelLoadOptions load;
  load.mesh_points = points_per_model;
  for (scene::BuiltinModel& b : scene::BuiltinModels()) {
    // As `evorec recognize --models DIR` loads them from `evorec-scene models --out DIR`, so a
    // row repeats with the CLI on the same target and seed.
    io::Model m = io::ModelFromMesh(b.name, b.symmetric, b.mesh, load);
    set.metric_points.push_back(recognize::Subsample(m.cloud.points, 1000));
    eval::EvalModel e;
    e.name = m.name;
    e.points = set.metric_points.back();
    e.centroid = m.centroid;
    e.diameter = m.diameter;
    e.symmetric = m.symmetric;
    e.mesh = b.mesh;
    for (const Point& v : b.mesh.vertices) e.bop_points.push_back(v.cast<double>());
    // MSSD's symmetries: the RE's group, about the (exact) surface centroid.
    const Eigen::Vector3d c = scene::SurfaceCentroid(b.mesh);
    e.symmetries.clear();
    for (const Eigen::Matrix3d& S : SymmetryGroup(m.name))
      e.symmetries.push_back(Pose{S, c - S * c});
    set.eval[m.name] = std::move(e);
    set.db.models.push_back(std::move(m));
    set.scene.push_back({b.name, b.symmetric, std::move(b.mesh)});
  }
  return set;
}

std::vector<Row> RunJobs(const ModelSet& models, const std::vector<Job>& jobs, int workers,
                         const std::function<void(size_t, size_t)>& done,
                         std::chrono::steady_clock::time_point deadline) {
  std::vector<Row> rows(jobs.size());
  std::vector<char> finished_flag(jobs.size(), 0);
  std::atomic<size_t> next{0};
  std::mutex report_mutex;
  std::exception_ptr failure;
  size_t finished = 0;
  auto work = [&]() {
    Worker worker(models);
    for (size_t i = next++; i < jobs.size(); i = next++) {
      if (std::chrono::steady_clock::now() > deadline) break;
      try {
        rows[i] = worker.Run(jobs[i]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(report_mutex);
        if (!failure) failure = std::current_exception();
        next = jobs.size();
        return;
      }
      const std::lock_guard<std::mutex> lock(report_mutex);
      finished_flag[i] = 1;
      ++finished;
      if (done) done(finished, jobs.size());
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < std::max(1, workers); ++w) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  std::vector<Row> done_rows;
  for (size_t i = 0; i < rows.size(); ++i)
    if (finished_flag[i]) done_rows.push_back(std::move(rows[i]));
  return done_rows;
}

std::string CsvHeader() {
  return "experiment,method,config,condition,noise_m,occlusion,budget,target_seed,search_seed,"
         "model,"
         "recognized,correct,re_deg,re_raw_deg,te_m,add_m,adds_m,diameter_m,symmetric,pose_ok,"
         "fitness,time_ms,"
         "generations,status,truth_fitness,unexplained,truth_unexplained,ambiguous,occlusion_model,"
         "add_ok,aware_ok,ar_vsd,ar_mssd,ar_mspd,ar";
}

std::string CsvLine(const Row& r) {
  const Job& j = r.job;
  return j.experiment + "," + j.method + "," + j.config + "," + j.condition + "," + Num(j.noise) +
         "," + Num(j.occlusion) + "," + Num(j.budget) + "," + std::to_string(j.target_seed) + "," +
         std::to_string(j.search_seed) + "," + r.model + "," + r.recognized + "," +
         (r.correct ? "1" : "0") + "," + Num(r.re_deg) + "," + Num(r.re_raw_deg) + "," +
         Num(r.te_m) + "," + Num(r.add_m) + "," + Num(r.adds_m) + "," + Num(r.diameter_m) + "," +
         (r.symmetric ? "1" : "0") + "," + (r.pose_ok ? "1" : "0") + "," + Num(r.fitness) + "," +
         Num(r.time_ms) + "," + std::to_string(r.generations) + "," + r.status + "," +
         Num(r.truth_fitness) + "," + Num(r.unexplained) + "," + Num(r.truth_unexplained) + "," +
         std::to_string(r.ambiguous) + "," +
         (j.occlusion_model == scene::OcclusionModel::kRay ? "ray" : "slab") + "," +
         (r.add_ok ? "1" : "0") + "," + (r.aware_ok ? "1" : "0") + "," + Num(r.ar_vsd) + "," +
         Num(r.ar_mssd) + "," + Num(r.ar_mspd) + "," + Num(r.ar);
}

}  // namespace evorec::experiments
