// from-bop: the outputs are checked against every file of the frame and the model folder before
// anything is read, and are written as the other subcommands write theirs (atomically, --force).
#include "from_bop_cmd.h"

#include <filesystem>

#include "core/error.h"
#include "core/log.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "io/organized_pcd.h"
#include "io/output_plan.h"

namespace evorec::scene_tool {
namespace fs = std::filesystem;

CLI::App* AddFromBopCommand(CLI::App& app, FromBopArgs& a) {
  CLI::App* cmd =
      app.add_subcommand("from-bop", "A BOP dataset image as a scene cloud + ground truth");
  cmd->add_option("--dataset", a.frame.dataset, "BOP dataset folder (models/, test/, ...)")
      ->required();
  cmd->add_option("--split", a.frame.split, "Split folder")->capture_default_str();
  cmd->add_option("--scene-id", a.frame.scene_id, "Scene id")->required();
  cmd->add_option("--im-id", a.frame.im_id, "Image id")->required();
  cmd->add_option("--out", a.out, "Output cloud (.pcd keeps the image grid)")->required();
  cmd->add_option("--truth", a.truth, "Output ground-truth JSON")->required();
  cmd->add_flag("--force", a.force, "Overwrite existing files");
  cmd->footer(
      "The cloud is in metres in the camera frame (x right, y down, z forward), sensor origin\n"
      "(0, 0, 0); the truth lists every scene_gt.json instance (model obj_NNNNNN, model ->\n"
      "camera, metres) and the camera, so that `evorec eval` can score BOP's VSD and MSPD.\n"
      "Example:\n"
      "  evorec-scene from-bop --dataset tyol --split test --scene-id 2 --im-id 0 \\\n"
      "      --out s.pcd --truth s.json");
  return cmd;
}

void RunFromBop(const FromBopArgs& a) {
  const std::string models = (fs::path(a.frame.dataset) / "models").string();
  std::vector<std::string> inputs = io::BopFrameFiles(a.frame);
  for (const std::string& f : io::ModelDatabaseFiles(models)) inputs.push_back(f);
  io::CheckOutputPlan({{"--out", a.out, io::OutputKind::kCloud}, {"--truth", a.truth}}, inputs);
  std::error_code ec;
  for (const std::string& f : {a.out, a.truth})
    if (!a.force && fs::exists(f, ec))
      Fail(ExitCode::kCantCreate, f + ": already exists; pass --force to overwrite");
  const io::BopFrame frame = io::ReadBopFrame(a.frame);
  for (const std::string& w : frame.warnings) log::Warn(w);
  // The truth names the models folder relative to itself, as the other subcommands do.
  const fs::path m = fs::weakly_canonical(fs::absolute(models), ec);
  const fs::path t = fs::weakly_canonical(fs::absolute(a.truth), ec).parent_path();
  const fs::path rel = m.lexically_relative(t);
  const auto truth = io::BopTruth(frame, fs::path(a.out).filename().string(),
                                  rel.empty() ? m.string() : rel.generic_string());
  std::string ext = fs::path(a.out).extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".pcd") {
    io::WriteOrganizedPcd(a.out, frame.cloud, size_t(frame.width), size_t(frame.height), true);
  } else {  // other formats keep the finite points only
    Cloud finite = frame.cloud;
    DropNonFinite(finite);
    io::WriteCloud(a.out, finite, io::Format::kAuto, true);
  }
  io::WriteFileAtomic(a.truth, truth.dump(2) + "\n", true, inputs);
  log::Info("wrote " + a.out + " (" + std::to_string(truth["points"].get<size_t>()) +
            " points) and " + a.truth);
}

}  // namespace evorec::scene_tool
