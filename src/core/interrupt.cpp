#include "core/interrupt.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <thread>

namespace evorec {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;
int g_pipe[2] = {-1, -1};  // the handler writes one byte; the watchdog waits on it

extern "C" void OnSignal(int) {
  g_interrupted = 1;
  if (g_pipe[1] >= 0) {
    const int saved = errno;  // a handler must not clobber errno
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = ::write(g_pipe[1], &byte, 1);
    errno = saved;
  }
}

// Registered temporary files: a slot is claimed by CAS, filled, then published; the watchdog
// reads published slots only. Fixed storage, so nothing allocates on the forced-exit path.
constexpr int kSlots = 16;
constexpr size_t kPathMax = 4096;
struct TempSlot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 published
  char path[kPathMax];
};
TempSlot g_temp[kSlots];

void WriteErr(const char* s) { [[maybe_unused]] const ssize_t n = ::write(2, s, std::strlen(s)); }

[[noreturn]] void ForcedExit() {
  for (TempSlot& slot : g_temp)
    if (slot.state.load(std::memory_order_acquire) == 2) ::unlink(slot.path);
  WriteErr("warning: interrupted: stopped without waiting for the current step; no output files written\n");
  ::_exit(130);
}

void Watchdog(double grace_s) {
  for (;;) {
    char byte;
    const ssize_t n = ::read(g_pipe[0], &byte, 1);
    if (n == 1 || (n < 0 && errno != EINTR) || g_interrupted) break;
  }
  // The signal just arrived: give the cooperative path its grace period, then stop regardless.
  timespec ts;
  ts.tv_sec = time_t(grace_s);
  ts.tv_nsec = long((grace_s - double(ts.tv_sec)) * 1e9);
  while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
  ForcedExit();
}

double GraceSeconds() {
  const char* env = std::getenv("EVOREC_INTERRUPT_GRACE_S");
  if (!env || !*env) return 0.8;
  char* end = nullptr;
  const double v = std::strtod(env, &end);
  return end && *end == '\0' ? v : 0.8;
}

}  // namespace

void InstallInterruptHandlers() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  const double grace = GraceSeconds();
  if (grace > 0 && ::pipe(g_pipe) == 0) {
    for (int fd : g_pipe) ::fcntl(fd, F_SETFD, FD_CLOEXEC);
    ::fcntl(g_pipe[1], F_SETFL, O_NONBLOCK);  // a burst of signals must never block the handler
    std::thread(Watchdog, grace).detach();
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}
bool Interrupted() { return g_interrupted != 0; }
void RequestInterrupt() { g_interrupted = 1; }
void ClearInterrupt() { g_interrupted = 0; }

int RegisterTempFile(const char* path) {
  if (std::strlen(path) >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_temp[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) continue;
    std::memcpy(g_temp[i].path, path, std::strlen(path) + 1);
    g_temp[i].state.store(2, std::memory_order_release);
    return i;
  }
  return -1;
}

void UnregisterTempFile(int slot) {
  if (slot >= 0 && slot < kSlots) g_temp[slot].state.store(0, std::memory_order_release);
}

}  // namespace evorec
