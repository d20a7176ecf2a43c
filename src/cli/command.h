// How a subcommand plugs into the `evorec` binary: each cmd_*.cpp adds its CLI11 subcommand and
// returns the function that runs it (returning the exit code, or throwing evorec::Error).
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace evorec::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command AddInfoCommand(CLI::App& root);       // cmd_info.cpp
Command AddDevicesCommand(CLI::App& root);    // cmd_devices.cpp
Command AddRecognizeCommand(CLI::App& root);  // cmd_recognize.cpp
Command AddDetectCommand(CLI::App& root);     // cmd_detect.cpp
Command AddEvalCommand(CLI::App& root);       // cmd_eval.cpp
Command AddRenderCommand(CLI::App& root);     // cmd_render.cpp
Command AddBatchCommand(CLI::App& root);      // cmd_batch.cpp

}  // namespace evorec::cli
