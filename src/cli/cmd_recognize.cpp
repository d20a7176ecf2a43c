// `evorec recognize`: which model is the target, and in which pose (the paper's recognizer).
// The options, the run and the JSON are recognize_run.cpp's (shared with the Python package);
// this adds the files: reading the target and the database, and writing the outputs.
#include <chrono>
#include <cmath>
#include <sstream>

#include "cli/bop_input.h"
#include "cli/command.h"
#include "cli/recognize_run.h"
#include "cli/result_json.h"
#include "core/deadline.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "eval/bop.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "io/output_plan.h"

namespace evorec::cli {
namespace {

int Run(RecognizeArgs a) {
  const auto t_start = std::chrono::steady_clock::now();
  if (ThroughputMode(a)) {
    CheckRecognizeArgs(a);
    return RecognizeMany(a);
  }
  if (!a.targets.empty()) a.target = a.targets.front();
  CheckSceneSource(a.bop_input, a.target, &a.models, "--target");
  const bool from_bop = !a.bop_input.dataset.empty();
  if (from_bop) {
    a.scene_id = a.bop_input.scene_id;
    a.im_id = a.bop_input.im_id;
    a.target = io::BopSceneDir(FrameId(a.bop_input));  // for messages
  }
  CheckRecognizeArgs(a);

  // Every output checked before anything is loaded: a bad --json fails now, not after the search.
  std::vector<std::string> inputs = io::ModelDatabaseFiles(a.models);
  if (from_bop) {
    for (const std::string& f : io::BopFrameFiles(FrameId(a.bop_input))) inputs.push_back(f);
  } else {
    inputs.push_back(a.target);
  }
  io::CheckOutputPlan({{"--json", a.json.empty() ? "-" : a.json},
                       {"--save-aligned", a.save_aligned, io::OutputKind::kCloud},
                       {"--bop", a.bop}},
                      inputs);

  const io::ModelDatabase db = io::LoadModelDatabase(a.models);
  io::FileInfo info;
  io::BopFrame frame;
  if (from_bop) {
    frame = io::ReadBopFrame(FrameId(a.bop_input));
    info.warnings = frame.warnings;
  }
  const Cloud target = from_bop ? std::move(frame.cloud) : io::ReadCloud(a.target, &info);
  const double load_ms = MsSince(t_start);
  RecognizeRun run = RunRecognize(a, db, target, info.warnings, t_start, load_ms);
  const recognize::RecognizeResult& r = run.result;
  nlohmann::ordered_json& out = run.json;
  if (from_bop)
    out["input"]["bop"] = {{"dataset", a.bop_input.dataset}, {"split", a.bop_input.split},
                           {"scene_id", a.scene_id}, {"im_id", a.im_id}, {"depth", frame.depth_path}};

  for (const auto& w : out["warnings"]) log::Warn(w.get<std::string>());

  if (r.status == optim::Status::kInterrupted || Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }
  const recognize::Candidate& best = r.candidates.front();
  std::ostringstream summary;
  summary << "recognized " << log::Printable(best.model) << " (fitness " << best.fitness << " m^2, rmse "
          << best.rmse * 1000 << " mm, margin " << r.margin() << ") in " << MsSince(t_start)
          << " ms on " << run.backend << (r.status == optim::Status::kTimeout ? " (timeout)" : "");
  const Eigen::AngleAxisd aa(best.pose.R);
  summary << "\npose: t = (" << best.pose.t.x() << ", " << best.pose.t.y() << ", "
          << best.pose.t.z() << ") m, R = " << aa.angle() * 180.0 / M_PI << " deg about ("
          << aa.axis().x() << ", " << aa.axis().y() << ", " << aa.axis().z() << ")";
  log::Info(summary.str());
  if (!a.save_aligned.empty()) {
    const io::Model& m = db.models[size_t(best.model_index)];
    std::vector<Eigen::Vector3d> posed(m.cloud.size());  // in double: far scenes stay exact
    for (size_t i = 0; i < m.cloud.size(); ++i) posed[i] = best.pose * Absolute(m.cloud, i);
    io::WriteCloud(a.save_aligned, FromAbsolute(posed));
  }
  if (!a.bop.empty()) {  // one row: the recognized object (BOP's obj_id when the database has it)
    const io::Model& m = db.models[size_t(best.model_index)];
    const eval::BopRow row{a.scene_id, a.im_id, m.bop_obj_id > 0 ? m.bop_obj_id : best.model_index + 1,
                           best.score, best.pose, out["timing_ms"]["total"].get<double>() / 1000.0};
    io::WriteFileAtomic(a.bop, eval::BopCsv({row}), true, inputs);
  }
  EmitResult(out, a.json, inputs);
  return 0;
}


}  // namespace

Command AddRecognizeCommand(CLI::App& root) {
  auto args = std::make_shared<RecognizeArgs>();
  CLI::App* app = root.add_subcommand("recognize", "Recognize a single object and its pose");
  AddRecognizeOptions(app, args.get());
  app->footer(
      "Examples:\n"
      "  evorec recognize --models scenes/models --target scenes/target.pcd\n"
      "  evorec recognize --models db --target scan.ply --method de --swarms 4 --json out.json\n"
      "  evorec recognize --models db --target scans/ --out results/");
  return {app, [args] { return Run(*args); }};
}

}  // namespace evorec::cli
