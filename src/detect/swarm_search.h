// The pose search the propose stage's swarms run on: the device loop (src/resident, with the
// scene objective evaluated on the card) when the backend runs on a GPU, else the host loop.
#pragma once
#include "detect/stages.h"
#include "search/pose_search.h"

namespace evorec::detect::stages {

/// The search for run's swarms, made on the first call of a Detect run (the device loop keeps
/// its program and buffers across rounds) from that round's `params`: the device loop for a cuda
/// backend or an OpenCL GPU with the field strategy and no time budget, else the host loop (the
/// reason logged once). OpenCL CPU devices keep the host loop: it runs on the same cores.
search::PoseSearch& SwarmSearch(Run& run, const optim::Params& params);

}  // namespace evorec::detect::stages
