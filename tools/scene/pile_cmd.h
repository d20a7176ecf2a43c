// The `evorec-scene pile` subcommand's options (main.cpp runs it).
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "scene/pile.h"

namespace evorec::scene_tool {

struct PileArgs {
  scene::PileOptions options;
  std::string sensor = "depth-camera";
  std::vector<double> elevation{15.0, 45.0};  ///< degrees, MIN MAX
};

/// Adds `pile` to app; the shared --models/--out/--truth/--force land in the given strings.
CLI::App* AddPileCommand(CLI::App& app, PileArgs& args, std::string& models, std::string& out,
                         std::string& truth, bool& force);
/// args.options with the sensor applied.
scene::PileOptions PileOptionsOf(const PileArgs& args);

}  // namespace evorec::scene_tool
