// What `evorec recognize` runs for one target, shared by the single-target command and its
// throughput mode (many targets, one database load): the arguments, a runner that keeps the
// backend and the prepared references between targets, and the result JSON.
#pragma once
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
  std::string models, method = "pso", backend = "auto", strategy = "field";
  std::vector<std::string> targets;  ///< files, or folders of clouds (throughput mode)
  std::string out;                   ///< throughput mode: one DIR/<name>.json per target
  std::string refine = "icp", json, save_aligned;
  int particles = 24, generations = 90, swarms = 4;
  double time_budget_ms = 0, translation_range = 0.1, field_voxel = 0, max_range = 0;
  double multistart_step = 30;
  double view_margin = 0.2;
  int covering = 128;
  uint64_t seed = 1;
  bool device_loop = false;
  size_t max_points = 4000, search_points = 1000;
  std::string bop;  ///< BOP CSV of the recognized object ("" = none)
  int scene_id = 0, im_id = 0;
  BopInputArgs bop_input;

  bool fpfh() const { return method == "fpfh" || method == "fpfh-prerejective"; }
};

/// What either method reports, in the caller's coordinates.
struct Outcome {
  std::string backend, device, method;
  recognize::RecognizeResult result;
};

/// Recognizes targets one after another against one database. The evolutionary methods create
/// the backend and upload every reference once, at construction.
class TargetRunner {
 public:
  /// `per_target_budget`: each Run gets --time-budget-ms of its own (throughput mode); else the
  /// budget started before construction covers the backend, the fields and the one target.
  TargetRunner(const RecognizeArgs& args, const io::ModelDatabase& db, bool per_target_budget);
  ~TargetRunner();
  /// `generation_progress`: the per-generation progress line on a terminal.
  Outcome Run(const Cloud& target, bool generation_progress = true);

 private:
  const RecognizeArgs& args_;
  const io::ModelDatabase& db_;
  bool per_target_budget_;
  std::unique_ptr<fitness::Backend> backend_;
  std::unique_ptr<recognize::Recognizer> recognizer_;
};

/// Checks every option's range and name before anything is loaded (Error kUsage, or
/// kUnavailable for a method this build lacks).
void CheckRecognizeArgs(const RecognizeArgs& args);
/// --out or several --target: many targets in one run (a --target may then be a folder).
bool ThroughputMode(const RecognizeArgs& args);
/// Throughput mode (recognize_many.cpp); returns the exit code.
int RecognizeMany(const RecognizeArgs& args);

/// Where a target came from and what loading it said, for its result JSON.
struct TargetContext {
  std::vector<std::string> warnings;  ///< the database's, the file's and the geometry checks'
  double load_ms = 0, total_ms = 0;
  nlohmann::ordered_json bop_input;  ///< input.bop, or null
};

/// The result JSON of interface.md for one recognition; Error kDataErr when no model aligned.
nlohmann::ordered_json RecognizeJson(const RecognizeArgs& args, const Outcome& outcome,
                                     const Cloud& target, const TargetContext& context);
/// The two log lines: the object, its fitness and time; the pose.
std::string RecognizeSummary(const Outcome& outcome, double total_ms);

}  // namespace evorec::cli
