// `evorec recognize --target ... --out DIR` (throughput mode) end to end: each target's result
// is the one a run of its own gives, also when the device loop searches them in one batch; a
// rerun skips finished targets; a bad target fails alone; options meant for one target and
// clashing result names are usage errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace evorec::clitest {
namespace {

namespace fs = std::filesystem;

class RecognizeManyCli : public CliTest {
 protected:
  // A folder with a copy of the shared target (the mug) and a horse target.
  void SetUp() override {
    CliTest::SetUp();
    folder_ = tmp_ + "/scans";
    fs::create_directories(folder_);
    fs::copy_file(in_->target, folder_ + "/a.pcd");
    const Proc moved =
        Exec({SceneBin(), "-q", "target", "--models", in_->db, "--model", "horse", "--seed", "3",
              "--points", "400", "--out", folder_ + "/b.pcd", "--truth", tmp_ + "/b_truth.json"});
    ASSERT_EQ(moved.code, 0) << moved.err;
  }
  Proc Many(const std::vector<std::string>& targets, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> options = {"--out", tmp_ + "/results"};
    options.insert(options.end(), extra.begin(), extra.end());
    std::vector<std::string> a = RecognizeArgs(targets.front(), options);
    for (size_t i = 1; i < targets.size(); ++i) a.insert(a.end(), {"--target", targets[i]});
    RunOptions o;
    o.timeout_s = 240;
    return Exec(a, o);
  }
  static nlohmann::json WithoutTiming(const std::string& text) {
    nlohmann::json j = nlohmann::json::parse(text);
    j.erase("timing_ms");
    return j;
  }
  std::string folder_;
};

TEST_F(RecognizeManyCli, EachResultIsTheOneOfARunOfItsOwnAndARerunSkipsThem) {
  const Proc p = Many({folder_, in_->target});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.err.find("3 targets, 0 already done, 3 to run"), std::string::npos) << p.err;
  for (const auto& [target, result] : {std::pair{folder_ + "/a.pcd", "a"},
                                       {folder_ + "/b.pcd", "b"},
                                       {in_->target, "target"}}) {
    const Proc alone = Exec(RecognizeArgs(target));
    ASSERT_EQ(alone.code, 0) << alone.err;
    const std::string many = ReadAll(tmp_ + "/results/" + result + ".json");
    EXPECT_EQ(WithoutTiming(many), WithoutTiming(alone.out)) << target;
  }
  EXPECT_EQ(FirstDetection(ReadAll(tmp_ + "/results/b.json")).model, "horse");
  const std::string before = ReadAll(tmp_ + "/results/a.json");
  const Proc again = Many({folder_, in_->target});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("3 targets, 3 already done, 0 to run"), std::string::npos) << again.err;
  EXPECT_EQ(ReadAll(tmp_ + "/results/a.json"), before);
}

// The device loop (OpenCL: PoCL here) searches the targets in one batch; each result is still
// the one of a run of its own.
TEST_F(RecognizeManyCli, DeviceBatchesGiveTheResultsOfRunsOfTheirOwn) {
  const std::vector<std::string> device = {"--backend", "opencl", "--device-loop"};
  const Proc probe = Exec(RecognizeArgs(in_->target, {"--backend", "opencl", "--generations", "1"}));
  if (probe.code != 0) GTEST_SKIP() << "no OpenCL device: " << probe.err;
  WriteAll(folder_ + "/c.pcd", "not a point cloud\n");  // fails alone, outside the batch
  const Proc p = Many({folder_, in_->target}, device);
  EXPECT_ONE_ERROR(p, 65, "1 of 4 targets failed: " + folder_ + "/c.pcd (exit 65)");
  EXPECT_NE(p.err.find("in batches of up to"), std::string::npos) << p.err;
  for (const auto& [target, result] : {std::pair{folder_ + "/a.pcd", "a"},
                                       {folder_ + "/b.pcd", "b"},
                                       {in_->target, "target"}}) {
    const Proc alone = Exec(RecognizeArgs(target, device));
    ASSERT_EQ(alone.code, 0) << alone.err;
    const nlohmann::json many = WithoutTiming(ReadAll(tmp_ + "/results/" + result + ".json"));
    EXPECT_TRUE(many["backend"]["device_loop"].get<bool>());
    EXPECT_EQ(many, WithoutTiming(alone.out)) << target;
  }
}

TEST_F(RecognizeManyCli, ABadTargetFailsAloneAndTheOthersHaveTheirResults) {
  WriteAll(folder_ + "/c.pcd", "not a point cloud\n");
  const Proc p = Many({folder_});
  EXPECT_ONE_ERROR(p, 65, "1 of 3 targets failed: " + folder_ + "/c.pcd (exit 65)");
  EXPECT_NE(p.err.find("c.pcd failed:"), std::string::npos) << p.err;
  EXPECT_TRUE(Exists(tmp_ + "/results/a.json"));
  EXPECT_TRUE(Exists(tmp_ + "/results/b.json"));
  EXPECT_FALSE(Exists(tmp_ + "/results/c.json"));
  // Fixed, the rerun runs only it.
  fs::remove(folder_ + "/c.pcd");
  fs::copy_file(in_->target, folder_ + "/c.pcd");
  const Proc again = Many({folder_});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("2 already done, 1 to run"), std::string::npos) << again.err;
  EXPECT_TRUE(Exists(tmp_ + "/results/c.json"));
}

TEST_F(RecognizeManyCli, OneTargetOptionsClashingNamesAndEmptyFoldersAreRefused) {
  std::vector<std::string> two = RecognizeArgs(folder_ + "/a.pcd");
  two.insert(two.end(), {"--target", folder_ + "/b.pcd"});
  EXPECT_ONE_ERROR(Exec(two), 64, "several targets need --out DIR");
  EXPECT_ONE_ERROR(Exec(RecognizeArgs(folder_)), 66, folder_);  // a folder alone: case 1
  EXPECT_ONE_ERROR(Many({folder_}, {"--json", tmp_ + "/r.json"}), 64, "--json is for one target");
  EXPECT_ONE_ERROR(Many({folder_}, {"--save-aligned", tmp_ + "/r.ply"}), 64,
                   "--save-aligned is for one target");
  EXPECT_ONE_ERROR(Many({folder_, "-"}), 64, "stdin cannot be one of many targets");
  fs::create_directories(tmp_ + "/other");
  fs::copy_file(in_->target, tmp_ + "/other/a.pcd");
  EXPECT_ONE_ERROR(Many({folder_, tmp_ + "/other/a.pcd"}), 64, "would both write");
  fs::create_directories(tmp_ + "/empty");
  EXPECT_ONE_ERROR(Many({tmp_ + "/empty"}), 66, "holds no .pcd, .ply or .xyz cloud");
  EXPECT_FALSE(Exists(tmp_ + "/results/a.json"));
}

}  // namespace
}  // namespace evorec::clitest
