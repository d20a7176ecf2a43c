// Subprocess runner for the CLI tests (fork/exec, output into temporary files, optional signal).
#include "cli_test_util.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace evorec::clitest {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Seconds `pid`'s main thread has waited on a run queue (schedstat's second field, ns); 0 where
// the kernel does not say. A zombie (exited, not yet reaped) still reports its final value.
double StarvedSeconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/schedstat");
  unsigned long long run_ns = 0, wait_ns = 0;
  return f >> run_ns >> wait_ns ? double(wait_ns) * 1e-9 : 0.0;
}

// CPU seconds `pid` has used, every thread (utime + stime of /proc/PID/stat); 0 if unknown.
double CpuSeconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(f, line);
  const size_t name_end = line.rfind(')');  // the command name may hold spaces
  if (name_end == std::string::npos) return 0.0;
  std::istringstream fields(line.substr(name_end + 1));
  std::string skip;
  for (int i = 3; i < 14; ++i) fields >> skip;  // state .. cmajflt: fields 3-13
  unsigned long long utime = 0, stime = 0;
  if (!(fields >> utime >> stime)) return 0.0;
  return double(utime + stime) / double(sysconf(_SC_CLK_TCK));
}

std::vector<std::string> LinesStartingWith(const std::string& text, const std::string& prefix) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) lines.push_back(line);
  return lines;
}

}  // namespace

Proc Exec(const std::vector<std::string>& argv, const RunOptions& o) {
  const std::string dir = MakeTempDir("proc");
  const std::string out_path = dir + "/out", err_path = dir + "/err";
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& [k, v] : o.env) setenv(k.c_str(), v.c_str(), 1);
    if (o.ignore_sigpipe) signal(SIGPIPE, SIG_IGN);
    const int in = open(o.stdin_file.empty() ? "/dev/null" : o.stdin_file.c_str(), O_RDONLY);
    const int out =
        o.stdout_fd >= 0 ? o.stdout_fd : open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0) _exit(127);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  Proc p;
  int status = 0;
  bool signalled = false, killed = false;
  Clock::time_point t_signal;
  double starved_at_signal = 0;
  for (;;) {
    siginfo_t info{};
    // Exited but left a zombie (WNOWAIT), so its final schedstat can still be read.
    if (waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid)
      break;
    const double t = Since(t0);
    p.starved_trace.emplace_back(t, StarvedSeconds(pid));
    if (o.signal != 0 && !signalled && t >= o.signal_after_s &&
        (o.signal_after_cpu_s <= 0 || CpuSeconds(pid) >= o.signal_after_cpu_s)) {
      starved_at_signal = p.starved_trace.back().second;
      kill(pid, o.signal);
      signalled = true;
      t_signal = Clock::now();
    }
    if (!killed && t >= o.timeout_s) {
      kill(pid, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  p.seconds = Since(t0);
  if (signalled) p.after_signal = Since(t_signal);
  p.starved = StarvedSeconds(pid);
  if (signalled) p.starved_after_signal = std::max(0.0, p.starved - starved_at_signal);
  waitpid(pid, &status, 0);
  p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  p.out = ReadAll(out_path);
  p.err = ReadAll(err_path);
  RemoveTree(dir);
  return p;
}

double Proc::StarvedInLast(double window_s) const {
  for (const auto& [t, starved_so_far] : starved_trace)
    if (t >= seconds - window_s) return std::max(0.0, starved - starved_so_far);
  return 0.0;
}

std::vector<std::string> ErrorLines(const std::string& err) { return LinesStartingWith(err, "error:"); }
std::vector<std::string> WarningLines(const std::string& err) { return LinesStartingWith(err, "warn"); }

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << bytes;
}

bool Exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(path, ec));
}

std::string MakeTempDir(const std::string& tag) {
  std::string tmpl = (fs::temp_directory_path() / ("evorec_cli_" + tag + "_XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) std::abort();
  return tmpl;
}

void RemoveTree(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
}

std::vector<std::string> FilesContaining(const std::string& dir, const std::string& part) {
  std::vector<std::string> hits;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().find(part) != std::string::npos) hits.push_back(e.path().string());
  return hits;
}

}  // namespace evorec::clitest
