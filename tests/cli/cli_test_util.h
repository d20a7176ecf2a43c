// Running the evorec binaries as subprocesses for the end-to-end tests: exit code, stdout,
// stderr, wall time (and how much of it a loaded machine kept the child waiting for a CPU),
// optional stdin file, extra environment and a signal sent mid-run.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace evorec::clitest {

/// What one run of a binary gave.
struct Proc {
  int code = -1;                 ///< exit status (128 + signal when killed by a signal)
  std::string out, err;          ///< captured stdout and stderr
  double seconds = 0;            ///< wall time of the whole run
  double after_signal = -1;      ///< seconds from the signal to the exit (-1: none sent)
  /// Seconds the child's main thread sat runnable while no CPU was free (the machine's load,
  /// not the child's doing; /proc/PID/schedstat): in all, after the signal, and sampled while it
  /// ran as (seconds since the start, starved seconds so far).
  double starved = 0, starved_after_signal = 0;
  std::vector<std::pair<double, double>> starved_trace;
  /// Starved seconds within the run's last `window_s` seconds, from the first sample inside that
  /// window (so never more than the window held).
  double StarvedInLast(double window_s) const;
  /// after_signal less starved_after_signal: how long the child itself took to stop.
  double OwnSecondsAfterSignal() const { return after_signal - starved_after_signal; }
};

/// How to run it.
struct RunOptions {
  std::vector<std::pair<std::string, std::string>> env;  ///< set in the child (EVOREC_FAULT=...)
  std::string stdin_file;        ///< fed on stdin ("" = /dev/null)
  int signal = 0;                ///< sent `signal_after_s` after the start when non-zero
  double signal_after_s = 0;
  /// ... and once the child has used this much CPU (every thread): past its start-up and into
  /// its work however loaded the machine is (a signal before main installs the handlers kills
  /// it with the default action, 128 + signal).
  double signal_after_cpu_s = 0;
  double timeout_s = 60;         ///< SIGKILL after this long (the test then fails on the code)
  int stdout_fd = -1;            ///< the child's stdout when >= 0 (Proc::out then stays empty)
  bool ignore_sigpipe = false;   ///< SIGPIPE ignored in the child (inherited across exec)
};

Proc Exec(const std::vector<std::string>& argv, const RunOptions& options = {});

/// The stderr lines that start with "error:".
std::vector<std::string> ErrorLines(const std::string& err);
/// The stderr lines that start with "warning:" (or "warn").
std::vector<std::string> WarningLines(const std::string& err);

std::string ReadAll(const std::string& path);
void WriteAll(const std::string& path, const std::string& bytes);
bool Exists(const std::string& path);
/// A fresh empty folder under the system temp dir, removed by the caller (RemoveTree).
std::string MakeTempDir(const std::string& tag);
void RemoveTree(const std::string& path);
/// Files in `dir` whose name contains `part` (to catch leftover temporaries).
std::vector<std::string> FilesContaining(const std::string& dir, const std::string& part);

}  // namespace evorec::clitest

/// One "error:" line that names `needle`, and the exit code `code`.
#define EXPECT_ONE_ERROR(proc, code_, needle)                                                  \
  do {                                                                                         \
    const auto& p_ = (proc);                                                                   \
    EXPECT_EQ(p_.code, (code_)) << "stderr:\n" << p_.err;                                      \
    const auto lines_ = evorec::clitest::ErrorLines(p_.err);                                   \
    ASSERT_EQ(lines_.size(), 1u) << "stderr:\n" << p_.err;                                     \
    EXPECT_NE(lines_[0].find(needle), std::string::npos)                                       \
        << "error line does not name '" << (needle) << "': " << lines_[0];                     \
  } while (0)
