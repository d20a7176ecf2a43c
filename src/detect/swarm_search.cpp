#include "detect/swarm_search.h"

#include "core/log.h"

namespace evorec::detect::stages {

search::PoseSearch& SwarmSearch(Run& run, const optim::Params& params) {
  if (!run.swarm_search) {
    search::PoseSearchOptions so;
    so.params = params;
    so.device_loop = run.o.propose.device_loop && run.backend.on_gpu();
    std::string note;
    run.swarm_search = search::CreatePoseSearch(run.backend, so, &note);
    if (!note.empty()) log::Info("detect: " + note);
  }
  return *run.swarm_search;
}

}  // namespace evorec::detect::stages
