// Engine selection: auto prefers CUDA, then OpenCL; a kind asked for by name must be there.
#include "core/error.h"
#include "resident/engines.h"

namespace evorec::resident {

bool EngineAvailable(DeviceKind kind, std::string* why) {
  std::string reasons;
  if (kind != DeviceKind::kOpenCL) {
#ifdef EVOREC_HAVE_CUDA
    std::string w;
    if (CudaAvailable(&w)) return true;
    reasons += "cuda: " + w;
#else
    reasons += "cuda: not built";
#endif
  }
  if (kind != DeviceKind::kCuda) {
#ifdef EVOREC_HAVE_OPENCL
    std::string w;
    if (OpenClAvailable(&w)) return true;
    reasons += std::string(reasons.empty() ? "" : "; ") + "opencl: " + w;
#else
    reasons += std::string(reasons.empty() ? "" : "; ") + "opencl: not built";
#endif
  }
  if (why) *why = reasons;
  return false;
}

std::unique_ptr<Engine> CreateEngine(const EngineOptions& options, std::string* note) {
  std::string why;
  if (!EngineAvailable(options.kind, &why)) {
    Fail(ExitCode::kUnavailable, "device loop unavailable (" + why + "); hint: use the host loop");
  }
  std::unique_ptr<Engine> engine;
#ifdef EVOREC_HAVE_CUDA
  if (options.kind != DeviceKind::kOpenCL && CudaAvailable(nullptr)) engine = CreateCudaEngine(options);
#endif
#ifdef EVOREC_HAVE_OPENCL
  if (!engine) engine = CreateOpenClEngine(options);
#endif
  if (!engine) Fail(ExitCode::kUnavailable, "device loop unavailable: " + why);
  if (note) *note = "device loop: " + engine->name() + " on " + engine->device();
  return engine;
}

#ifndef EVOREC_HAVE_CUDA
Ceilings MeasureCudaCeilings(int) {
  Fail(ExitCode::kUnavailable, "ceilings: this build has no CUDA support");
}
#endif

}  // namespace evorec::resident
