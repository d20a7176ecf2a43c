// The BOP input options shared by the commands that read a scene.
#include "cli/bop_input.h"

#include <filesystem>

#include "core/error.h"

namespace evorec::cli {

void AddBopInputOptions(CLI::App* app, BopInputArgs* args) {
  app->add_option("--bop-dataset", args->dataset,
                  "Read the scene from a BOP dataset folder (depth PNG + scene_camera.json) "
                  "instead of --scene");
  app->add_option("--split", args->split, "BOP split folder (test, val, test_primesense, ...)")
      ->capture_default_str();
  app->add_option("--scene-id", args->scene_id, "BOP scene id (with --bop-dataset)");
  app->add_option("--im-id", args->im_id, "BOP image id (with --bop-dataset)");
}

void CheckSceneSource(const BopInputArgs& args, const std::string& scene, std::string* models,
                      const std::string& scene_option) {
  if (scene.empty() == args.dataset.empty())
    Fail(ExitCode::kUsage, scene.empty()
                               ? "no input: give " + scene_option + " FILE or --bop-dataset DIR"
                               : scene_option + " and --bop-dataset both given: give one");
  if (args.dataset.empty()) {
    if (args.scene_id != -1 || args.im_id != -1)
      Fail(ExitCode::kUsage, "--scene-id and --im-id need --bop-dataset");
    if (models->empty()) Fail(ExitCode::kUsage, "--models is required");
    return;
  }
  if (args.scene_id < 0 || args.im_id < 0)
    Fail(ExitCode::kUsage, "--bop-dataset needs --scene-id N and --im-id M (ids >= 0)");
  if (models->empty()) *models = (std::filesystem::path(args.dataset) / "models").string();
}

io::BopFrameId FrameId(const BopInputArgs& args) {
  return {args.dataset, args.split, args.scene_id, args.im_id};
}

}  // namespace evorec::cli
