// Issue 19 outputs, end to end (bad-inputs.md cases 28-30): outputs onto FIFOs and pipes are
// written through; an output that is an input (models.json, a model file, the target, a truth)
// is 73, two outputs naming one file 64, and every output problem is found before the search.
// No test here writes to the real /dev/null (the suite runs as root).
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <thread>

#include "cli_fixture.h"

namespace evorec::clitest {
namespace {
namespace fs = std::filesystem;

// A recognition that would run for minutes: a test that gets its answer in seconds shows the
// check came before the search.
const std::vector<std::string> kLongSearch = {"--generations", "100000", "--particles", "64"};

class Outputs : public CliTest {
 protected:
  // A private copy of the database, so a failed refusal could not damage the shared one.
  std::string Db() {
    const std::string db = tmp_ + "/db";
    fs::create_directories(db);
    for (const char* f : {"models.json", "mug.ply", "horse.ply", "box_cube.ply"})
      fs::copy_file(in_->db + "/" + f, db + "/" + f);
    return db;
  }
  Proc Rec(const std::vector<std::string>& extra, const std::string& db = "") {
    RunOptions o;
    o.timeout_s = 30;
    return Exec(RecognizeArgs(in_->target, extra, db), o);
  }
  Proc Det(const std::string& db, const std::vector<std::string>& extra) {
    RunOptions o;
    o.timeout_s = 30;
    return Exec(WithOptions({EvorecBin(), "detect", "--models", db, "--scene", in_->target,
                             "--backend", "cpu", "--generations", "100000"},
                            extra),
                o);
  }
  Proc Eval(const std::string& db, const std::vector<std::string>& extra) {
    return Exec(WithOptions({EvorecBin(), "eval", "--truth", in_->truth, "--result", in_->result,
                             "--models", db},
                            extra));
  }
  Proc SceneTarget(const std::string& db, const std::string& out, const std::string& truth) {
    return Exec({SceneBin(), "target", "--models", db, "--model", "mug", "--out", out, "--truth",
                 truth, "--force", "--points", "800"});
  }
};

// The bytes a reader of FIFO `path` receives until the writer closes it.
class FifoReader {
 public:
  explicit FifoReader(const std::string& path) {
    // Open (non-blocking) before the writer starts, so the writer finds a reader.
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK);
    thread_ = std::thread([this] {
      for (int idle = 0; idle < 600;) {  // at most 60 s without data
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) {
          ++idle;
          continue;
        }
        char buf[4096];
        const ssize_t n = ::read(fd_, buf, sizeof buf);
        if (n > 0) got_.append(buf, size_t(n));
        if (n == 0 || (n < 0 && !(p.revents & POLLIN))) break;  // the writer closed it
      }
    });
  }
  std::string Join() {
    thread_.join();
    ::close(fd_);
    return got_;
  }
  bool ok() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  std::thread thread_;
  std::string got_;
};

// A run whose stdout is a pipe (Exec gives a regular file): popen.
Proc RunWithStdoutPipe(const std::vector<std::string>& argv, const std::string& err_file) {
  std::string cmd;
  for (const std::string& a : argv) cmd += "'" + a + "' ";
  cmd += "2>'" + err_file + "'";
  Proc p;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return p;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) p.out.append(buf, n);
  const int status = ::pclose(f);
  p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  p.err = ReadAll(err_file);
  return p;
}

// --- case 28 at the command line: written through, never replaced ---
TEST_F(Outputs, Case28JsonOntoAFifoIsWrittenThrough) {
  const std::string fifo = tmp_ + "/result.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  FifoReader reader(fifo);
  ASSERT_TRUE(reader.ok());
  const Proc p = Rec({"--json", fifo});
  const std::string got = reader.Join();
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(FirstDetection(got).model, "mug");
  struct stat st;
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
}

TEST_F(Outputs, Case28JsonOntoDevStdoutOrProcSelfFdPipeIsWrittenThrough) {
  for (const std::string link : {"/dev/stdout", "/proc/self/fd/1"}) {
    const Proc p = RunWithStdoutPipe(RecognizeArgs(in_->target, {"--json", link}), tmp_ + "/err");
    ASSERT_EQ(p.code, 0) << link << ": " << p.err;
    EXPECT_EQ(FirstDetection(p.out).model, "mug") << link;
  }
  struct stat st;
  ASSERT_EQ(::lstat("/dev/stdout", &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode)) << "/dev/stdout was replaced";
}

