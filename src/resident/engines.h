// Internal: factories and probes of the compiled engines, used by CreateEngine / EngineAvailable.
#pragma once
#include <memory>
#include <string>

#include "resident/resident.h"

namespace evorec::resident {

#ifdef EVOREC_HAVE_CUDA
std::unique_ptr<Engine> CreateCudaEngine(const EngineOptions& options);
bool CudaAvailable(std::string* why);
#endif
#ifdef EVOREC_HAVE_OPENCL
std::unique_ptr<Engine> CreateOpenClEngine(const EngineOptions& options);
bool OpenClAvailable(std::string* why);
#endif

}  // namespace evorec::resident
