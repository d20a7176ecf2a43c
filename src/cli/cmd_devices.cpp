// `evorec devices`: the backends and devices found, and which one `--backend auto` picks.
#include <iostream>

#include "cli/command.h"
#include "fitness/backend.h"

namespace evorec::cli {

Command AddDevicesCommand(CLI::App& root) {
  CLI::App* app = root.add_subcommand("devices", "List CUDA GPUs, OpenCL devices and CPU threads");
  app->footer("Example:\n  evorec devices");
  return {app, [] {
            std::string pick;
            for (const fitness::DeviceInfo& d : fitness::ListDevices(&pick))
              std::cout << d.backend << ": " << d.name
                        << (d.detail.empty() ? "" : " (" + d.detail + ")") << "\n";
            std::cout << "auto: " << pick << "\n";
            return 0;
          }};
}

}  // namespace evorec::cli
