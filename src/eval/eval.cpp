// Readers of truth and result files, per-object comparison, greedy matching and the summary.
#include "eval/eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "core/error.h"
#include "core/log.h"
#include "core/metrics.h"
#include "eval/bop_metrics.h"
#include "eval/json_read.h"
#include "eval/target_view.h"
#include "io/cloud_io.h"
#include "io/json_text.h"
#include "io/model_db.h"

namespace evorec::eval {

namespace {

// "camera": {"K": 9 numbers, "width", "height"} and "bop": {"depth", "depth_scale"}, as
// `evorec-scene from-bop` writes them.
TruthCamera ReadCamera(const nlohmann::json& j, const std::string& path) {
  TruthCamera c;
  const auto& cam = j["camera"];
  const auto& k = Need(cam, "K", path, "camera", "9 numbers, row-major (pixels)");
  auto bad_k = [&] { Fail(ExitCode::kDataErr, path + ": camera.K: expected 9 numbers, found " + io::JsonExcerpt(k)); };
  if (!k.is_array() || k.size() != 9) bad_k();
  for (int i = 0; i < 9; ++i) {
    if (!k[i].is_number()) bad_k();
    c.K(i / 3, i % 3) = k[i].get<double>();
  }
  const double w = NeedNumber(cam, "width", path, "camera"), h = NeedNumber(cam, "height", path, "camera");
  if (!(w >= 1 && w <= 16384 && h >= 1 && h <= 16384 && w == std::floor(w) && h == std::floor(h)))
    Fail(ExitCode::kDataErr, path + ": camera: width and height must be whole numbers of pixels (1 to 16384)");
  if (!(c.K(0, 0) > 0 && c.K(1, 1) > 0)) Fail(ExitCode::kDataErr, path + ": camera.K: the focal lengths must be > 0");
  c.width = int(w);
  c.height = int(h);
  if (j.contains("bop") && j["bop"].is_object() && j["bop"].contains("depth")) {
    c.depth = NeedString(j["bop"], "depth", path, "bop");
    if (j["bop"].contains("depth_scale")) c.depth_scale = NeedNumber(j["bop"], "depth_scale", path, "bop");
    if (!(c.depth_scale > 0)) Fail(ExitCode::kDataErr, path + ": bop.depth_scale: expected a number > 0");
  }
  return c;
}

// What BOP's metrics need of a model: the mesh (re-read: the database keeps surface samples),
// its vertices or else the cloud's points, and the symmetry transforms.
void AddBopGeometry(const io::Model& m, EvalModel* e) {
  e->bop_obj_id = m.bop_obj_id;
  e->symmetries = SymmetryTransforms(m.symmetries_discrete, m.symmetries_continuous);
  const io::FileContents f = io::ReadAny(m.file);
  if (!f.faces.empty()) {
    for (const Point& p : f.cloud.points) e->mesh.vertices.push_back((p.cast<double>() * m.scale).cast<float>());
    e->mesh.faces = f.faces;
    e->mesh.origin = f.cloud.origin * m.scale;
    for (const Point& p : e->mesh.vertices) e->bop_points.push_back(e->mesh.origin + p.cast<double>());
  } else {
    for (size_t i = 0; i < m.cloud.size(); ++i) e->bop_points.push_back(Absolute(m.cloud, i));
  }
}

}  // namespace

Truth ReadTruth(const std::string& path) {
  const nlohmann::json j = ReadJsonFile(path);
  Truth t;
  t.path = path;
  if (j.is_object() && j.contains("models") && j["models"].is_string()) t.models = j["models"].get<std::string>();
  const auto& objects = Need(j, "objects", path, "top level", "an array of ground-truth objects");
  if (!objects.is_array()) Fail(ExitCode::kDataErr, path + ": objects: expected an array, found " + io::JsonExcerpt(objects));
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string where = "objects[" + std::to_string(i) + "]";
    TruthObject o;
    o.model = NeedString(objects[i], "model", path, where);
    o.pose = NeedPose(objects[i], path, where);
    if (objects[i].contains("visible_fraction"))
      o.visible_fraction = NeedNumber(objects[i], "visible_fraction", path, where);
    t.objects.push_back(o);
  }
  if (j.contains("camera")) t.camera = ReadCamera(j, path);
  if (IsGeneratedTarget(j) && j.contains("cloud") && j["cloud"].is_string()) {
    // The cloud gives the target's camera its depth image; without it only MSSD is scored.
    const std::filesystem::path c(j["cloud"].get<std::string>());
    const std::string cloud =
        c.is_absolute() ? c.string() : (std::filesystem::path(path).parent_path() / c).string();
    if (!c.empty() && std::filesystem::is_regular_file(cloud)) {
      const Cloud points = io::ReadCloud(cloud);
      std::vector<Eigen::Vector3d> abs;
      for (size_t i = 0; i < points.size(); ++i) abs.push_back(Absolute(points, i));
      t.camera = GeneratedTargetCamera(j, abs);
      t.cloud = cloud;
    }
  }
  if (j.contains("bop") && j["bop"].is_object()) {
    const auto& b = j["bop"];
    if (b.contains("scene_id")) t.bop_scene_id = int(NeedNumber(b, "scene_id", path, "bop"));
    if (b.contains("im_id")) t.bop_im_id = int(NeedNumber(b, "im_id", path, "bop"));
  }
  return t;
}

