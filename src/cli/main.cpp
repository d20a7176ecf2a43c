// The `evorec` binary: parses the command line, runs one subcommand, and turns every failure
// into one "error:" line and interface.md's exit code.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <new>
#include <string>

#include "cli/command.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/version.h"

using evorec::ExitCode;

namespace {

int RunCommand(std::vector<evorec::cli::Command>& commands) {
  try {
    for (auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const evorec::Error& e) {
    evorec::log::Error(e.what());
    return int(e.code());
  } catch (const std::bad_alloc&) {
    evorec::log::Error("out of host memory; try --voxel or fewer points");
    return int(ExitCode::kTempFail);
  } catch (const std::exception& e) {
    evorec::log::Error(std::string("internal: ") + e.what());
    return int(ExitCode::kSoftware);
  }
  return int(ExitCode::kUsage);
}

// Whatever went to stdout must have arrived: /dev/full, a full disk or a closed pipe (with
// SIGPIPE ignored) fail only at a flush, so every command ends with one, and a failure is 74.
int FinishStdout(int code) {
  errno = 0;
  std::cout.flush();
  const bool failed = !std::cout.good() || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (!failed) return code;
  if (code == 0 || code == int(ExitCode::kNoneFound)) {
    evorec::log::Error(std::string("stdout: write failed: ") +
                       std::strerror(errno ? errno : EIO) + "; the output is incomplete");
    return int(ExitCode::kIoErr);
  }
  return code;  // the run had already failed: its error stands
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evorec: recognize known objects in 3D scans and tell their 6-DoF pose.", "evorec"};
  app.require_subcommand(1);
  app.set_version_flag("--version", evorec::kVersion);
  bool quiet = false;
  int verbose = 0;
  app.add_flag("-q,--quiet", quiet, "Only errors on stderr");
  app.add_flag("-v,--verbose", verbose, "More detail on stderr (repeat for more)");
  app.footer(
      "Examples:\n"
      "  evorec recognize --models scenes/models --target scenes/target.pcd\n"
      "  evorec detect --models scenes/models --scene scan.pcd --save-labels labels.ply\n"
      "  evorec render --scene scan.pcd --result result.json --png result.png\n"
      "  evorec batch --manifest scans.jsonl --out results --models scenes/models\n"
      "  evorec info scan.pcd\n  evorec devices");

  std::vector<evorec::cli::Command> commands = {
      evorec::cli::AddRecognizeCommand(app), evorec::cli::AddDetectCommand(app),
      evorec::cli::AddEvalCommand(app),      evorec::cli::AddInfoCommand(app),
      evorec::cli::AddDevicesCommand(app),   evorec::cli::AddRenderCommand(app),
      evorec::cli::AddBatchCommand(app)};
  CLI::App* version = app.add_subcommand("version", "Print the version");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    evorec::log::Error(std::string(e.what()) + " (see evorec --help)");
    return int(ExitCode::kUsage);
  }
  evorec::log::SetLevel(quiet ? evorec::log::Level::kQuiet
                        : verbose ? evorec::log::Level::kDebug
                                  : evorec::log::Level::kInfo);
  evorec::InstallInterruptHandlers();

  if (version->parsed()) {
    std::cout << "evorec " << evorec::kVersion << "\n";
    return 0;
  }
  return FinishStdout(RunCommand(commands));
}
