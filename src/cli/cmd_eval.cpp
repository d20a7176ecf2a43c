// `evorec eval`: a result JSON against ground truth (per-object errors and success, scene
// precision/recall/F1), `--summary` over many pairs, and an optional BOP CSV export.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include "cli/command.h"
#include "core/error.h"
#include "core/log.h"
#include "eval/bop.h"
#include "eval/eval.h"
#include "io/atomic_file.h"
#include "io/model_db.h"
#include "io/output_plan.h"

namespace evorec::cli {
namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  std::vector<std::string> truths, results;
  std::string models, json, bop;
  bool summary = false;
  double min_visible = 0.0, threshold = 0.1;
  int scene_id = -1, im_id = -1;  // -1: the truth's bop ids, else 0
};

std::vector<std::string> JsonFiles(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// (truth, result) pairs: equal-length lists, or a truth folder whose X.json (or X_truth.json)
// pairs with X.json (or X_result.json) in the result folder.
std::vector<std::pair<std::string, std::string>> Pairs(const EvalArgs& a) {
  std::error_code ec;
  std::vector<std::pair<std::string, std::string>> pairs;
  if (a.truths.size() == 1 && fs::is_directory(a.truths[0], ec)) {
    if (a.results.size() != 1 || !fs::is_directory(a.results[0], ec))
      Fail(ExitCode::kUsage, "--truth is a folder: --result must be one folder too");
    for (const std::string& t : JsonFiles(a.truths[0])) {
      const std::string name = fs::path(t).filename().string();
      std::string alt = name;
      const size_t at = alt.rfind("truth");
      if (at != std::string::npos) alt.replace(at, 5, "result");
      const fs::path r1 = fs::path(a.results[0]) / name, r2 = fs::path(a.results[0]) / alt;
      if (fs::exists(r1, ec) && !fs::equivalent(r1, t, ec))
        pairs.emplace_back(t, r1.string());
      else if (fs::exists(r2, ec))
        pairs.emplace_back(t, r2.string());
      else
        Fail(ExitCode::kNoInput, t + ": no result " + r1.string() + " or " + r2.string());
    }
    if (pairs.empty()) Fail(ExitCode::kNoInput, a.truths[0] + ": no .json ground-truth files in the folder");
    return pairs;
  }
  if (a.truths.size() != a.results.size())
    Fail(ExitCode::kUsage, "--truth has " + std::to_string(a.truths.size()) + " files and --result " +
                               std::to_string(a.results.size()) + ": give them in matching order");
  for (size_t i = 0; i < a.truths.size(); ++i) pairs.emplace_back(a.truths[i], a.results[i]);
  return pairs;
}

std::string ModelsFolder(const EvalArgs& a, const eval::Truth& truth) {
  if (!a.models.empty()) return a.models;
  if (truth.models.empty())
    Fail(ExitCode::kUsage, truth.path + " names no \"models\" folder: pass --models DIR");
  const fs::path m(truth.models);
  return m.is_absolute() ? m.string() : (fs::path(truth.path).parent_path() / m).string();
}

void Report(const eval::SceneEval& s) {
  for (const auto& e : s.objects) {
    char line[256];
    if (!e.detected_model) {
      std::snprintf(line, sizeof line, "%s #%zu: not detected", e.model.c_str(), e.instance);
    } else {
      std::snprintf(line, sizeof line, "%s #%zu: %s (as %s, RE %.2f deg, TE %.2f mm, %s %.4f d)",
                    e.model.c_str(), e.instance, e.success ? "success" : "failure",
                    e.detected_model->c_str(), e.re_deg, e.te_m * 1000.0, e.symmetric ? "ADD-S" : "ADD",
                    e.symmetric ? e.adds_rel : e.add_rel);
      if (e.ambiguous)
        std::snprintf(line + std::strlen(line), sizeof line - std::strlen(line), "; ambiguous: %s",
                      e.ambiguity_aware_success ? "success counting its alternatives"
                                                : "no alternative within");
    }
    log::Info(line);
  }
  char line[160];
  std::snprintf(line, sizeof line, "TP %zu FP %zu FN %zu: precision %.3f recall %.3f F1 %.3f",
                s.true_positives, s.false_positives, s.false_negatives, s.precision, s.recall, s.f1);
  log::Info(line);
}

int Run(const EvalArgs& a) {
  if (!(a.min_visible >= 0.0 && a.min_visible <= 1.0))
    Fail(ExitCode::kUsage, "--min-visible " + std::to_string(a.min_visible) + ": expected a fraction in [0, 1]");
  if (!(a.threshold > 0.0 && a.threshold <= 10.0))
    Fail(ExitCode::kUsage, "--threshold " + std::to_string(a.threshold) + ": expected a fraction of the diameter in (0, 10]");
  if (a.scene_id < -1 || a.im_id < -1)
    Fail(ExitCode::kUsage, "--scene-id / --im-id: expected BOP ids >= 0");
  const auto pairs = Pairs(a);
  if (pairs.size() > 1 && !a.summary)
    Fail(ExitCode::kUsage, std::to_string(pairs.size()) + " (truth, result) pairs: add --summary");
  if (!a.bop.empty() && pairs.size() != 1) Fail(ExitCode::kUsage, "--bop exports one result: give one pair");
  eval::EvalOptions options;
  options.min_visible = a.min_visible;
  options.threshold = a.threshold;
  // The truths and results first (small), so every output is checked against every input,
  // the model files included, before any model is loaded.
  std::vector<eval::Truth> truths;
  std::vector<eval::Result> results;
  std::vector<std::string> inputs, folders;
  for (const auto& [truth_path, result_path] : pairs) {
    truths.push_back(eval::ReadTruth(truth_path));
    results.push_back(eval::ReadResult(result_path));
    inputs.insert(inputs.end(), {truth_path, result_path});
    if (!truths.back().cloud.empty()) inputs.push_back(truths.back().cloud);
    folders.push_back(ModelsFolder(a, truths.back()));
    if (std::find(folders.begin(), folders.end() - 1, folders.back()) == folders.end() - 1)
      for (const std::string& f : io::ModelDatabaseFiles(folders.back())) inputs.push_back(f);
  }
  io::CheckOutputPlan({{"--json", a.json.empty() ? "-" : a.json}, {"--bop", a.bop}}, inputs);
  std::map<std::string, std::unique_ptr<eval::ModelMap>> cache;
  std::vector<eval::SceneEval> evals;
  std::vector<std::string> bop_names;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const eval::Truth& truth = truths[k];
    const eval::Result& result = results[k];
    const std::string& folder = folders[k];
    auto& models = cache[folder];
    if (!models) models = std::make_unique<eval::ModelMap>(eval::LoadEvalModels(folder));
    evals.push_back(eval::Evaluate(truth, result, *models, options));
    if (pairs.size() == 1) Report(evals.back());
    if (!a.bop.empty()) {
      for (const auto& [name, m] : *models) bop_names.push_back(name);
      auto ids = eval::BopObjectIds(bop_names);
      for (const auto& [name, m] : *models)  // a BOP database keeps models_info.json's ids
        if (m.bop_obj_id > 0) ids[name] = m.bop_obj_id;
      const int scene_id = a.scene_id >= 0 ? a.scene_id : std::max(truth.bop_scene_id, 0);
      const int im_id = a.im_id >= 0 ? a.im_id : std::max(truth.bop_im_id, 0);
      const auto rows = eval::BopRows(result, scene_id, im_id, ids);
      io::WriteFileAtomic(a.bop, eval::BopCsv(rows), true, inputs);
    }
  }
  nlohmann::ordered_json out;
  if (a.summary) {
    out["summary"] = eval::Summarize(evals);
    out["pairs"] = nlohmann::ordered_json::array();
    for (const auto& s : evals) out["pairs"].push_back(eval::ToJson(s));
    const auto& sum = out["summary"];
    char line[200];
    std::snprintf(line, sizeof line,
                  "%zu pairs, %zu objects: success rate %.3f (ambiguity-aware %.3f), F1 %.3f",
                  evals.size(), sum["objects"].get<size_t>(), sum["success_rate"].get<double>(),
                  sum["ambiguity_aware_success_rate"].get<double>(), sum["f1"].get<double>());
    log::Info(line);
  } else {
    out = eval::ToJson(evals[0]);
  }
  const std::string text = out.dump(2) + "\n";
  if (a.json.empty() || a.json == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
  } else {
    io::WriteFileAtomic(a.json, text, true, inputs);
  }
  return 0;
}

}  // namespace

