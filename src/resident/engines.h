// Internal: the engines of each compiled API, each over a backend of its API (`owned` when the
// engine made it for itself), and their probes; used by CreateEngine / EngineAvailable.
#pragma once
#include <memory>
#include <string>

#include "resident/resident.h"

namespace evorec::resident {

#ifdef EVOREC_HAVE_CUDA
std::unique_ptr<Engine> CreateCudaEngine(const EngineOptions& options, fitness::Backend& backend,
                                         std::unique_ptr<fitness::Backend> owned);
#endif
#ifdef EVOREC_HAVE_OPENCL
std::unique_ptr<Engine> CreateOpenClEngine(const EngineOptions& options, fitness::Backend& backend,
                                           std::unique_ptr<fitness::Backend> owned);
#endif

}  // namespace evorec::resident
