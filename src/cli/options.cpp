#include "cli/options.h"

namespace evorec::cli {

fitness::BackendKind ParseBackend(const std::string& name) {
  if (name == "auto") return fitness::BackendKind::kAuto;
  if (name == "cpu") return fitness::BackendKind::kCpu;
  if (name == "opencl") return fitness::BackendKind::kOpenCL;
  if (name == "cuda") return fitness::BackendKind::kCuda;
  Fail(ExitCode::kUsage, "--backend '" + name + "' is unknown: expected auto, cuda, opencl or cpu");
}

fitness::Strategy ParseStrategy(const std::string& name) {
  if (name == "field") return fitness::Strategy::kField;
  if (name == "exact") return fitness::Strategy::kExact;
  Fail(ExitCode::kUsage, "--strategy '" + name + "' is unknown: expected field or exact");
}

}  // namespace evorec::cli
