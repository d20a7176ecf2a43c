// Cooperative cancellation: SIGINT/SIGTERM set a flag that long loops poll (the optimizers per
// generation, the CPU fitness per pose, readers per 64k lines), so a run stops promptly, writes
// nothing partial and exits 130. A watchdog thread backs this up for code that cannot poll (a
// long device kernel, a third-party library call): if the process is still running a grace
// period after the signal, it removes the registered temporary files and exits 130 itself.
#pragma once

namespace evorec {

/// Installs the SIGINT/SIGTERM handlers and starts the watchdog. The grace period is 0.8 s, or
/// EVOREC_INTERRUPT_GRACE_S seconds when set (0 or negative: no watchdog, cooperative only).
void InstallInterruptHandlers();
bool Interrupted();
void RequestInterrupt();  ///< for tests
void ClearInterrupt();    ///< for tests

/// Temporary files the watchdog deletes before a forced exit (an atomic write in progress).
/// Returns a slot id for UnregisterTempFile, or -1 when all slots are taken (the file is then
/// not protected). `path` is copied; longer than 4095 bytes is not registered.
int RegisterTempFile(const char* path);
void UnregisterTempFile(int slot);

}  // namespace evorec