Result ReadResult(const std::string& path) {
  const nlohmann::json j = ReadJsonFile(path);
  Result r;
  r.path = path;
  if (j.is_object() && j.contains("command") && j["command"].is_string()) r.command = j["command"].get<std::string>();
  if (j.is_object() && j.contains("status") && j["status"].is_string()) r.status = j["status"].get<std::string>();
  if (j.is_object() && j.contains("timing_ms") && j["timing_ms"].is_object() && j["timing_ms"].contains("total") &&
      j["timing_ms"]["total"].is_number())
    r.total_ms = j["timing_ms"]["total"].get<double>();
  const auto& detections = Need(j, "detections", path, "top level", "an array of detections");
  if (!detections.is_array())
    Fail(ExitCode::kDataErr, path + ": detections: expected an array, found " + io::JsonExcerpt(detections));
  for (size_t i = 0; i < detections.size(); ++i) {
    const std::string where = "detections[" + std::to_string(i) + "]";
    Detection d;
    d.model = NeedString(detections[i], "model", path, where);
    if (detections[i].contains("score")) d.score = NeedNumber(detections[i], "score", path, where);
    d.pose = NeedPose(detections[i], path, where);
    if (detections[i].contains("ambiguous") && detections[i]["ambiguous"].is_boolean())
      d.ambiguous = detections[i]["ambiguous"].get<bool>();
    if (detections[i].contains("alternatives")) {
      const auto& alts = detections[i]["alternatives"];
      if (!alts.is_array())
        Fail(ExitCode::kDataErr, path + ": " + where +
                                     ".alternatives: expected an array of poses, found " +
                                     io::JsonExcerpt(alts));
      for (size_t k = 0; k < alts.size(); ++k)
        d.alternatives.push_back(
            NeedPose(alts[k], path, where + ".alternatives[" + std::to_string(k) + "]"));
    }
    r.detections.push_back(d);
  }
  return r;
}

ModelMap LoadEvalModels(const std::string& folder) {
  const io::ModelDatabase db = io::LoadModelDatabase(folder);
  ModelMap out;
  for (const io::Model& m : db.models) {
    EvalModel e;
    e.name = m.name;
    e.points = m.cloud.points;
    e.centroid = m.centroid;
    e.diameter = m.diameter;
    e.symmetric = m.symmetric;
    e.origin = m.cloud.origin;
    AddBopGeometry(m, &e);
    out[m.name] = e;
  }
  return out;
}

ObjectEval Compare(const Detection& est, const TruthObject& truth, const EvalModel& model,
                   double threshold) {
  ObjectEval e;
  e.model = truth.model;
  e.visible_fraction = truth.visible_fraction;
  e.detected_model = est.model;
  e.correct_model = est.model == truth.model;
  e.score = est.score;
  // The poses act on model file coordinates, origin + point: fold the origin into them (in
  // double) so the float points stay small and the metrics exact for models far from zero.
  auto from_points = [&](const Pose& p) { return Pose{p.R, p.R * model.origin + p.t}; };
  const Pose est_pose = from_points(est.pose), truth_pose = from_points(truth.pose);
  // The one success test: the right model within threshold * diameter in ADD (ADD-S if symmetric).
  auto within = [&](const Pose& p) {
    const double err =
        model.symmetric ? AddS(p, truth_pose, model.points) : Add(p, truth_pose, model.points);
    return est.model == truth.model && err < threshold * model.diameter;
  };
  e.re_deg = RotationErrorDeg(est.pose, truth.pose);
  e.te_m = TranslationError(est_pose, truth_pose, model.centroid - model.origin);
  e.add = Add(est_pose, truth_pose, model.points);
  e.adds = AddS(est_pose, truth_pose, model.points);
  e.diameter = model.diameter;
  e.add_rel = model.diameter > 0 ? e.add / model.diameter : 0.0;
  e.adds_rel = model.diameter > 0 ? e.adds / model.diameter : 0.0;
  e.symmetric = model.symmetric;
  e.success = within(est_pose);
  e.ambiguous = est.ambiguous;
  e.ambiguity_aware_success = e.success;
  if (est.ambiguous)
    for (const Pose& alt : est.alternatives)
      e.ambiguity_aware_success = e.ambiguity_aware_success || within(from_points(alt));
  return e;
}

