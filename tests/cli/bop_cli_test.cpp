// The BOP commands end to end: `detect --bop-dataset`, `evorec-scene from-bop`, `eval` with BOP's
// metrics on what from-bop wrote, the BOP CSV in the toolkit's format, and bad BOP input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../io/bop_fixture.h"
#include "cli_fixture.h"

namespace evorec::clitest {
namespace {
namespace fs = std::filesystem;

// What the BOP toolkit's inout.load_bop_results accepts, and eval_bop19_pose's time check: the
// exact header, 7 comma-separated fields per row (ints, a float score, 9 + 3 space-separated
// floats, a float time), and one time per (scene_id, im_id), -1 only when unknown everywhere.
::testing::AssertionResult LoadsAsBopResults(const std::string& csv, size_t* rows) {
  std::istringstream in(csv);
  std::string line;
  if (!std::getline(in, line) || line != "scene_id,im_id,obj_id,score,R,t,time")
    return ::testing::AssertionFailure() << "header: '" << line << "'";
  std::map<std::pair<long, long>, double> times;
  *rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() != 7) return ::testing::AssertionFailure() << f.size() << " fields: " << line;
    auto count = [](const std::string& s) {
      std::istringstream n(s);
      size_t k = 0;
      for (double v; n >> v;) ++k;
      return n.eof() ? k : size_t(-1);
    };
    size_t used = 0;
    const long scene = std::stol(f[0], &used);
    if (used != f[0].size()) return ::testing::AssertionFailure() << "scene_id: " << line;
    const long im = std::stol(f[1], &used);
    if (used != f[1].size() || std::stol(f[2]) < 1) return ::testing::AssertionFailure() << line;
    if (count(f[3]) != 1 || count(f[4]) != 9 || count(f[5]) != 3 || count(f[6]) != 1)
      return ::testing::AssertionFailure() << "numbers per field: " << line;
    const double t = std::stod(f[6]);
    const auto key = std::make_pair(scene, im);
    if (times.count(key) && std::abs(times[key] - t) > 0.001)
      return ::testing::AssertionFailure() << "two times for one image: " << line;
    if (!(t > 0 || t == -1)) return ::testing::AssertionFailure() << "time " << t;
    times[key] = t;
    ++*rows;
  }
  return ::testing::AssertionSuccess();
}

class Bop : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    data_ = tmp_ + "/bop";
    scene_dir_ = io::testing::WriteBopDataset(data_).string();
  }
  Proc DetectBop(const std::vector<std::string>& extra) {
    return Exec(
        WithOptions({EvorecBin(), "detect", "--bop-dataset", data_, "--scene-id", "2", "--im-id",
                     "7", "--backend", "cpu", "--seed", "1", "--time-budget-ms", "3000"},
                    extra));
  }
  Proc FromBop(const std::vector<std::string>& extra) {
    return Exec(WithOptions({SceneBin(), "from-bop", "--dataset", data_, "--scene-id", "2",
                             "--im-id", "7", "--out", tmp_ + "/s.pcd", "--truth", tmp_ + "/s.json"},
                            extra));
  }
  std::string data_, scene_dir_;
};

TEST_F(Bop, DetectReadsTheDatasetAndWritesBopRows) {
  const Proc p = DetectBop({"--json", tmp_ + "/r.json", "--bop", tmp_ + "/r.csv"});
  ASSERT_EQ(p.code, 0) << p.err;
  const auto j = nlohmann::json::parse(ReadAll(tmp_ + "/r.json"));
  EXPECT_EQ(j["input"]["points"], 64 * 48);
  EXPECT_EQ(j["input"]["dropped_nan"], 1);  // the one pixel without depth
  EXPECT_EQ(j["input"]["bop"]["scene_id"], 2);
  EXPECT_EQ(j["input"]["bop"]["im_id"], 7);
  size_t rows = 0;
  EXPECT_TRUE(LoadsAsBopResults(ReadAll(tmp_ + "/r.csv"), &rows));
  EXPECT_EQ(rows, j["detections"].size());
}

