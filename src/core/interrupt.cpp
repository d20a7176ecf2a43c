#include "core/interrupt.h"

#include <csignal>

namespace evorec {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void OnSignal(int) { g_interrupted = 1; }
}  // namespace

void InstallInterruptHandlers() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}
bool Interrupted() { return g_interrupted != 0; }
void RequestInterrupt() { g_interrupted = 1; }
void ClearInterrupt() { g_interrupted = 0; }

}  // namespace evorec
