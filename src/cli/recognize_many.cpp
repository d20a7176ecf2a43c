// `evorec recognize --target A --target B|FOLDER --out DIR`: throughput mode. The database is
// loaded and every reference prepared on the backend once; each target then gets its own
// recognition, with the same seed and options as a run of its own, and its own result JSON,
// written atomically as it finishes. The next target is read while the current one is
// recognized; with the device loop, the next kDeviceBatch targets, whose searches then run as
// one batch on the device. A bad target fails alone; a rerun skips the targets whose result
// exists.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <map>
#include <optional>

#include "cli/recognize_run.h"
#include "cli/result_json.h"
#include "core/deadline.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "io/cloud_io.h"
#include "io/output_plan.h"

namespace evorec::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Searches in one device batch: enough blocks to fill an H100 many times over at the paper's
// budget (10 references x 24 particles x 4 chunks each), few enough to keep the results coming.
constexpr size_t kDeviceBatch = 32;

std::string Fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

struct Job {
  std::string path;    ///< the target cloud
  std::string result;  ///< DIR/<stem>.json
};

bool IsCloudFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".pcd" || ext == ".ply" || ext == ".xyz";
}

// Every --target, a folder standing for its clouds in name order; one result name per target.
std::vector<Job> ListJobs(const RecognizeArgs& a) {
  std::vector<std::string> paths;
  for (const std::string& t : a.targets) {
    if (t == "-")
      Fail(ExitCode::kUsage, "--target -: stdin cannot be one of many targets (with --out)");
    std::error_code ec;
    if (!fs::is_directory(t, ec)) {
      paths.push_back(t);  // a missing file fails alone, when it is read
      continue;
    }
    std::vector<std::string> found;
    for (const fs::directory_entry& e : fs::directory_iterator(t, ec))
      if (e.is_regular_file() && IsCloudFile(e.path())) found.push_back(e.path().string());
    if (ec) Fail(ExitCode::kNoInput, "--target " + t + ": " + ec.message());
    if (found.empty())
      Fail(ExitCode::kNoInput, "--target " + t + ": the folder holds no .pcd, .ply or .xyz cloud");
    std::sort(found.begin(), found.end());
    paths.insert(paths.end(), found.begin(), found.end());
  }
  std::vector<Job> jobs;
  std::map<std::string, std::string> by_result;
  for (const std::string& p : paths) {
    const std::string result = (fs::path(a.out) / (fs::path(p).stem().string() + ".json")).string();
    const auto [it, fresh] = by_result.emplace(result, p);
    if (!fresh)
      Fail(ExitCode::kUsage, "targets " + it->second + " and " + p + " would both write " +
                                 result + ": give them different names");
    jobs.push_back({p, result});
  }
  return jobs;
}

struct Loaded {
  Cloud cloud;
  io::FileInfo info;
  double ms = 0;
  std::optional<Error> error;
};

Loaded Load(const std::string& path) {
  const auto t0 = Clock::now();
  Loaded l;
  try {
    l.cloud = io::ReadCloud(path, &l.info);
  } catch (const Error& e) {
    l.error = e;
  }
  l.ms = MsSince(t0);
  return l;
}

struct Failure {
  std::string path;
  int code;
};

// One target through the session to its result file; Error when it fails.
std::string RecognizeOne(RecognizeSession& session, const Job& job, const Loaded& in,
                         const std::vector<std::string>& db_inputs) {
  if (in.error) throw *in.error;
  // The clock of a run of its own starts before its load.
  const auto t_start = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double, std::milli>(in.ms));
  const RecognizeRun run = session.Run(in.cloud, job.path, in.info.warnings, t_start, in.ms, false);
  if (run.result.status == optim::Status::kInterrupted || Interrupted())
    Fail(ExitCode::kInterrupted, "interrupted");
  for (const auto& w : run.json["warnings"]) log::Warn(job.path + ": " + w.get<std::string>());
  std::vector<std::string> inputs = db_inputs;
  inputs.push_back(job.path);
  EmitResult(run.json, job.result, inputs);
  const recognize::Candidate& best = run.result.candidates.front();
  char line[96];
  std::snprintf(line, sizeof line, " (score %.3f) in %.0f ms", best.score,
                run.json["timing_ms"]["total"].get<double>());
  return log::Printable(best.model) + line;
}

}  // namespace

// A folder alone, without --out, stays a bad single target (66, bad-inputs.md case 1).
bool ThroughputMode(const RecognizeArgs& a) { return !a.out.empty() || a.targets.size() > 1; }