void FillRates(SceneEval& s) {
  const double tp = double(s.true_positives), fp = double(s.false_positives), fn = double(s.false_negatives);
  s.precision = tp + fp > 0 ? tp / (tp + fp) : (fn > 0 ? 0.0 : 1.0);
  s.recall = tp + fn > 0 ? tp / (tp + fn) : 1.0;
  s.f1 = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
}

namespace {

const EvalModel& FindModel(const ModelMap& models, const std::string& name, const std::string& file) {
  const auto it = models.find(name);
  if (it == models.end())
    Fail(ExitCode::kDataErr, file + ": model \"" + name +
                                 "\" is not in the model database; pass the --models folder the scene was made from");
  return it->second;
}

ObjectEval Unmatched(const TruthObject& t, size_t i, const EvalModel& m, bool required) {
  ObjectEval e;
  e.model = t.model;
  e.instance = i;
  e.visible_fraction = t.visible_fraction;
  e.required = required;
  e.diameter = m.diameter;
  e.symmetric = m.symmetric;
  return e;
}

}  // namespace

SceneEval Evaluate(const Truth& truth, const Result& result, const ModelMap& models,
                   const EvalOptions& options) {
  SceneEval s;
  s.truth_path = truth.path;
  s.result_path = result.path;
  s.total_ms = result.total_ms;
  s.mode = result.command == "detect" ? "detect"
           : result.command == "recognize" ? "recognize"
           : truth.objects.size() == 1 ? "recognize" : "detect";
  for (const auto& d : result.detections) FindModel(models, d.model, result.path);

  if (s.mode == "recognize") {
    if (truth.objects.empty()) Fail(ExitCode::kDataErr, truth.path + ": objects: empty (recognize needs one)");
    if (truth.objects.size() > 1)
      log::Warn(truth.path + ": " + std::to_string(truth.objects.size()) +
                " objects; a recognize result is compared with the first only");
    const TruthObject& t = truth.objects[0];
    const EvalModel& m = FindModel(models, t.model, truth.path);
    ObjectEval e = result.detections.empty() ? Unmatched(t, 0, m, true)
                                             : Compare(result.detections[0], t, m, options.threshold);
    if (!result.detections.empty()) e.detection = 0;
    s.objects.push_back(e);
    s.true_positives = e.success ? 1 : 0;
    s.false_positives = !result.detections.empty() && !e.success ? 1 : 0;
    s.false_negatives = e.success ? 0 : 1;
    FillRates(s);
    ScoreBop(truth, result, models, options, &s);
    return s;
  }

  std::vector<size_t> order(result.detections.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return result.detections[a].score > result.detections[b].score;
  });
  std::vector<std::optional<ObjectEval>> matched(truth.objects.size()), nearest(truth.objects.size());
  for (size_t di : order) {
    const Detection& d = result.detections[di];
    std::optional<size_t> best;
    double best_err = 0;
    ObjectEval best_eval;
    for (size_t gi = 0; gi < truth.objects.size(); ++gi) {
      const TruthObject& g = truth.objects[gi];
      if (matched[gi] || g.model != d.model) continue;
      ObjectEval e = Compare(d, g, FindModel(models, g.model, truth.path), options.threshold);
      e.instance = gi;
      e.detection = di;
      const double err = e.symmetric ? e.adds : e.add;
      if (!nearest[gi] || err < (nearest[gi]->symmetric ? nearest[gi]->adds : nearest[gi]->add)) nearest[gi] = e;
      if (!best || err < best_err) {
        best = gi;
        best_err = err;
        best_eval = e;
      }
    }
    const bool hit = best && best_eval.success;
    if (!hit) {
      ++s.false_positives;
      continue;
    }
    const bool required = truth.objects[*best].visible_fraction >= options.min_visible;
    best_eval.required = required;
    matched[*best] = best_eval;
    if (required) ++s.true_positives;  // a match to an unrequired instance counts neither way
  }
  for (size_t gi = 0; gi < truth.objects.size(); ++gi) {
    const TruthObject& g = truth.objects[gi];
    const bool required = g.visible_fraction >= options.min_visible;
    if (matched[gi]) {
      s.objects.push_back(*matched[gi]);
      continue;
    }
    if (required) ++s.false_negatives;
    // Unmatched: report the closest same-model detection's errors (failed), if there was one.
    ObjectEval e = nearest[gi] ? *nearest[gi] : Unmatched(g, gi, FindModel(models, g.model, truth.path), required);
    e.success = false;
    e.required = required;
    s.objects.push_back(e);
  }
  FillRates(s);
  ScoreBop(truth, result, models, options, &s);
  return s;
}

