// The device loop with explicit engine options (launch, textures, rows): for the benchmarks of
// the engine's variants. Only where the resident layer is built (EVOREC_HAVE_RESIDENT);
// everything else asks CreatePoseSearch.
#pragma once
#include <memory>

#include "resident/resident.h"
#include "search/pose_search.h"

namespace evorec::search {

/// The device loop on an engine created with `options` (throws Error(kUnavailable) without a
/// device): on `backend`'s device context and clouds when given (resident::CreateEngine(backend,
/// options)), else on a stand-alone engine (resident::CreateEngine(options)).
std::unique_ptr<PoseSearch> CreateDeviceSearch(fitness::Backend* backend,
                                               const resident::EngineOptions& options);

}  // namespace evorec::search
