// `evorec detect`: every known object, every instance, in a cluttered scan (src/detect).
// The options, the run and the JSON are detect_run.cpp's (shared with the Python package); this
// adds the files: reading the scene and the database, and writing the outputs.
#include <chrono>
#include <sstream>

#include "cli/bop_input.h"
#include "cli/command.h"
#include "cli/detect_run.h"
#include "cli/result_json.h"
#include "core/deadline.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "detect/labels.h"
#include "eval/bop.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "io/output_plan.h"

namespace evorec::cli {
namespace {

// BOP's obj_id: the id models_info.json gives, else the model's place in the database (1..n).
std::string BopCsv(const detect::DetectResult& r, const io::ModelDatabase& db, int scene_id,
                   int im_id) {
  std::vector<eval::BopRow> rows;
  for (const detect::Detection& d : r.detections) {
    const io::Model& m = db.models[size_t(d.model_index)];
    rows.push_back({scene_id, im_id, m.bop_obj_id > 0 ? m.bop_obj_id : d.model_index + 1, d.score,
                    d.pose, r.timing.total / 1000.0});
  }
  return eval::BopCsv(rows);
}

int Run(DetectArgs a, const CLI::App& app) {
  const auto t_start = std::chrono::steady_clock::now();
  CheckSceneSource(a.bop_input, a.scene, &a.models);
  const bool from_bop = !a.bop_input.dataset.empty();
  if (from_bop) {
    a.scene_id = a.bop_input.scene_id;
    a.im_id = a.bop_input.im_id;
  }
  DetectSetup setup = MakeDetectSetup(a, app);
  // Every output checked before anything is loaded: a bad --bop fails now, not after the search.
  std::vector<std::string> inputs = io::ModelDatabaseFiles(a.models);
  if (from_bop) {
    for (const std::string& f : io::BopFrameFiles(FrameId(a.bop_input))) inputs.push_back(f);
  } else {
    inputs.push_back(a.scene);
  }
  io::CheckOutputPlan({{"--json", a.json.empty() ? "-" : a.json},
                       {"--bop", a.bop},
                       {"--save-labels", a.save_labels, io::OutputKind::kPly}},
                      inputs);

  const io::ModelDatabase db = io::LoadModelDatabase(a.models);
  io::FileInfo info;
  io::BopFrame frame;
  if (from_bop) {
    frame = io::ReadBopFrame(FrameId(a.bop_input));
    info.warnings = frame.warnings;
  }
  const Cloud scene = from_bop ? std::move(frame.cloud) : io::ReadCloud(a.scene, &info);
  // An organized scan (a PCD's width x height, a BOP depth image) keeps its image grid for the
  // scene stage's depth-camera filters.
  const size_t width = from_bop ? size_t(frame.width) : info.width;
  const size_t height = from_bop ? size_t(frame.height) : info.height;
  if (detect::IsImageGrid(width, height, scene.size()))
    setup.opt.scene.image_width = width, setup.opt.scene.image_height = height;
  const double load_ms = MsSince(t_start);
  if (Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }
  DetectRun run = RunDetect(a, setup, db, scene, info.warnings, t_start, load_ms);
  const detect::DetectResult& r = run.result;
  if (r.status == optim::Status::kInterrupted || Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }
  nlohmann::json& out = run.json;
  if (from_bop)
    out["input"]["bop"] = {{"dataset", a.bop_input.dataset}, {"split", a.bop_input.split},
                           {"scene_id", a.scene_id}, {"im_id", a.im_id}, {"depth", frame.depth_path}};
  for (const auto& w : out["warnings"]) log::Warn(w.get<std::string>());

  std::ostringstream summary;
  summary << "detected " << r.detections.size() << " instance(s) in " << MsSince(t_start) << " ms on "
          << run.backend;
  for (const auto& d : r.detections) summary << "\n  " << log::Printable(d.model) << " score " << d.score;
  log::Info(summary.str());
  if (!a.save_labels.empty()) io::WriteFileAtomic(a.save_labels, detect::LabelsPly(r, db), true, inputs);
  if (!a.bop.empty()) io::WriteFileAtomic(a.bop, BopCsv(r, db, a.scene_id, a.im_id), true, inputs);
  EmitResult(out, a.json, inputs);
  if (a.fail_if_none && r.detections.empty()) return int(ExitCode::kNoneFound);
  return 0;
}

}  // namespace

Command AddDetectCommand(CLI::App& root) {
  auto args = std::make_shared<DetectArgs>();
  CLI::App* app = root.add_subcommand("detect", "Find every known object, every instance, in a cluttered scan");
  AddDetectOptions(app, args.get());
  app->footer(
      "Examples:\n"
      "  evorec detect --models scenes/models --scene scan.pcd --remove-plane\n"
      "  evorec detect --models db --scene scan.ply --voxel 0.003 --max-instances 10 --json out.json\n"
      "  evorec detect --models db --scene scan.pcd --save-labels labels.ply --bop result.csv\n"
      "  evorec detect --bop-dataset tyol --split test --scene-id 2 --im-id 0 --bop r.csv");
  CLI::App* self = app;
  return {app, [args, self] { return Run(*args, *self); }};
}

}  // namespace evorec::cli