int RecognizeMany(const RecognizeArgs& a) {
  const auto t_start = Clock::now();
  if (a.out.empty()) Fail(ExitCode::kUsage, "several targets need --out DIR (one result per target in it)");
  if (a.models.empty()) Fail(ExitCode::kUsage, "--models is required");
  if (a.targets.empty()) Fail(ExitCode::kUsage, "--out needs --target (files or folders)");
  for (const auto& [given, option] : {std::pair{!a.json.empty(), "--json"},
                                      {!a.save_aligned.empty(), "--save-aligned"},
                                      {!a.bop.empty(), "--bop"},
                                      {!a.bop_input.dataset.empty(), "--bop-dataset"}})
    if (given)
      Fail(ExitCode::kUsage, std::string(option) + " is for one target: with --out every target's "
                             "result is DIR/<name>.json");
  const std::vector<Job> jobs = ListJobs(a);
  std::error_code ec;
  if (!fs::is_directory(a.out)) {
    fs::create_directories(a.out, ec);
    if (ec) Fail(ExitCode::kCantCreate, "--out " + a.out + ": " + ec.message());
  }
  std::vector<const Job*> todo;
  for (const Job& j : jobs)
    if (!fs::is_regular_file(j.result, ec)) todo.push_back(&j);
  const std::vector<std::string> db_inputs = io::ModelDatabaseFiles(a.models);
  std::vector<io::PlannedOutput> plan;
  std::vector<std::string> inputs = db_inputs;
  for (const Job& j : jobs) inputs.push_back(j.path);
  for (const Job* j : todo) plan.push_back({"--out", j->result});
  io::CheckOutputPlan(plan, inputs);

  const io::ModelDatabase db = io::LoadModelDatabase(a.models);
  for (const std::string& w : db.warnings) log::Warn(w);
  RecognizeSession session(a, db, true);
  const double setup_s = MsSince(t_start) / 1000;
  log::Info("recognize: " + std::to_string(jobs.size()) + " targets, " +
            std::to_string(jobs.size() - todo.size()) + " already done, " +
            std::to_string(todo.size()) + " to run; database of " + std::to_string(db.models.size()) +
            " models ready in " + Fixed(setup_s, 2) + " s");

  const bool bar = log::ProgressEnabled();
  const auto t_run = Clock::now();
  std::vector<Failure> failed;
  size_t done = 0;
  // Groups of targets: loaded while the previous group runs; on the device each group's searches
  // run as one batch (RecognizeSession::SearchAhead), one target at a time on the host loop.
  const size_t group = session.Batches() ? kDeviceBatch : 1;
  if (group > 1)
    log::Info("recognize: the searches run on the device in batches of up to " +
              std::to_string(group) + " targets");
  auto load_group = [&todo, group](size_t from) {
    std::vector<Loaded> g;
    for (size_t i = from; i < std::min(from + group, todo.size()); ++i) g.push_back(Load(todo[i]->path));
    return g;
  };
  std::future<std::vector<Loaded>> next;
  if (!todo.empty()) next = std::async(std::launch::async, load_group, size_t(0));
  bool stop = false;
  for (size_t from = 0; from < todo.size() && !stop && !Interrupted(); from += group) {
    const std::vector<Loaded> ins = next.get();
    if (from + group < todo.size()) next = std::async(std::launch::async, load_group, from + group);
    if (group > 1) {
      std::vector<const Cloud*> clouds;
      for (const Loaded& l : ins)
        if (!l.error) clouds.push_back(&l.cloud);
      session.SearchAhead(clouds);
    }
    for (size_t j = 0; j < ins.size() && !Interrupted(); ++j) {
      const size_t i = from + j;
      std::string what;
      try {
        what = RecognizeOne(session, *todo[i], ins[j], db_inputs);
        ++done;
      } catch (const Error& e) {
        if (e.code() == ExitCode::kInterrupted) {
          stop = true;
          break;
        }
        log::Warn(todo[i]->path + " failed: " + e.what());  // the one error line comes last
        failed.push_back({todo[i]->path, int(e.code())});
        what = "failed (exit " + std::to_string(int(e.code())) + ")";
      }
      const std::string line = "[" + std::to_string(i + 1) + "/" + std::to_string(todo.size()) +
                               "] " + log::Printable(todo[i]->path) + ": " + what;
      if (bar)
        std::fprintf(stderr, "\r\033[K%s", line.c_str());
      else
        log::Info("recognize: " + line);
    }
  }
  if (next.valid()) next.wait();
  if (bar) std::fprintf(stderr, "\n");
  const double run_s = MsSince(t_run) / 1000;
  log::Info("recognize: " + std::to_string(done) + " done, " +
            std::to_string(jobs.size() - todo.size()) + " skipped (results exist), " +
            std::to_string(failed.size()) + " failed in " + Fixed(run_s, 2) + " s (" +
            Fixed(run_s > 0 ? done / run_s : 0.0, 3) + " recognitions/s); results in " + a.out);
  if (Interrupted()) {
    log::Warn("interrupted: the targets finished so far have their results");
    return int(ExitCode::kInterrupted);
  }
  if (failed.empty()) return 0;
  std::string names;
  for (size_t k = 0; k < failed.size() && k < 10; ++k)
    names += (k ? ", " : "") + failed[k].path + " (exit " + std::to_string(failed[k].code) + ")";
  if (failed.size() > 10) names += ", ...";
  Fail(ExitCode(failed.front().code), std::to_string(failed.size()) + " of " +
                                          std::to_string(todo.size()) + " targets failed: " +
                                          names + "; a rerun runs only the targets without a result");
}

}  // namespace evorec::cli
