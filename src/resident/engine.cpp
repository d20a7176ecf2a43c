// Engine selection: an engine runs on a backend of its API (the backend's kind picks it); a
// stand-alone engine first makes that backend: auto prefers CUDA, then OpenCL.
#include "core/error.h"
#include "fitness/backends.h"
#include "resident/engines.h"

namespace evorec::resident {
namespace {

std::unique_ptr<Engine> Over(fitness::Backend& backend, const EngineOptions& options,
                             std::unique_ptr<fitness::Backend> owned) {
  switch (backend.kind()) {
#ifdef EVOREC_HAVE_CUDA
    case DeviceKind::kCuda:
      return CreateCudaEngine(options, backend, std::move(owned));
#endif
#ifdef EVOREC_HAVE_OPENCL
    case DeviceKind::kOpenCL:
      return CreateOpenClEngine(options, backend, std::move(owned));
#endif
    default:
      break;
  }
  Fail(ExitCode::kUnavailable,
       "device loop unavailable on the " + backend.name() +
           " backend (it needs a cuda or opencl one); hint: use the host loop");
}

/// Whether `kind` (cuda or opencl) has a device; `why` gets the reason when not.
bool Available(DeviceKind kind, std::string* why) {
  std::string w;
  bool ok = false;
  if (kind == DeviceKind::kCuda) {
#ifdef EVOREC_HAVE_CUDA
    ok = !fitness::ListCudaDevices(&w).empty();
#else
    w = "not built";
#endif
  } else {
#ifdef EVOREC_HAVE_OPENCL
    ok = !fitness::ListOpenClDevices(&w).empty();
#else
    w = "not built";
#endif
  }
  if (why) *why = w;
  return ok;
}

}  // namespace

bool EngineAvailable(DeviceKind kind, std::string* why) {
  if (kind == DeviceKind::kCpu) {
    if (why) *why = "cpu: the device loop needs a cuda or opencl device";
    return false;
  }
  std::string reasons;
  for (DeviceKind k : {DeviceKind::kCuda, DeviceKind::kOpenCL}) {
    if (kind != DeviceKind::kAuto && kind != k) continue;
    std::string w;
    if (Available(k, &w)) return true;
    reasons += std::string(reasons.empty() ? "" : "; ") + device::KindName(k) + ": " + w;
  }
  if (why) *why = reasons;
  return false;
}

std::unique_ptr<Engine> CreateEngine(fitness::Backend& backend, const EngineOptions& options,
                                     std::string* note) {
  std::unique_ptr<Engine> engine = Over(backend, options, nullptr);
  if (note) *note = "device loop: " + engine->name() + " on " + engine->device();
  return engine;
}

std::unique_ptr<Engine> CreateEngine(const EngineOptions& options, std::string* note) {
  std::string why;
  if (!EngineAvailable(options.kind, &why)) {
    Fail(ExitCode::kUnavailable, "device loop unavailable (" + why + "); hint: use the host loop");
  }
  fitness::BackendOptions bo;
  bo.kind = options.kind == DeviceKind::kAuto
                ? (EngineAvailable(DeviceKind::kCuda) ? DeviceKind::kCuda : DeviceKind::kOpenCL)
                : options.kind;
  bo.strategy = fitness::Strategy::kField;
  bo.field_voxel = options.field_voxel;
  bo.threads = options.threads;
  bo.device_index = options.device_index;
  bo.field_build = fitness::FieldBuild::kHost;  // the fields the host loop's CPU backend builds
  std::unique_ptr<fitness::Backend> backend = fitness::CreateBackend(bo);
  fitness::Backend& b = *backend;
  std::unique_ptr<Engine> engine = Over(b, options, std::move(backend));
  if (note) *note = "device loop: " + engine->name() + " on " + engine->device();
  return engine;
}

}  // namespace evorec::resident
