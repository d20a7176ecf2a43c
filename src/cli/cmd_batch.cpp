// `evorec batch`: many scans from a JSON-lines manifest, one result JSON per scan in a folder.
// Each scan runs as its own `evorec detect|recognize` process writing its result atomically, so
// a crash or an interrupt loses nothing finished, a rerun skips every scan whose result exists,
// and one bad scan fails alone (its stderr is kept next to where its result would be).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/command.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"

extern char** environ;

namespace evorec::cli {
namespace {

namespace fs = std::filesystem;

struct BatchArgs {
  std::string manifest, out, models;
  int jobs = 1;
};

/// One manifest line as the command line of its child.
struct Scan {
  int line = 0;
  std::string id;  ///< the result's name: DIR/<id>.json and DIR/<id>.log
  std::vector<std::string> argv;
};

bool ValidId(const std::string& id) {
  if (id.empty() || id.size() > 200 || id[0] == '.') return false;
  for (char c : id)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-')
      return false;
  return true;
}

// Paths in the manifest are relative to its folder, so a manifest travels with its scans.
std::string Resolve(const fs::path& base, const std::string& p) {
  return p == "-" || fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string();
}

Scan ParseLine(const std::string& text, int line, const fs::path& base, const BatchArgs& args,
               const std::string& self) {
  const std::string where = args.manifest + ":" + std::to_string(line) + ": ";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    Fail(ExitCode::kDataErr, where + "not JSON (" + e.what() + ")");
  }
  if (!j.is_object()) Fail(ExitCode::kDataErr, where + "expected a JSON object per line");
  if (!j.contains("scan") || !j["scan"].is_string())
    Fail(ExitCode::kDataErr, where + "missing \"scan\" (the scan's path, a string)");
  const std::string command = j.value("command", std::string("detect"));
  if (command != "detect" && command != "recognize")
    Fail(ExitCode::kDataErr, where + "\"command\": expected \"detect\" or \"recognize\"");
  const std::string scan = j["scan"];
  Scan s;
  s.line = line;
  s.id = j.contains("id") && j["id"].is_string() ? j["id"].get<std::string>()
                                                 : fs::path(scan).stem().string();
  if (!ValidId(s.id))
    Fail(ExitCode::kDataErr, where + "result name \"" + log::Printable(s.id) +
                                 "\": expected letters, digits, '.', '_', '-' (set \"id\")");
  s.argv = {self, command, command == "detect" ? "--scene" : "--target", Resolve(base, scan)};
  std::string models = args.models;
  for (const auto& [key, value] : j.items()) {
    if (key == "scan" || key == "command" || key == "id") continue;
    if (key == "json" || key == "scene" || key == "target")
      Fail(ExitCode::kDataErr, where + "\"" + key + "\" is set by batch");
    if (key == "models") {
      if (!value.is_string()) Fail(ExitCode::kDataErr, where + "\"models\": expected a path");
      models = Resolve(base, value.get<std::string>());
      continue;
    }
    if (value.is_boolean()) {
      if (value.get<bool>()) s.argv.push_back("--" + key);
    } else if (value.is_string()) {
      s.argv.insert(s.argv.end(), {"--" + key, value.get<std::string>()});
    } else if (value.is_number()) {
      s.argv.insert(s.argv.end(), {"--" + key, value.dump()});
    } else {
      Fail(ExitCode::kDataErr,
           where + "\"" + log::Printable(key) + "\": expected a string, a number or a boolean");
    }
  }
  if (models.empty())
    Fail(ExitCode::kDataErr, where + "no model database: set \"models\" or --models");
  s.argv.insert(s.argv.end(), {"--models", models});
  return s;
}

std::vector<Scan> ReadManifest(const BatchArgs& args, const std::string& self) {
  std::ifstream in(args.manifest);
  if (!in) Fail(ExitCode::kNoInput, "--manifest " + args.manifest + ": cannot open");
  const fs::path base = fs::absolute(args.manifest).parent_path();
  std::vector<Scan> scans;
  std::map<std::string, int> line_of;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    Scan s = ParseLine(text, line, base, args, self);
    const auto [it, fresh] = line_of.emplace(s.id, line);
    if (!fresh)
      Fail(ExitCode::kDataErr, args.manifest + ":" + std::to_string(line) + ": result name \"" +
                                   s.id + "\" is also line " + std::to_string(it->second) +
                                   "'s (set \"id\")");
    scans.push_back(std::move(s));
  }
  if (in.bad()) Fail(ExitCode::kNoInput, "--manifest " + args.manifest + ": read error");
  if (scans.empty()) Fail(ExitCode::kDataErr, "--manifest " + args.manifest + ": no scans");
  return scans;
}