nlohmann::ordered_json ToJson(const SceneEval& s) {
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  for (const ObjectEval& e : s.objects) {
    nlohmann::ordered_json o;
    o["model"] = e.model;
    o["instance"] = e.instance;
    o["detected_model"] = e.detected_model ? nlohmann::ordered_json(*e.detected_model) : nlohmann::ordered_json();
    o["correct_model"] = e.correct_model;
    if (e.detected_model) {
      o["score"] = e.score;
      o["re_deg"] = e.re_deg;
      o["te_m"] = e.te_m;
      o["add"] = e.add;
      o["adds"] = e.adds;
      o["add_rel"] = e.add_rel;
      o["adds_rel"] = e.adds_rel;
    }
    if (e.mssd) o["mssd"] = *e.mssd;
    if (e.mspd) o["mspd"] = *e.mspd;
    if (!e.vsd.empty()) o["vsd"] = e.vsd;
    o["diameter"] = e.diameter;
    o["symmetric"] = e.symmetric;
    o["visible_fraction"] = e.visible_fraction;
    o["required"] = e.required;
    o["success"] = e.success;
    o["ambiguous"] = e.ambiguous;
    o["ambiguity_aware_success"] = e.ambiguity_aware_success;
    objects.push_back(o);
  }
  nlohmann::ordered_json j;
  j["truth"] = s.truth_path;
  j["result"] = s.result_path;
  j["mode"] = s.mode;
  j["objects"] = objects;
  j["true_positives"] = s.true_positives;
  j["false_positives"] = s.false_positives;
  j["false_negatives"] = s.false_negatives;
  j["precision"] = s.precision;
  j["recall"] = s.recall;
  j["f1"] = s.f1;
  j.update(ArJson(s.bop));
  return j;
}

namespace {

nlohmann::ordered_json Stats(std::vector<double> v) {
  nlohmann::ordered_json j;
  j["count"] = v.size();
  if (v.empty()) {
    j["mean"] = nullptr;
    j["median"] = nullptr;
    return j;
  }
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  j["mean"] = std::accumulate(v.begin(), v.end(), 0.0) / double(n);
  j["median"] = n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
  j["min"] = v.front();
  j["max"] = v.back();
  return j;
}

}  // namespace

nlohmann::ordered_json Summarize(const std::vector<SceneEval>& evals) {
  std::vector<double> re, te, add_rel, adds_rel, err_rel, times;
  size_t required = 0, successes = 0, correct = 0, aware = 0, flagged = 0;
  SceneEval total;
  for (const SceneEval& s : evals) {
    total.bop += s.bop;
    total.true_positives += s.true_positives;
    total.false_positives += s.false_positives;
    total.false_negatives += s.false_negatives;
    if (s.total_ms) times.push_back(*s.total_ms);
    for (const ObjectEval& e : s.objects) {
      if (!e.required) continue;
      ++required;
      successes += e.success ? 1 : 0;
      aware += e.ambiguity_aware_success ? 1 : 0;
      flagged += e.ambiguous ? 1 : 0;
      correct += e.correct_model ? 1 : 0;
      if (!e.detected_model) continue;
      re.push_back(e.re_deg);
      te.push_back(e.te_m);
      add_rel.push_back(e.add_rel);
      adds_rel.push_back(e.adds_rel);
      err_rel.push_back(e.symmetric ? e.adds_rel : e.add_rel);
    }
  }
  FillRates(total);
  nlohmann::ordered_json j;
  j["pairs"] = evals.size();
  j["objects"] = required;
  j["success_rate"] = required ? double(successes) / double(required) : 0.0;
  j["ambiguity_aware_success_rate"] = required ? double(aware) / double(required) : 0.0;
  j["ambiguous"] = flagged;
  j["correct_model_rate"] = required ? double(correct) / double(required) : 0.0;
  j["re_deg"] = Stats(re);
  j["te_m"] = Stats(te);
  j["add_rel"] = Stats(add_rel);
  j["adds_rel"] = Stats(adds_rel);
  j["error_rel"] = Stats(err_rel);  // ADD-S for symmetric models, ADD otherwise
  j["time_ms"] = Stats(times);
  j["true_positives"] = total.true_positives;
  j["false_positives"] = total.false_positives;
  j["false_negatives"] = total.false_negatives;
  j["precision"] = total.precision;
  j["recall"] = total.recall;
  j["f1"] = total.f1;
  j.update(ArJson(total.bop));
  return j;
}

}  // namespace evorec::eval
