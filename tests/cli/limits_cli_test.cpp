// Issue 19, end to end (bad-inputs.md cases 19, 20, 34, 36, 38, 40): options whose work grows
// without bound, seeds that would saturate, clouds beyond the supported range or without shape,
// a planar model, a huge mesh sampling and model names with control characters.
#include <filesystem>
#include <random>

#include "cli_fixture.h"

namespace evorec::clitest {
namespace {
namespace fs = std::filesystem;

class Limits : public CliTest {
 protected:
  Proc Rec(const std::string& target, const std::vector<std::string>& extra = {}, const std::string& db = "") {
    RunOptions o;
    o.timeout_s = 60;
    return Exec(RecognizeArgs(target, extra, db), o);
  }
  Proc Det(const std::vector<std::string>& extra) {
    return Exec(WithOptions({EvorecBin(), "detect", "--models", in_->db, "--scene", in_->target,
                             "--backend", "cpu"},
                            extra));
  }
  Proc SceneTarget(const std::vector<std::string>& extra) {
    return Exec(WithOptions({SceneBin(), "target", "--models", in_->db, "--model", "mug", "--out",
                             tmp_ + "/t.pcd", "--truth", tmp_ + "/t.json", "--points", "800"},
                            extra));
  }
  std::string Xyz(const std::string& name, const std::vector<std::array<double, 3>>& p) {
    std::string text;
    char line[128];
    for (const auto& q : p) {
      std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", q[0], q[1], q[2]);
      text += line;
    }
    WriteAll(tmp_ + "/" + name, text);
    return tmp_ + "/" + name;
  }
  std::vector<std::array<double, 3>> Random(size_t n, double scale, double offset = 0) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<std::array<double, 3>> p(n);
    for (auto& q : p) q = {offset + u(rng) * scale, u(rng) * scale, u(rng) * scale};
    return p;
  }
  bool Warned(const Proc& p, const std::string& phrase) {
    for (const std::string& w : WarningLines(p.err))
      if (w.find(phrase) != std::string::npos) return true;
    return false;
  }
};

// --- case 36 ---
TEST_F(Limits, Case36SeedsThatWouldSaturateAre64) {
  for (const std::string seed : {"-1", "18446744073709551616", "1e26", "0x10"}) {
    EXPECT_ONE_ERROR(Rec(in_->target, {"--seed", seed}), 64, "--seed");
    EXPECT_ONE_ERROR(Det({"--seed", seed}), 64, "--seed");
    EXPECT_ONE_ERROR(SceneTarget({"--seed", seed}), 64, "--seed");
  }
  const Proc p = Rec(in_->target, {"--seed", "18446744073709551615"});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.out.find("\"seed\": 18446744073709551615"), std::string::npos);
}

// --- case 34: work that grows without bound is refused, naming the work ---
TEST_F(Limits, Case34UnboundedWorkIs64NamingIt) {
  EXPECT_ONE_ERROR(Rec(in_->target, {"--multistart-step", "0.001"}), 64, "1080018 ICP starts per model");
  EXPECT_EQ(Rec(in_->target, {"--multistart-step", "0.001", "--refine", "none"}).code, 0);
  EXPECT_ONE_ERROR(Rec(in_->target, {"--particles", "100000", "--swarms", "4096"}), 64,
                   "particles held at once");
  EXPECT_ONE_ERROR(Rec(in_->target, {"--particles", "1000", "--generations", "10000000"}), 64,
                   "pose evaluations per model");
  EXPECT_ONE_ERROR(Det({"--particles", "100000", "--generations", "1000000"}), 64,
                   "pose evaluations per model");
  EXPECT_ONE_ERROR(SceneTarget({"--sensor", "--resolution", "20000 20000"}), 64, "400000000 bins");
  EXPECT_ONE_ERROR(Exec({SceneBin(), "clutter", "--models", in_->db, "--objects", "200", "--points",
                         "50000000", "--out", tmp_ + "/c.pcd", "--truth", tmp_ + "/c.json"}),
                   64, "10000000000 surface samples");
  const Proc p = Rec(in_->target, {"--multistart-step", "0.01"});
  EXPECT_NE(p.err.find("at least 0.11 degrees"), std::string::npos) << p.err;
}

// --- case 40: "points": 1e8 for a mesh model is capped with a warning ---
TEST_F(Limits, Case40HugeMeshSamplingIsCappedWithAWarning) {
  const std::string db = tmp_ + "/db";
  fs::create_directories(db);
  fs::copy_file(in_->db + "/mug.ply", db + "/mug.ply");
  WriteAll(db + "/models.json", R"({"models": [{"name": "mug", "file": "mug.ply", "points": 100000000}]})");
  const Proc p = Rec(in_->target, {}, db);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(Warned(p, "surface samples would need about 2800 MB; sampling 1000000")) << p.err;
  EXPECT_LT(p.seconds, 40.0);
}

