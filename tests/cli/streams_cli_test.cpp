// Issue 19, end to end (bad-inputs.md cases 31, 32, 35): deeply nested JSON in every JSON input,
// stdout write errors (/dev/full, a closed pipe with SIGPIPE ignored) and endless inputs.
#include <fcntl.h>
#include <unistd.h>

#include <filesystem>

#include "cli_fixture.h"

namespace evorec::clitest {
namespace {
namespace fs = std::filesystem;

std::string Nested(size_t levels) { return std::string(levels, '[') + std::string(levels, ']'); }

// stdout on `fd` (SIGPIPE ignored when asked); stderr captured.
RunOptions StdoutTo(int fd, bool ignore_sigpipe) {
  RunOptions o;
  o.stdout_fd = fd;
  o.ignore_sigpipe = ignore_sigpipe;
  return o;
}

class Streams : public CliTest {
 protected:
  std::vector<std::vector<std::string>> StdoutCommands() {
    std::vector<std::vector<std::string>> commands = {
        RecognizeArgs(in_->target),
        {EvorecBin(), "detect", "--models", in_->db, "--scene", in_->target, "--backend", "cpu",
         "--generations", "5", "--particles", "16"},
        {EvorecBin(), "eval", "--truth", in_->truth, "--result", in_->result},
        {EvorecBin(), "info", in_->target},
        {EvorecBin(), "info", "--json", in_->target},
        {EvorecBin(), "devices"}};
#ifdef EVOREC_TEST_HAVE_PNG  // without libpng every PNG write is 69
    commands.push_back({EvorecBin(), "render", "--scene", in_->target, "--result", in_->result,
                        "--models", in_->db, "--png", "-", "--width", "64", "--height", "48"});
#endif
    return commands;
  }
};

// --- case 32: stdout write errors are 74 ---
TEST_F(Streams, Case32StdoutOnDevFullIs74) {
  for (const auto& argv : StdoutCommands()) {
    const int full = open("/dev/full", O_WRONLY);
    ASSERT_GE(full, 0);
    const Proc p = Exec(argv, StdoutTo(full, false));
    close(full);
    EXPECT_ONE_ERROR(p, 74, "stdout: write failed");
  }
}

TEST_F(Streams, Case32ClosedPipeWithSigpipeIgnoredIs74) {
  for (const auto& argv : StdoutCommands()) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    close(fds[0]);  // nobody will ever read
    const Proc p = Exec(argv, StdoutTo(fds[1], true));
    close(fds[1]);
    EXPECT_ONE_ERROR(p, 74, "stdout: write failed");
  }
}

TEST_F(Streams, Case32WorkingStdoutStillExitsZero) {
  const int out = open((tmp_ + "/out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const Proc p = Exec({EvorecBin(), "info", in_->target}, StdoutTo(out, true));
  close(out);
  EXPECT_EQ(p.code, 0) << p.err;
  EXPECT_NE(ReadAll(tmp_ + "/out").find("points:"), std::string::npos);
}

// --- case 31: 100 000 levels in any JSON input ---
TEST_F(Streams, Case31DeepModelsJsonIs65Short) {
  const std::string db = tmp_ + "/db";
  fs::create_directories(db);
  fs::copy_file(in_->db + "/mug.ply", db + "/mug.ply");
  for (const char* field : {"file", "name", "points"}) {
    WriteAll(db + "/models.json",
             R"({"models": [{"name": "mug", "file": "mug.ply", ")" + std::string(field) + "\": " + Nested(100000) + "}]}");
    const Proc p = Exec(RecognizeArgs(in_->target, {}, db));
    EXPECT_ONE_ERROR(p, 65, "nested deeper than 100 levels");
    EXPECT_LT(p.err.size(), 600u) << field;
  }
}

TEST_F(Streams, Case31DeepTruthOrResultIs65Short) {
  std::string truth = ReadAll(in_->truth);
  const size_t at = truth.find("\"model\":");
  ASSERT_NE(at, std::string::npos);
  const size_t value = truth.find('"', at + 8), end = truth.find('"', value + 1);
  WriteAll(tmp_ + "/deep_truth.json", truth.substr(0, value) + Nested(100000) + truth.substr(end + 1));
  const std::string result = ReadAll(in_->result);
  const size_t d = result.find("\"detections\":");
  ASSERT_NE(d, std::string::npos);
  WriteAll(tmp_ + "/deep_result.json", result.substr(0, d) + "\"deep\": " + Nested(100000) + ", " + result.substr(d));
  for (const auto& [t, r] : {std::pair{tmp_ + "/deep_truth.json", in_->result},
                             std::pair{in_->truth, tmp_ + "/deep_result.json"}}) {
    const Proc p = Exec({EvorecBin(), "eval", "--truth", t, "--result", r, "--models", in_->db});
    EXPECT_ONE_ERROR(p, 65, "nested deeper than 100 levels");
    EXPECT_LT(p.err.size(), 600u);
  }
}

// --- case 35: endless non-regular inputs are read within a bound ---
TEST_F(Streams, Case35DevZeroIsABoundedRead) {
  RunOptions small;  // the default bound is 2 GiB; 16 MiB keeps the test light
  small.env = {{"EVOREC_MAX_STREAM_MB", "16"}};
  small.timeout_s = 30;
  Proc p = Exec(RecognizeArgs("/dev/zero"), small);
  EXPECT_ONE_ERROR(p, 65, "/dev/zero: more than 16 MiB from a non-regular input");
  p = Exec({EvorecBin(), "info", "/dev/zero"}, small);
  EXPECT_ONE_ERROR(p, 65, "/dev/zero: more than 16 MiB");
  const std::string db = tmp_ + "/db";
  fs::create_directories(db);
  fs::create_symlink("/dev/zero", db + "/models.json");
  p = Exec(RecognizeArgs(in_->target, {}, db), small);
  EXPECT_ONE_ERROR(p, 65, "models.json: more than 16 MiB");
  // Without the variable a JSON file is still bounded (256 MiB), quickly.
  RunOptions plain;
  plain.timeout_s = 30;
  p = Exec(RecognizeArgs(in_->target, {}, db), plain);
  EXPECT_ONE_ERROR(p, 65, "models.json: more than 256 MiB");
  // stdin is a non-regular input too.
  small.stdin_file = "/dev/zero";
  p = Exec({EvorecBin(), "info", "-"}, small);
  EXPECT_ONE_ERROR(p, 65, "stdin: more than 16 MiB");
}

}  // namespace
}  // namespace evorec::clitest
