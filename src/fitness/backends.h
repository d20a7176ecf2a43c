// Internal: the factories and probes of each compiled backend, used by CreateBackend/ListDevices.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "fitness/backend.h"

namespace evorec::fitness {

std::unique_ptr<Backend> CreateCpuBackend(const BackendOptions& options);
#ifdef EVOREC_HAVE_OPENCL
/// Throws Error(kUnavailable) when no OpenCL device exists, Error(kSoftware) on a build failure.
std::unique_ptr<Backend> CreateOpenClBackend(const BackendOptions& options);
/// Devices of every platform; `why` receives the reason when none is found.
std::vector<DeviceInfo> ListOpenClDevices(std::string* why);
#endif
#ifdef EVOREC_HAVE_CUDA
std::unique_ptr<Backend> CreateCudaBackend(const BackendOptions& options);
std::vector<DeviceInfo> ListCudaDevices(std::string* why);
#endif

}  // namespace evorec::fitness