Command AddEvalCommand(CLI::App& root) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* app = root.add_subcommand("eval", "Score a result JSON against ground truth");
  app->add_option("--truth", args->truths, "Ground-truth JSON file(s), or one folder")->required();
  app->add_option("--result", args->results, "Result JSON file(s) in the same order, or one folder")->required();
  app->add_option("--models", args->models,
                  "Model database folder (default: the truth's \"models\" field, relative to the truth file)");
  app->add_option("--json", args->json, "Write the evaluation JSON here (default stdout)");
  app->add_flag("--summary", args->summary, "Aggregate over all pairs: mean, median, success rate, P/R/F1");
  app->add_option("--min-visible", args->min_visible,
                  "Instances with a smaller visible_fraction are not required (neither FN nor FP)")
      ->capture_default_str();
  app->add_option("--threshold", args->threshold, "Success when ADD(-S) < threshold * diameter")
      ->capture_default_str();
  app->add_option("--bop", args->bop, "Also export the result's detections as BOP CSV (obj_id: 1.. in name order)");
  app->add_option("--scene-id", args->scene_id, "BOP scene_id (default: the truth's bop.scene_id, else 0)");
  app->add_option("--im-id", args->im_id, "BOP im_id (default: the truth's bop.im_id, else 0)");
  app->footer(
      "Success: the correct model and ADD (ADD-S for symmetric models) < 0.1 x diameter.\n"
      "Ambiguity-aware success: that, or a recognize answer flagged \"ambiguous\" one of whose\n"
      "\"alternatives\" passes the same test. AR (BOP) = mean of AR_VSD, AR_MSSD, AR_MSPD; a "
      "generated\n"
      "target (evorec-scene target) is seen by Linemod's 640x480 camera from the generator's "
      "sensor\n"
      "(the --sensor view, the ray cut's view, else noise_origin towards the cloud's centroid), "
      "its\n"
      "depth image made of its points and the ray cut's board (the cloud file must be beside the "
      "truth).\n"
      "Examples:\n"
      "  evorec eval --truth scenes/target_truth.json --result r.json\n"
      "  evorec eval --summary --truth runs/truth --result runs/results --json summary.json");
  return {app, [args] { return Run(*args); }};
}

}  // namespace evorec::cli