// The child: the scan's command writing `json`, stdout to /dev/null, stderr into `log_path`.
pid_t Spawn(const Scan& s, const std::string& json, const std::string& log_path) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args = s.argv;
  args.insert(args.end(), {"--json", json});
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    Fail(ExitCode::kSoftware, "batch: cannot start " + args[0] + ": " + std::strerror(rc));
  return pid;
}

int ExitStatus(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int RunBatch(const BatchArgs& args) {
  if (args.jobs < 1 || args.jobs > 256)
    Fail(ExitCode::kUsage, "--jobs " + std::to_string(args.jobs) + ": expected 1 .. 256");
  std::error_code ec;
  const std::string self = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) Fail(ExitCode::kSoftware, "batch: cannot find the evorec binary (/proc/self/exe)");
  const std::vector<Scan> scans = ReadManifest(args, self);
  if (!fs::is_directory(args.out)) {
    fs::create_directories(args.out, ec);
    if (ec) Fail(ExitCode::kCantCreate, "--out " + args.out + ": " + ec.message());
  }
  const fs::path out(args.out);
  std::vector<const Scan*> todo;
  for (const Scan& s : scans)
    if (!fs::exists(out / (s.id + ".json"))) todo.push_back(&s);
  const size_t skipped = scans.size() - todo.size();
  log::Info("batch: " + std::to_string(scans.size()) + " scans, " + std::to_string(skipped) +
            " already done, " + std::to_string(todo.size()) + " to run, " +
            std::to_string(args.jobs) + " at a time");
  using Clock = std::chrono::steady_clock;
  struct Running {
    const Scan* scan;
    Clock::time_point started;
  };
  std::map<pid_t, Running> running;
  std::vector<std::pair<const Scan*, int>> failed;
  size_t next = 0, finished = 0;
  const bool bar = log::ProgressEnabled();
  bool forwarded = false;
  while (next < todo.size() || !running.empty()) {
    if (Interrupted() && !forwarded) {  // a signal to batch alone stops its scans too
      for (const auto& [pid, r] : running) kill(pid, SIGINT);
      forwarded = true;
    }
    while (!Interrupted() && next < todo.size() && running.size() < size_t(args.jobs)) {
      const Scan* s = todo[next++];
      const pid_t pid =
          Spawn(*s, (out / (s->id + ".json")).string(), (out / (s->id + ".log")).string());
      running[pid] = {s, Clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, running.empty() ? 0 : WNOHANG);
    if (pid <= 0) {
      if (running.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running r = it->second;
    running.erase(it);
    ++finished;
    const int code = ExitStatus(status);
    const double s = std::chrono::duration<double>(Clock::now() - r.started).count();
    char line[160];
    std::snprintf(line, sizeof line, "[%zu/%zu] %s: %s in %.1f s", finished, todo.size(),
                  log::Printable(r.scan->id).c_str(),
                  code == 0 || code == 1 ? "done" : ("exit " + std::to_string(code)).c_str(), s);
    if (bar)
      std::fprintf(stderr, "\r\033[K%s", line);
    else
      log::Info(std::string("batch: ") + line);
    if (code != 0 && code != int(ExitCode::kNoneFound)) failed.emplace_back(r.scan, code);
  }
  if (bar) std::fprintf(stderr, "\n");
  log::Info("batch: " + std::to_string(finished - failed.size()) + " done, " +
            std::to_string(skipped) + " skipped (results exist), " +
            std::to_string(failed.size()) + " failed, " +
            std::to_string(todo.size() - finished) + " not run; results in " + args.out);
  if (Interrupted()) return int(ExitCode::kInterrupted);
  if (failed.empty()) return 0;
  std::string names;
  for (const auto& [s, code] : failed)
    names += (names.empty() ? "" : ", ") + s->id + " (line " + std::to_string(s->line) +
             ", exit " + std::to_string(code) + ")";
  Fail(ExitCode(failed.front().second),
       "batch: " + std::to_string(failed.size()) + " of " + std::to_string(todo.size()) +
           " scans failed: " + names + "; each one's errors are in " + args.out +
           "/<name>.log, and a rerun runs only the scans without a result");
}

}  // namespace

Command AddBatchCommand(CLI::App& root) {
  auto args = std::make_shared<BatchArgs>();
  CLI::App* app = root.add_subcommand(
      "batch",
      "Run detect or recognize over every scan of a JSON-lines manifest, one result per scan");
  app->add_option("--manifest", args->manifest,
                  "One JSON object per line: {\"scan\": PATH, \"command\": \"detect\"|\"recognize\", "
                  "\"id\": NAME, \"models\": DIR, ...the command's options}; paths relative to it")
      ->required();
  app->add_option("--out", args->out, "Folder for NAME.json (the result) and NAME.log (stderr)")
      ->required();
  app->add_option("--models", args->models, "Model database for lines that name none");
  app->add_option("--jobs", args->jobs, "Scans run at once (1 .. 256)")->capture_default_str();
  return {app, [args] { return RunBatch(*args); }};
}

}  // namespace evorec::cli
