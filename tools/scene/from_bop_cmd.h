// The `evorec-scene from-bop` subcommand: a BOP image converted to evorec's scene (an organized
// PCD in metres, camera at the origin) and ground-truth JSON.
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "io/bop_dataset.h"

namespace evorec::scene_tool {

struct FromBopArgs {
  io::BopFrameId frame;
  std::string out, truth;
  bool force = false;
};

/// Adds `from-bop` to app.
CLI::App* AddFromBopCommand(CLI::App& app, FromBopArgs& args);
/// Converts; Error as ReadBopFrame, kCantCreate/kUsage for the outputs (checked first).
void RunFromBop(const FromBopArgs& args);

}  // namespace evorec::scene_tool
