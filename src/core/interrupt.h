// Cooperative cancellation: SIGINT/SIGTERM set a flag that long loops poll, so the run stops
// within a generation, writes nothing partial and exits 130.
#pragma once

namespace evorec {

void InstallInterruptHandlers();
bool Interrupted();
void RequestInterrupt();  ///< for tests
void ClearInterrupt();    ///< for tests

}  // namespace evorec