// --- case 29: an output that is a file of the model database (or another input): 73 ---
TEST_F(Outputs, Case29DatabaseFilesAsOutputsAre73AndUntouched) {
  const std::string db = Db();
  const std::string json = ReadAll(db + "/models.json"), mug = ReadAll(db + "/mug.ply");
  auto expect_refused = [&](const Proc& p, const std::string& what) {
    EXPECT_ONE_ERROR(p, 73, "is an input of this run");
    EXPECT_LT(p.seconds, 20.0) << what << ": refused only after the search";
    EXPECT_EQ(ReadAll(db + "/models.json"), json) << what;
    EXPECT_EQ(ReadAll(db + "/mug.ply"), mug) << what;
  };
  std::vector<std::string> args = kLongSearch;
  args.insert(args.end(), {"--json", db + "/models.json"});
  expect_refused(Rec(args, db), "recognize --json models.json");
  args = kLongSearch;
  args.insert(args.end(), {"--save-aligned", db + "/./mug.ply"});
  expect_refused(Rec(args, db), "recognize --save-aligned mug.ply");
  args = kLongSearch;
  args.insert(args.end(), {"--json", in_->target});
  expect_refused(Rec(args, db), "recognize --json target");
  expect_refused(Det(db, {"--bop", db + "/models.json"}), "detect --bop models.json");
  expect_refused(Det(db, {"--save-labels", db + "/mug.ply"}), "detect --save-labels mug.ply");
  expect_refused(Eval(db, {"--json", db + "/horse.ply"}), "eval --json horse.ply");
  expect_refused(Eval(db, {"--bop", in_->truth}), "eval --bop truth");
  expect_refused(SceneTarget(db, tmp_ + "/t.pcd", db + "/models.json"), "scene --truth models.json");
  expect_refused(SceneTarget(db, db + "/box_cube.ply", tmp_ + "/t.json"), "scene --out box_cube.ply");
  EXPECT_FALSE(Exists(tmp_ + "/t.pcd"));
}

TEST_F(Outputs, Case29TwoOutputsNamingOneFileAre64) {
  const std::string db = Db(), out = tmp_ + "/same";
  std::vector<std::string> args = kLongSearch;
  args.insert(args.end(), {"--json", out + ".ply", "--save-aligned", tmp_ + "/../" +
                                                                         fs::path(tmp_).filename().string() + "/same.ply"});
  EXPECT_ONE_ERROR(Rec(args, db), 64, "name the same file");
  EXPECT_ONE_ERROR(Rec({"--save-aligned", "-"}, db), 64, "--json (stdout) and --save-aligned (stdout)");
  EXPECT_ONE_ERROR(Det(db, {"--json", out, "--bop", out}), 64, "--json '" + out + "' and --bop");
  EXPECT_ONE_ERROR(Det(db, {"--bop", out + ".ply", "--save-labels", out + ".ply"}), 64, "name the same file");
  EXPECT_ONE_ERROR(Eval(db, {"--json", out, "--bop", out}), 64, "name the same file");
  EXPECT_ONE_ERROR(SceneTarget(db, out + ".pcd", out + ".pcd"), 64, "name the same file");
  EXPECT_FALSE(Exists(out + ".ply"));
  EXPECT_FALSE(Exists(out + ".pcd"));
}

// --- case 30: every output problem before the search ---
TEST_F(Outputs, Case30EveryOutputProblemIsReportedBeforeTheSearch) {
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string needle;
  };
  const std::string nofolder = tmp_ + "/no/such/folder";
  const std::vector<Case> cases = {
      {{"--json", nofolder + "/r.json"}, 73, "does not exist"},
      {{"--save-aligned", nofolder + "/a.ply"}, 73, "does not exist"},
      {{"--save-aligned", tmp_ + "/a.pdf"}, 64, "unknown output extension"},
      {{"--json", "/proc/evorec_r.json"}, 73, "cannot create a file in folder /proc"},
      {{"--json", tmp_}, 73, "is a directory"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = kLongSearch;
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Proc p = Rec(args);
    EXPECT_ONE_ERROR(p, c.code, c.needle);
    EXPECT_LT(p.seconds, 20.0) << c.args[1] << ": reported only after the search";
  }
  const std::string db = Db();
  for (const Case& c : std::vector<Case>{{{"--bop", nofolder + "/r.csv"}, 73, "does not exist"},
                                         {{"--save-labels", tmp_ + "/l.pcd"}, 64, "expected a .ply"},
                                         {{"--json", "/proc/evorec_d.json"}, 73, "/proc"}}) {
    const Proc p = Det(db, c.args);
    EXPECT_ONE_ERROR(p, c.code, c.needle);
    EXPECT_LT(p.seconds, 20.0) << c.args[1];
  }
  EXPECT_ONE_ERROR(Eval(db, {"--json", nofolder + "/e.json"}), 73, "does not exist");
  EXPECT_ONE_ERROR(SceneTarget(db, tmp_ + "/t.pdf", tmp_ + "/t.json"), 64, "unknown output extension");
  EXPECT_ONE_ERROR(SceneTarget(db, tmp_ + "/t.pcd", nofolder + "/t.json"), 73, "does not exist");
  EXPECT_TRUE(FilesContaining(tmp_, ".evorec").empty());
}

}  // namespace
}  // namespace evorec::clitest
