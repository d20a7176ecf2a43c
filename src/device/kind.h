// The one list of compute APIs: what a fitness backend runs on (fitness::BackendKind) and what a
// device loop runs on (resident::DeviceKind) are both this enum.
#pragma once

namespace evorec::device {

/// auto: CUDA if a GPU is present, else OpenCL, else (fitness only) the CPU.
enum class Kind { kAuto, kCpu, kOpenCL, kCuda };

/// "auto", "cpu", "opencl" or "cuda".
inline const char* KindName(Kind kind) {
  switch (kind) {
    case Kind::kCpu:
      return "cpu";
    case Kind::kOpenCL:
      return "opencl";
    case Kind::kCuda:
      return "cuda";
    case Kind::kAuto:
      break;
  }
  return "auto";
}

}  // namespace evorec::device
