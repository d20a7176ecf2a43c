// Backend selection: `auto` prefers CUDA, then an OpenCL GPU or accelerator, then the CPU, and
// says which and why. An OpenCL device on the host's own cores (PoCL) is passed over: the native
// CPU backend is faster on the same cores (README demo, 2-core EPYC: 5.1 CPU-s against 8.4).
#include <algorithm>
#include <thread>

#include "core/error.h"
#include "core/log.h"
#include "fitness/backends.h"

namespace evorec::fitness {

std::unique_ptr<Backend> CreateBackend(const BackendOptions& options, std::string* note) {
  switch (options.kind) {
    case BackendKind::kCpu:
      return CreateCpuBackend(options);
    case BackendKind::kOpenCL:
#ifdef EVOREC_HAVE_OPENCL
      return CreateOpenClBackend(options);
#else
      Fail(ExitCode::kUnavailable,
           "backend opencl unavailable: this build has no OpenCL support (built with "
           "EVOREC_OPENCL=OFF or no SDK)");
#endif
    case BackendKind::kCuda:
#ifdef EVOREC_HAVE_CUDA
      return CreateCudaBackend(options);
#else
      Fail(ExitCode::kUnavailable,
           "backend cuda unavailable: this build has no CUDA support (no nvcc at configure time)");
#endif
    case BackendKind::kAuto:
      break;
  }
  std::string skipped;
#ifdef EVOREC_HAVE_CUDA
  {
    std::string why;
    if (!ListCudaDevices(&why).empty()) {
      try {
        auto b = CreateCudaBackend(options);
        if (note) *note = "backend auto: cuda on " + b->device();
        return b;
      } catch (const Error& e) {
        log::Warn(std::string("CUDA present but unusable, falling back: ") + e.what());
        skipped += "cuda: " + std::string(e.what()) + "; ";
      }
    } else {
      // One warning per process: a build with CUDA on a machine without a usable GPU.
      static bool warned = false;
      if (!warned) log::Warn("backend auto: CUDA unavailable (" + why + "); falling back");
      warned = true;
      skipped += "cuda: " + why + "; ";
    }
  }
#else
  skipped += "cuda: not built; ";
#endif
#ifdef EVOREC_HAVE_OPENCL
  {
    std::string why;
    const std::vector<DeviceInfo> cl = ListOpenClDevices(&why);
    const size_t index = size_t(std::max(0, options.device_index));
    if (index < cl.size() && cl[index].on_host) {
      skipped += "opencl: " + cl[index].name +
                 " runs on the host's cores, where the cpu backend is faster; ";
    } else if (!cl.empty()) {
      // A device that lists but cannot build or allocate must not stop `auto` (F4/F5): warn
      // once and fall back to the CPU, as for CUDA above.
      try {
        auto b = CreateOpenClBackend(options);
        if (note)
          *note = "backend auto: opencl on " + b->device() + " (" +
                  skipped.substr(0, skipped.size() - 2) + ")";
        return b;
      } catch (const Error& e) {
        log::Warn(std::string("OpenCL present but unusable, falling back: ") + e.what());
        skipped += "opencl: unusable; ";
      }
    } else {
      skipped += "opencl: " + why + "; ";
    }
  }
#else
  skipped += "opencl: not built; ";
#endif
  auto b = CreateCpuBackend(options);
  if (note) *note = "backend auto: cpu (" + skipped.substr(0, skipped.size() - 2) + ")";
  return b;
}

std::vector<DeviceInfo> ListDevices(std::string* auto_pick) {
  std::vector<DeviceInfo> out;
  std::string pick;
#ifdef EVOREC_HAVE_CUDA
  {
    std::string why;
    auto cuda = ListCudaDevices(&why);
    if (!cuda.empty()) pick = "cuda (" + cuda[0].name + ")";
    out.insert(out.end(), cuda.begin(), cuda.end());
    if (cuda.empty()) out.push_back({"cuda", "(none)", why});
  }
#else
  out.push_back({"cuda", "(none)", "not built"});
#endif
#ifdef EVOREC_HAVE_OPENCL
  {
    std::string why;
    auto cl = ListOpenClDevices(&why);
    if (pick.empty() && !cl.empty() && !cl[0].on_host) pick = "opencl (" + cl[0].name + ")";
    out.insert(out.end(), cl.begin(), cl.end());
    if (cl.empty()) out.push_back({"opencl", "(none)", why});
  }
#else
  out.push_back({"opencl", "(none)", "not built"});
#endif
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  out.push_back({"cpu", "C++", std::to_string(threads) + " threads"});
  if (pick.empty()) pick = "cpu";
  if (auto_pick) *auto_pick = pick;
  return out;
}

}  // namespace evorec::fitness
