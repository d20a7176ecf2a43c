// `evorec eval` through CLI11 on the committed default scene (scenes/).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli/command.h"
#include "core/error.h"
#include "core/log.h"

namespace evorec::cli {
namespace {

namespace fs = std::filesystem;

int RunEval(std::vector<std::string> args) {
  CLI::App root{"evorec"};
  Command c = AddEvalCommand(root);
  args.insert(args.begin(), "eval");
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  root.parse(args);
  try {
    return c.run();
  } catch (const Error& e) {
    return int(e.code());
  }
}

class CmdEval : public ::testing::Test {
 protected:
  void SetUp() override {
    log::SetLevel(log::Level::kQuiet);
    dir_ = fs::temp_directory_path() / ("evorec_cmd_eval_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    truth_ = std::string(EVOREC_SOURCE_DIR) + "/scenes/target_truth.json";
    std::ifstream in(truth_);
    gt_ = nlohmann::json::parse(in);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A result holding the ground-truth pose, with the t shifted by dx metres.
  std::string ResultFile(const std::string& name, double dx, const std::string& model = "mug") {
    nlohmann::json d = {{"model", model}, {"score", 0.9}, {"R", gt_["objects"][0]["R"]}, {"t", gt_["objects"][0]["t"]}};
    d["t"][0] = d["t"][0].get<double>() + dx;
    nlohmann::json r = {{"command", "recognize"}, {"status", "ok"}, {"detections", {d}}};
    const auto p = dir_ / name;
    std::ofstream(p) << r.dump();
    return p.string();
  }
  nlohmann::json ReadOut(const std::string& name) {
    std::ifstream in(dir_ / name);
    return nlohmann::json::parse(in);
  }
  fs::path dir_;
  std::string truth_;
  nlohmann::json gt_;
};

TEST_F(CmdEval, PerfectAndShiftedResultsFindTheModelsFromTheTruth) {
  const std::string out = (dir_ / "e.json").string();
  ASSERT_EQ(RunEval({"--truth", truth_, "--result", ResultFile("r.json", 0.0), "--json", out}), 0);
  auto j = ReadOut("e.json");
  EXPECT_TRUE(j["objects"][0]["success"].get<bool>());
  EXPECT_EQ(j["true_positives"].get<int>(), 1);
  // The mug is ~0.11 m across: a 5 cm shift is far beyond 0.1 d.
  ASSERT_EQ(RunEval({"--truth", truth_, "--result", ResultFile("r2.json", 0.05), "--json", out}), 0);
  j = ReadOut("e.json");
  EXPECT_FALSE(j["objects"][0]["success"].get<bool>());
  EXPECT_NEAR(j["objects"][0]["te_m"].get<double>(), 0.05, 1e-9);
  EXPECT_NEAR(j["objects"][0]["add"].get<double>(), 0.05, 1e-6);
}

TEST_F(CmdEval, SummaryOverPairs) {
  const std::string out = (dir_ / "s.json").string();
  ASSERT_EQ(RunEval({"--summary", "--truth", truth_, truth_, truth_, "--result", ResultFile("a.json", 0.0),
                     ResultFile("b.json", 0.001), ResultFile("c.json", 0.0, "ewer"), "--json", out}),
            0);
  const auto j = ReadOut("s.json");
  EXPECT_EQ(j["summary"]["pairs"].get<int>(), 3);
  EXPECT_NEAR(j["summary"]["success_rate"].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_NEAR(j["summary"]["correct_model_rate"].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_EQ(j["pairs"].size(), 3u);
}

TEST_F(CmdEval, SummaryOverFoldersPairsTruthWithResultFiles) {
  fs::create_directories(dir_ / "truth");
  fs::create_directories(dir_ / "results");
  // The truth's "models" field is relative to its own folder: point it back at scenes/models.
  nlohmann::json gt = gt_;
  gt["models"] = (fs::path(EVOREC_SOURCE_DIR) / "scenes" / "models").string();
  for (const char* name : {"s1", "s2"}) std::ofstream(dir_ / "truth" / (std::string(name) + "_truth.json")) << gt.dump();
  fs::rename(ResultFile("x.json", 0.0), dir_ / "results" / "s1_result.json");
  fs::rename(ResultFile("y.json", 0.2), dir_ / "results" / "s2_result.json");
  const std::string out = (dir_ / "f.json").string();
  ASSERT_EQ(RunEval({"--summary", "--truth", (dir_ / "truth").string(), "--result", (dir_ / "results").string(),
                     "--json", out}),
            0);
  const auto j = ReadOut("f.json");
  EXPECT_EQ(j["summary"]["pairs"].get<int>(), 2);
  EXPECT_NEAR(j["summary"]["success_rate"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["summary"]["te_m"]["median"].get<double>(), 0.1, 1e-9);  // of 0 and 0.2
}

TEST_F(CmdEval, ExportsBopCsv) {
  const std::string csv = (dir_ / "r.csv").string();
  ASSERT_EQ(RunEval({"--truth", truth_, "--result", ResultFile("r.json", 0.0), "--json", (dir_ / "e.json").string(),
                     "--bop", csv, "--scene-id", "4", "--im-id", "2"}),
            0);
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, "scene_id,im_id,obj_id,score,R,t,time");
  // mug is the last of the 10 names in alphabetical order; no timing in the result: time -1.
  EXPECT_EQ(row.rfind("4,2,10,0.9,", 0), 0u) << row;
  EXPECT_EQ(row.substr(row.size() - 3), ",-1") << row;
}

TEST_F(CmdEval, BadInputsGiveTheirExitCodes) {
  const std::string r = ResultFile("r.json", 0.0);
  EXPECT_EQ(RunEval({"--truth", (dir_ / "none.json").string(), "--result", r}), 66);
  std::ofstream(dir_ / "broken.json") << "{\"detections\": [";
  EXPECT_EQ(RunEval({"--truth", truth_, "--result", (dir_ / "broken.json").string()}), 65);
  EXPECT_EQ(RunEval({"--truth", truth_, truth_, "--result", r}), 64);
  EXPECT_EQ(RunEval({"--truth", truth_, "--result", r, "--min-visible", "2"}), 64);
}

}  // namespace
}  // namespace evorec::cli
