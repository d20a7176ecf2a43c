// `recognize` without its files: the options (the CLI's flags), their checks, and one run on a
// loaded database and target that builds the result JSON. The `evorec recognize` command and the
// Python package (src/python) share it, so both take the same options and give the same JSON.
#pragma once
#include <CLI/CLI.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/bop_input.h"
#include "core/cloud.h"
#include "fitness/backend.h"
#include "io/model_db.h"
#include "recognize/recognizer.h"

namespace evorec::cli {

struct RecognizeArgs {
  std::string models, target, method = "pso", backend = "auto", strategy = "field";
  std::vector<std::string> targets;  ///< every --target (throughput mode: files or folders)
  std::string out;                   ///< throughput mode: one DIR/<name>.json per target
  std::string refine = "icp", json, save_aligned;
  int particles = 24, generations = 90, swarms = 4;
  double time_budget_ms = 0, translation_range = 0.1, field_voxel = 0, max_range = 0;
  double multistart_step = 30;
  double view_margin = 0.2;
  int covering = 128;
  // The CPU path's defaults (issue 18): 64 field samples per model, 500 target points for the
  // search and 2000 for the exact ranking and ICP took half the CPU of 128 / 1000 / 4000 at the
  // same success on the issue-6 targets (docs/results/recognize-cpu.md).
  int field_samples = 64;
  int threads = 0;  ///< CPU threads (0 = all cores); the result does not depend on it
  uint64_t seed = 1;
  bool device_loop = false;
  std::string refine_on = "auto";  ///< where the multi-start's grid ICP runs: auto | host | device
  size_t max_points = 4000, target_points = 2000, search_points = 500;
  std::string bop;  ///< BOP CSV of the recognized object ("" = none)
  int scene_id = 0, im_id = 0;
  BopInputArgs bop_input;
};

/// Every `evorec recognize` option, bound to `args`.
void AddRecognizeOptions(CLI::App* app, RecognizeArgs* args);
/// The checks that need no file: ranges, names, search sizes (Error kUsage / kUnavailable).
void CheckRecognizeArgs(const RecognizeArgs& args);

/// A finished recognition: what ran, the result, and its JSON (interface.md) without input.bop.
struct RecognizeRun {
  std::string backend, device, method;
  recognize::RecognizeResult result;
  nlohmann::ordered_json json;
};

/// Recognizes targets one after another among `db`'s models: the evolutionary methods create
/// the backend and prepare every reference (fields) once, at construction. `args` and `db`
/// must outlive it.
class RecognizeSession {
 public:
  /// `per_target_budget`: each Run gets --time-budget-ms of its own (throughput mode); else the
  /// budget starts now and also covers the backend and the fields (one target).
  RecognizeSession(const RecognizeArgs& args, const io::ModelDatabase& db, bool per_target_budget);
  ~RecognizeSession();
  /// One recognition, as RunRecognize; `name` is the target in messages; `generation_progress`:
  /// the per-generation line on a terminal.
  RecognizeRun Run(const Cloud& target, const std::string& name,
                   const std::vector<std::string>& input_warnings,
                   std::chrono::steady_clock::time_point t_start, double load_ms,
                   bool generation_progress = true);
  /// Whether the searches run on the device, where SearchAhead batches them.
  bool Batches() const;
  /// The searches of these targets in one device batch (recognize::Recognizer::SearchAhead):
  /// their Run calls then take them from it.
  void SearchAhead(const std::vector<const Cloud*>& targets);

 private:
  const RecognizeArgs& args_;
  const io::ModelDatabase& db_;
  bool per_target_budget_;
  std::unique_ptr<fitness::Backend> backend_;
  std::unique_ptr<recognize::Recognizer> recognizer_;
};

/// --out or several --target: many targets in one run (a --target may then be a folder).
bool ThroughputMode(const RecognizeArgs& args);
/// Throughput mode (recognize_many.cpp): every target of args.targets through one session,
/// DIR/<name>.json each; returns the exit code.
int RecognizeMany(const RecognizeArgs& args);

/// Recognizes `target` among `db`'s models. `input_warnings` are the reader's; `args.models`
/// names the database in the JSON and `args.target` the target in messages. Error kDataErr when
/// no model could be aligned.
RecognizeRun RunRecognize(const RecognizeArgs& args, const io::ModelDatabase& db,
                          const Cloud& target, const std::vector<std::string>& input_warnings,
                          std::chrono::steady_clock::time_point t_start, double load_ms);

}  // namespace evorec::cli
