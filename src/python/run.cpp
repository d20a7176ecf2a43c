// recognize() and detect(): the CLI's options and runs (cli/recognize_run.h, cli/detect_run.h)
// on a database and a cloud already in memory, the GIL released while they run.
#include <chrono>
#include <mutex>

#include "cli/detect_run.h"
#include "cli/recognize_run.h"
#include "python/bindings.h"

namespace evorec::python {
namespace {

// One run at a time per process: a run's time budget is process-wide (SetRunDeadline), and the
// backends' caches are not meant to be shared between concurrent runs. Taken after the GIL is
// released, so other Python threads go on while a run waits or works.
std::mutex& RunMutex() {
  static std::mutex m;
  return m;
}

const std::vector<std::string> kRecognizeFiles = {
    "models",    "target",      "out",   "json",     "save_aligned", "bop",
    "bop_scene_id", "bop_im_id", "bop_dataset", "split", "scene_id", "im_id"};
const std::vector<std::string> kDetectFiles = {"models", "scene",        "json",      "save_labels",
                                               "bop",    "bop_scene_id", "bop_im_id", "bop_dataset",
                                               "split",  "scene_id",     "im_id"};

}  // namespace

std::string RecognizeJson(const Database& db, const PyCloud& target, const py::dict& options) {
  cli::RecognizeArgs args;
  CLI::App app("recognize");
  cli::AddRecognizeOptions(&app, &args);
  ParseOptions(&app, options, "recognize", kRecognizeFiles);
  args.models = db->folder;
  args.target = target.name;
  py::gil_scoped_release release;
  const std::lock_guard<std::mutex> lock(RunMutex());
  cli::CheckRecognizeArgs(args);
  const cli::RecognizeRun run = cli::RunRecognize(args, *db, target.cloud, target.warnings,
                                                  std::chrono::steady_clock::now(), 0.0);
  return run.json.dump(2) + "\n";  // as the CLI writes it
}

std::string DetectJson(const Database& db, const PyCloud& scene, const py::dict& options) {
  cli::DetectArgs args;
  CLI::App app("detect");
  cli::AddDetectOptions(&app, &args);
  ParseOptions(&app, options, "detect", kDetectFiles);
  args.models = db->folder;
  args.scene = scene.name;
  py::gil_scoped_release release;
  const std::lock_guard<std::mutex> lock(RunMutex());
  cli::DetectSetup setup = cli::MakeDetectSetup(args, app);
  // The grid that `evorec detect` reads from an organized PCD's header (cmd_detect.cpp).
  setup.opt.scene.image_width = scene.width, setup.opt.scene.image_height = scene.height;
  const cli::DetectRun run = cli::RunDetect(args, setup, *db, scene.cloud, scene.warnings,
                                            std::chrono::steady_clock::now(), 0.0);
  return run.json.dump(2) + "\n";  // as the CLI writes it
}

}  // namespace evorec::python