TEST_F(Bop, BadBopInputIsOneErrorLine) {
  EXPECT_ONE_ERROR(DetectBop({"--scene", tmp_ + "/x.pcd"}), 64, "--scene and --bop-dataset");
  EXPECT_ONE_ERROR(Exec({EvorecBin(), "detect", "--bop-dataset", data_, "--backend", "cpu"}), 64,
                   "--scene-id");
  EXPECT_ONE_ERROR(DetectBop({"--scene-id", "5"}), 66, "scene folder not found");
  EXPECT_ONE_ERROR(DetectBop({"--im-id", "8"}), 66, "000008.png: depth image not found");
  fs::copy_file(scene_dir_ + "/depth/000007.png", scene_dir_ + "/depth/000008.png");
  EXPECT_ONE_ERROR(DetectBop({"--im-id", "8"}), 65, "no entry for image 8");
  io::testing::WriteText(
      fs::path(scene_dir_) / "scene_camera.json",
      "{\"7\": {\"cam_K\": [60, 0, 31.5, 0, 62, 23.5, 0, 0, 1], \"depth_scale\": 0}}");
  EXPECT_ONE_ERROR(DetectBop({}), 65, "depth_scale: expected a number > 0, found 0");
  fs::remove(fs::path(scene_dir_) / "scene_camera.json");
  EXPECT_ONE_ERROR(DetectBop({}), 66, "scene_camera.json");
  EXPECT_ONE_ERROR(FromBop({}), 66, "scene_camera.json");
}

TEST_F(Bop, OutputsNeverReplaceInputs) {
  const std::string depth = scene_dir_ + "/depth/000007.png";
  const std::string before = ReadAll(depth);
  EXPECT_ONE_ERROR(DetectBop({"--json", depth}), 73, "000007.png");
  EXPECT_ONE_ERROR(FromBop({"--truth", data_ + "/models/models_info.json"}), 73,
                   "models_info.json");
  EXPECT_EQ(ReadAll(depth), before);
}

TEST_F(Bop, FromBopThenEvalScoresBopMetrics) {
  const Proc p = FromBop({});
  ASSERT_EQ(p.code, 0) << p.err;
  const auto truth = nlohmann::json::parse(ReadAll(tmp_ + "/s.json"));
  ASSERT_EQ(truth["objects"].size(), 1u);
  EXPECT_EQ(truth["objects"][0]["model"], "obj_000001");
  EXPECT_EQ(truth["objects"][0]["visible_fraction"], 0.75);
  EXPECT_EQ(truth["camera"]["width"], 64);
  EXPECT_EQ(truth["models"], "bop/models");
  const Proc again = FromBop({});
  EXPECT_ONE_ERROR(again, 73, "already exists");
  const Proc info = Exec({EvorecBin(), "info", tmp_ + "/s.pcd"});
  EXPECT_NE(info.out.find("64"), std::string::npos) << info.out;
  // A result that is the truth scores AR 1 on every BOP metric.
  nlohmann::json r = {{"command", "detect"}, {"status", "ok"}, {"timing_ms", {{"total", 12.0}}}};
  r["detections"] = {{{"model", "obj_000001"},
                      {"score", 0.9},
                      {"R", truth["objects"][0]["R"]},
                      {"t", truth["objects"][0]["t"]}}};
  WriteAll(tmp_ + "/r.json", r.dump());
  const Proc e = Exec({EvorecBin(), "eval", "--truth", tmp_ + "/s.json", "--result",
                       tmp_ + "/r.json", "--bop", tmp_ + "/e.csv"});
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["ar"], 1.0);
  EXPECT_EQ(j["ar_vsd"], 1.0);
  EXPECT_EQ(j["ar_mspd"], 1.0);
  EXPECT_NEAR(j["objects"][0]["mssd"].get<double>(), 0.0, 1e-9);
  size_t rows = 0;
  const std::string rows_text = ReadAll(tmp_ + "/e.csv");
  EXPECT_TRUE(LoadsAsBopResults(rows_text, &rows));
  EXPECT_EQ(rows, 1u);
  EXPECT_EQ(rows_text.substr(rows_text.find('\n') + 1, 6), "2,7,1,");  // the truth's BOP ids
  // Without timing_ms the time is unknown: -1, BOP's convention.
  r.erase("timing_ms");
  WriteAll(tmp_ + "/r.json", r.dump());
  ASSERT_EQ(Exec({EvorecBin(), "eval", "--truth", tmp_ + "/s.json", "--result", tmp_ + "/r.json",
                  "--bop", tmp_ + "/e2.csv"})
                .code,
            0);
  const std::string csv = ReadAll(tmp_ + "/e2.csv");
  EXPECT_TRUE(LoadsAsBopResults(csv, &rows));
  EXPECT_EQ(csv.substr(csv.size() - 4), ",-1\n") << csv;
}

