// `evorec batch` end to end: one result per scan, the same as the command run alone; a rerun
// skips finished scans; a bad scan fails alone with its errors kept; bad manifests are 65.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace evorec::clitest {
namespace {

// The fast recognize settings of RecognizeArgs, as manifest keys.
nlohmann::json FastRecognize(const std::string& scan) {
  return {{"scan", scan},        {"command", "recognize"}, {"backend", "cpu"},
          {"particles", 16},     {"generations", 15},      {"max-points", 400},
          {"search-points", 200}, {"seed", 1}};
}

class BatchCli : public CliTest {
 protected:
  std::string Manifest(const std::vector<nlohmann::json>& lines) {
    std::string text;
    for (const auto& l : lines) text += l.dump() + "\n";
    const std::string path = tmp_ + "/scans.jsonl";
    WriteAll(path, text);
    return path;
  }
  Proc Batch(const std::string& manifest, const std::vector<std::string>& extra = {},
             RunOptions o = {}) {
    std::vector<std::string> a = {EvorecBin(), "batch", "--manifest", manifest, "--out",
                                  tmp_ + "/results", "--models", in_->db};
    a.insert(a.end(), extra.begin(), extra.end());
    o.timeout_s = 240;
    return Exec(a, o);
  }
};

TEST_F(BatchCli, OneResultPerScanAsTheCommandAloneAndARerunSkipsThem) {
  nlohmann::json second = FastRecognize(in_->target);
  second["id"] = "again";
  second["seed"] = 2;
  const std::string manifest = Manifest({FastRecognize(in_->target), second});
  const Proc p = Batch(manifest, {"--jobs", "2"});
  ASSERT_EQ(p.code, 0) << p.err;
  const std::string first = ReadAll(tmp_ + "/results/target.json");
  const std::string other = ReadAll(tmp_ + "/results/again.json");
  // The same pose as `evorec recognize` run alone with the same options.
  const Proc alone = Exec(RecognizeArgs(in_->target));
  ASSERT_EQ(alone.code, 0) << alone.err;
  const Pose12 a = FirstDetection(first), b = FirstDetection(alone.out);
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(nlohmann::json::parse(other)["seed"], 2);
  // Rerun: nothing runs, nothing is rewritten.
  const Proc again = Batch(manifest);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("2 already done, 0 to run"), std::string::npos) << again.err;
  EXPECT_EQ(ReadAll(tmp_ + "/results/target.json"), first);
  EXPECT_EQ(ReadAll(tmp_ + "/results/again.json"), other);
}

TEST_F(BatchCli, ABadScanFailsAloneAndARerunRunsOnlyIt) {
  const std::string manifest =
      Manifest({FastRecognize(tmp_ + "/missing.pcd"), FastRecognize(in_->target)});
  const Proc p = Batch(manifest);
  EXPECT_ONE_ERROR(p, 66, "missing (line 1, exit 66)");
  EXPECT_TRUE(Exists(tmp_ + "/results/target.json"));
  EXPECT_FALSE(Exists(tmp_ + "/results/missing.json"));
  EXPECT_NE(ReadAll(tmp_ + "/results/missing.log").find("missing.pcd"), std::string::npos);
  // The scan appears; the rerun runs it alone.
  WriteAll(tmp_ + "/missing.pcd", ReadAll(in_->target));
  const Proc again = Batch(manifest);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("1 already done, 1 to run"), std::string::npos) << again.err;
  EXPECT_TRUE(Exists(tmp_ + "/results/missing.json"));
}

// SIGINT to batch alone: its running scan stops too, nothing partial is left, exit 130.
TEST_F(BatchCli, AnInterruptStopsTheRunningScanAndLeavesNoResult) {
  nlohmann::json slow = FastRecognize(in_->target);
  slow["generations"] = 1000000;
  RunOptions o;
  o.signal = SIGINT;
  o.signal_after_s = 1.5;
  const Proc p = Batch(Manifest({slow}), {}, o);
  EXPECT_EQ(p.code, 130) << p.err;
  EXPECT_LT(p.after_signal, 10.0);
  EXPECT_FALSE(Exists(tmp_ + "/results/target.json"));
  EXPECT_TRUE(FilesContaining(tmp_ + "/results", "tmp").empty());
  // The scan's own process was stopped by the signal batch passed on: its log says so.
  for (int i = 0; i < 50 && ReadAll(tmp_ + "/results/target.log").find("interrupt") == std::string::npos; ++i)
    usleep(100000);
  EXPECT_NE(ReadAll(tmp_ + "/results/target.log").find("interrupt"), std::string::npos)
      << ReadAll(tmp_ + "/results/target.log");
}

TEST_F(BatchCli, BadManifestsAreDataErrorsNamingTheLine) {
  const nlohmann::json ok = FastRecognize(in_->target);
  nlohmann::json no_scan = ok, bad_command = ok, nested = ok, set_by_batch = ok, bad_id = ok;
  no_scan.erase("scan");
  bad_command["command"] = "train";
  nested["crop"] = {1, 2, 3};
  set_by_batch["json"] = "elsewhere.json";
  bad_id["id"] = "../escape";
  const std::vector<std::pair<nlohmann::json, std::string>> cases = {
      {no_scan, "missing \"scan\""},      {bad_command, "\"command\""},
      {nested, "\"crop\""},               {set_by_batch, "\"json\" is set by batch"},
      {bad_id, "result name \"../escape\""}, {ok, "also line 1's"}};
  for (const auto& [line, needle] : cases) {
    const Proc p = Batch(Manifest({ok, line}));
    EXPECT_ONE_ERROR(p, 65, needle);
    EXPECT_NE(p.err.find("scans.jsonl:2:"), std::string::npos) << p.err;
    EXPECT_FALSE(Exists(tmp_ + "/results/target.json")) << "nothing runs: " << needle;
  }
  WriteAll(tmp_ + "/broken.jsonl", "{\"scan\": \n");
  EXPECT_ONE_ERROR(Batch(tmp_ + "/broken.jsonl"), 65, "broken.jsonl:1: not JSON");
  EXPECT_ONE_ERROR(Batch(tmp_ + "/none.jsonl"), 66, "none.jsonl");
  EXPECT_ONE_ERROR(Batch(Manifest({ok}), {"--jobs", "0"}), 64, "--jobs 0");
}

}  // namespace
}  // namespace evorec::clitest
