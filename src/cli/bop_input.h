// `--bop-dataset DIR --split S --scene-id N --im-id M`: a BOP image as the scene of `detect` or
// the target of `recognize` (instead of --scene / --target), with the dataset's models folder
// as the default --models.
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "io/bop_dataset.h"

namespace evorec::cli {

struct BopInputArgs {
  std::string dataset;  ///< "" = not used
  std::string split = "test";
  int scene_id = -1, im_id = -1;
};

/// Adds the four options to `app`.
void AddBopInputOptions(CLI::App* app, BopInputArgs* args);
/// Error kUsage unless exactly one of `scene` (option `scene_option`) and --bop-dataset is
/// given and, with --bop-dataset, --scene-id and --im-id are too; fills *models with
/// DIR/models when empty (and requires --models otherwise).
void CheckSceneSource(const BopInputArgs& args, const std::string& scene, std::string* models,
                      const std::string& scene_option = "--scene");
/// The frame the options name.
io::BopFrameId FrameId(const BopInputArgs& args);

}  // namespace evorec::cli