TEST_F(Bop, RecognizeWritesOneBopRow) {
  const std::string csv = tmp_ + "/r.csv";
  const Proc p =
      Exec(RecognizeArgs(in_->target, {"--bop", csv, "--bop-scene-id", "3", "--bop-im-id", "4"}));
  ASSERT_EQ(p.code, 0) << p.err;
  size_t rows = 0;
  const std::string text = ReadAll(csv);
  EXPECT_TRUE(LoadsAsBopResults(text, &rows));
  EXPECT_EQ(rows, 1u);
  EXPECT_EQ(text.substr(text.find('\n') + 1, 4), "3,4,");
  EXPECT_ONE_ERROR(Exec(RecognizeArgs(in_->target, {"--bop", in_->target})), 73,
                   fs::path(in_->target).filename().string());
}

TEST_F(Bop, RecognizeReadsTheDataset) {
  const Proc p = Exec({EvorecBin(),
                       "recognize",
                       "--bop-dataset",
                       data_,
                       "--scene-id",
                       "2",
                       "--im-id",
                       "7",
                       "--backend",
                       "cpu",
                       "--particles",
                       "8",
                       "--generations",
                       "5",
                       "--swarms",
                       "1",
                       "--covering",
                       "0",
                       "--multistart-step",
                       "0",
                       "--json",
                       tmp_ + "/r.json",
                       "--bop",
                       tmp_ + "/r.csv"});
  ASSERT_EQ(p.code, 0) << p.err;
  const auto j = nlohmann::json::parse(ReadAll(tmp_ + "/r.json"));
  EXPECT_EQ(j["input"]["bop"]["im_id"], 7);
  EXPECT_EQ(j["detections"][0]["model"], "obj_000001");
  size_t rows = 0;
  EXPECT_TRUE(LoadsAsBopResults(ReadAll(tmp_ + "/r.csv"), &rows));
  EXPECT_EQ(rows, 1u);
  EXPECT_ONE_ERROR(
      Exec({EvorecBin(), "recognize", "--bop-dataset", data_, "--target", in_->target}), 64,
      "--target and --bop-dataset");
}

// ../shared/data/bop-frame: the real frame through detect end to end (loose expectations: a
// thin woven basket, see the data README).
TEST_F(Bop, RealFrameDetectsEndToEnd) {
  const std::string root = std::string(EVOREC_DATA_DIR) + "/bop-frame";
  if (!fs::exists(root + "/test/000000/depth/000010.png")) GTEST_SKIP() << root << " is absent";
  const Proc p = Exec(
      {EvorecBin(), "detect",       "--bop-dataset",    root,    "--scene-id", "0",
       "--im-id",   "10",           "--backend",        "cpu",   "--seed",     "1",
       "--voxel",   "0.004",        "--time-budget-ms", "30000", "--json",     tmp_ + "/r.json",
       "--bop",     tmp_ + "/r.csv"},
      RunOptions{{}, "", 0, 0, 600});
  ASSERT_EQ(p.code, 0) << p.err;
  const auto j = nlohmann::json::parse(ReadAll(tmp_ + "/r.json"));
  EXPECT_GT(j["input"]["points"].get<size_t>() - j["input"]["dropped_nan"].get<size_t>(), 100000u);
  size_t rows = 0;
  EXPECT_TRUE(LoadsAsBopResults(ReadAll(tmp_ + "/r.csv"), &rows));
  EXPECT_EQ(rows, j["detections"].size());
  for (const auto& d : j["detections"]) EXPECT_EQ(d["model"], "obj_000019");
  std::fprintf(stderr, "bop-frame detect: %zu detection(s), %.0f ms\n", rows,
               j["timing_ms"]["total"].get<double>());
}

}  // namespace
}  // namespace evorec::clitest