// --- case 40: a newline or NUL in a model name does not split or cut a log line ---
TEST_F(Limits, Case40ControlCharactersInModelNamesAreEscaped) {
  const std::string db = tmp_ + "/db";
  fs::create_directories(db);
  fs::copy_file(in_->db + "/mug.ply", db + "/mug.ply");
  fs::copy_file(in_->db + "/horse.ply", db + "/horse.ply");
  WriteAll(db + "/models.json", R"({"models": [{"name": "mu\ng\u0000x", "file": "mug.ply", "points": 600},
    {"name": "horse", "file": "horse.ply", "points": 600, "extra\nerror: fake": 1}]})");
  const Proc p = Rec(in_->target, {}, db);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.err.find("recognized mu\\ng\\0x (fitness"), std::string::npos) << p.err;
  EXPECT_TRUE(ErrorLines(p.err).empty()) << p.err;
  EXPECT_EQ(FirstDetection(p.out).model, std::string("mu\ng\0x", 6));  // the JSON keeps the name
}

// --- case 38: finite coordinates beyond the supported range ---
TEST_F(Limits, Case38CoordinatesBeyondTheSupportedRangeAreSaidSo) {
  EXPECT_ONE_ERROR(Rec(Xyz("far.xyz", Random(500, 1e27, 1e29))), 65, "beyond the supported range");
  EXPECT_ONE_ERROR(Rec(Xyz("int64.xyz", Random(500, 1e12, 9e18))), 65, "the largest is 9e+18 m");
  // One far outlier among good points: a warning, and the run goes on (case 17).
  auto p = Random(500, 0.1);
  p.push_back({1e29, 0, 0});
  const Proc r = Rec(Xyz("outlier.xyz", p));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Warned(r, "1 of 501 points lie beyond the supported range")) << r.err;
}

// --- case 19: no shape to recognize: warned, no hang, no NaN ---
TEST_F(Limits, Case19IdenticalDuplicatedOrTinyTargetsWarn) {
  const Proc same = Rec(Xyz("same.xyz", std::vector<std::array<double, 3>>(10000, {0.1, 0.2, 0.3})));
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_TRUE(Warned(same, "all 10000 points are identical")) << same.err;
  EXPECT_EQ(same.out.find("NaN"), std::string::npos);
  auto twice = Random(1000, 0.1);
  twice.insert(twice.end(), twice.begin(), twice.end());
  const Proc dup = Rec(Xyz("twice.xyz", twice));
  ASSERT_EQ(dup.code, 0) << dup.err;
  EXPECT_TRUE(Warned(dup, "1000 of 2000 points are duplicates")) << dup.err;
  const Proc tiny = Rec(Xyz("tiny.xyz", Random(1000, 1e-30)));
  ASSERT_EQ(tiny.code, 0) << tiny.err;
  EXPECT_TRUE(Warned(tiny, "below 1 micrometre")) << tiny.err;
  const Proc fine = Rec(in_->target);
  EXPECT_FALSE(Warned(fine, "target:")) << fine.err;
}

// --- case 20: a planar model ---
TEST_F(Limits, Case20PlanarModelWarnsPoseAmbiguous) {
  const std::string db = tmp_ + "/db";
  fs::create_directories(db);
  std::string plate;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 20; ++j) plate += std::to_string(i * 0.004) + " " + std::to_string(j * 0.004) + " 0\n";
  WriteAll(db + "/plate.xyz", plate);
  fs::copy_file(in_->db + "/mug.ply", db + "/mug.ply");
  const Proc p = Rec(in_->target, {}, db);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(Warned(p, "model plate: pose ambiguous: all its points lie in one plane")) << p.err;
  EXPECT_FALSE(Warned(p, "model mug: pose ambiguous")) << p.err;
}

// --- a readable unit for tiny sizes ---
TEST_F(Limits, DetectVoxelInAReadableUnit) {
  const Proc p = Det({"--voxel", "1e-12", "--generations", "2", "--particles", "8"});
  EXPECT_EQ(p.err.find("0.000000"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("voxel 1e-12 m"), std::string::npos) << p.err;
  EXPECT_ONE_ERROR(Det({"--voxel", "-1e-12"}), 64, "--voxel -1e-12 is invalid");
}

}  // namespace
}  // namespace evorec::clitest
