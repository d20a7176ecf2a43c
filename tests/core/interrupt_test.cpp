// F7's backstop: after SIGINT/SIGTERM the watchdog ends a process that does not poll the flag
// within its grace period, exit 130, after deleting the registered temporary files. Each case
// runs in a forked child (the handlers and the watchdog are per process).
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "core/interrupt.h"

namespace evorec {
namespace {

struct Child {
  int status = -1;
  double seconds_after_signal = -1;
};

// Forks; the child installs the handlers (grace from `grace`), runs `body`, then exits 0.
template <typename Body>
Child RunChild(const char* grace, int sig, Body body) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    if (grace) setenv("EVOREC_INTERRUPT_GRACE_S", grace, 1);
    else unsetenv("EVOREC_INTERRUPT_GRACE_S");
    InstallInterruptHandlers();
    raise(sig);
    body();
    _exit(0);
  }
  Child c;
  waitpid(pid, &c.status, 0);
  c.seconds_after_signal = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

std::string TempPath() {
  char tmpl[] = "/tmp/evorec_interrupt_XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd >= 0) close(fd);
  return tmpl;
}

TEST(Interrupt, WatchdogEndsABusyProcessWithin1sExit130AndRemovesTemporaries) {
  const std::string temp = TempPath();
  const Child c = RunChild(nullptr, SIGTERM, [&] {
    RegisterTempFile(temp.c_str());
    for (;;) pause();  // never polls Interrupted()
  });
  ASSERT_TRUE(WIFEXITED(c.status)) << c.status;
  EXPECT_EQ(WEXITSTATUS(c.status), 130);
  EXPECT_LT(c.seconds_after_signal, 1.0);
  EXPECT_GT(c.seconds_after_signal, 0.5) << "the cooperative path should get its grace first";
  EXPECT_NE(access(temp.c_str(), F_OK), 0) << "the temporary file was left behind";
}

TEST(Interrupt, GraceComesFromTheEnvironment) {
  const Child c = RunChild("0.1", SIGINT, [] {
    for (;;) pause();
  });
  ASSERT_TRUE(WIFEXITED(c.status));
  EXPECT_EQ(WEXITSTATUS(c.status), 130);
  EXPECT_LT(c.seconds_after_signal, 0.5);
}

TEST(Interrupt, CooperativeExitBeforeTheGraceIsKeptAndUnregisteredFilesStay) {
  const std::string temp = TempPath();
  const Child c = RunChild(nullptr, SIGTERM, [&] {
    const int slot = RegisterTempFile(temp.c_str());
    UnregisterTempFile(slot);
    if (Interrupted()) _exit(7);  // what a polling loop does, well within the grace
  });
  ASSERT_TRUE(WIFEXITED(c.status));
  EXPECT_EQ(WEXITSTATUS(c.status), 7);
  EXPECT_EQ(access(temp.c_str(), F_OK), 0);
  unlink(temp.c_str());
}

TEST(Interrupt, ZeroGraceTurnsTheWatchdogOff) {
  const Child c = RunChild("0", SIGTERM, [] {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(1200)) usleep(10000);
    _exit(Interrupted() ? 5 : 6);
  });
  ASSERT_TRUE(WIFEXITED(c.status));
  EXPECT_EQ(WEXITSTATUS(c.status), 5);
}

}  // namespace
}  // namespace evorec
