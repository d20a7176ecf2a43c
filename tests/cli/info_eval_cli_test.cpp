// `evorec info` and `evorec eval` end to end: missing/empty/wrong-magic/huge/truncated inputs,
// odd paths and stdin, bad options, and outputs that cannot or must not be written.
#include <filesystem>

#include "bad_files.h"
#include "cli_fixture.h"
#include "core/cloud.h"
#include "io/cloud_io.h"

namespace evorec::clitest {
namespace {
namespace fs = std::filesystem;

class Info : public CliTest {
 protected:
  Proc InfoOf(const std::string& path, const RunOptions& o = {}) {
    return Exec({EvorecBin(), "info", "--json", path}, o);
  }
  std::string Write(const std::string& name, const std::string& bytes) {
    WriteAll(tmp_ + "/" + name, bytes);
    return tmp_ + "/" + name;
  }
  size_t Points(const Proc& p) { return nlohmann::json::parse(p.out).at("points").get<size_t>(); }
};

TEST_F(Info, MissingFileIs66) { EXPECT_ONE_ERROR(InfoOf(tmp_ + "/gone.ply"), 66, "gone.ply"); }
TEST_F(Info, DirectoryIs66) { EXPECT_ONE_ERROR(InfoOf(tmp_), 66, tmp_); }
TEST_F(Info, EmptyFileIs65) {
  const Proc p = InfoOf(Write("e.ply", ""));
  EXPECT_ONE_ERROR(p, 65, "e.ply");
  EXPECT_NE(p.err.find("empty file"), std::string::npos) << p.err;
}
TEST_F(Info, PngRenamedPlyIs65) {
  const Proc p = InfoOf(Write("pic.ply", PngBytes()));
  EXPECT_ONE_ERROR(p, 65, "pic.ply");
  EXPECT_NE(p.err.find("PNG"), std::string::npos) << p.err;
}
TEST_F(Info, PlyNamedPcdIs65) {
  const Proc p = InfoOf(Write("c.pcd", PlyAscii()));
  EXPECT_ONE_ERROR(p, 65, "c.pcd");
  EXPECT_NE(p.err.find("PLY"), std::string::npos) << p.err;
}
TEST_F(Info, FourBillionPointClaimIs65) {
  const Proc p = InfoOf(Write("huge.pcd", HugeClaimPcd()));
  EXPECT_ONE_ERROR(p, 65, "huge.pcd");
  EXPECT_NE(p.err.find("300"), std::string::npos) << "should say what the file has: " << p.err;
}
TEST_F(Info, TruncatedPcdIs65) {
  const Proc p = InfoOf(Write("t.pcd", TruncatedPcd()));
  EXPECT_ONE_ERROR(p, 65, "t.pcd");
  EXPECT_NE(p.err.find("expected"), std::string::npos) << p.err;
}
TEST_F(Info, TruncatedPlyIs65) { EXPECT_ONE_ERROR(InfoOf(Write("t.ply", TruncatedPly())), 65, "t.ply"); }
TEST_F(Info, OddPathsSymlinksAndStdinWork) {
  fs::create_directories(tmp_ + "/sp ace/ünï");
  const std::string odd = tmp_ + "/sp ace/ünï/点 云.pcd";
  fs::copy_file(in_->target, odd);
  fs::create_symlink(odd, tmp_ + "/link.pcd");
  const Proc a = InfoOf(in_->target), b = InfoOf(odd), c = InfoOf(tmp_ + "/link.pcd");
  RunOptions o;
  o.stdin_file = in_->target;
  const Proc d = InfoOf("-", o);
  for (const Proc* p : {&a, &b, &c, &d}) {
    ASSERT_EQ(p->code, 0) << p->err;
    EXPECT_EQ(Points(*p), Points(a));
  }
}
TEST_F(Info, NanPointsAreCounted) {
  Cloud c;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.points = {Point(0, 0, 0), Point(nan, nan, nan), Point(1, 2, 3), Point(nan, 0, 0)};
  const std::string path = tmp_ + "/n.pcd";
  io::WriteCloud(path, c, io::Format::kPcdAscii);
  const Proc p = InfoOf(path);
  ASSERT_EQ(p.code, 0) << p.err;
  const nlohmann::json j = nlohmann::json::parse(p.out);
  EXPECT_EQ(j["nan_points"], 2);
  EXPECT_EQ(j["finite_points"], 2);
  EXPECT_EQ(j["dense"], false);
}

// `evorec X --help` exits 0 even without X (the root's help): look for X's own option.
bool HaveEval() { return Exec({EvorecBin(), "eval", "--help"}).out.find("--truth") != std::string::npos; }

class Eval : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    if (!HaveEval()) GTEST_SKIP() << "this evorec binary has no eval command (layer not built)";
  }
  Proc EvalOf(const std::string& truth, const std::string& result, const std::vector<std::string>& extra = {},
              const RunOptions& o = {}) {
    std::vector<std::string> a = {EvorecBin(), "eval", "--truth", truth, "--result", result};
    a.insert(a.end(), extra.begin(), extra.end());
    return Exec(a, o);
  }
  // A truth file in tmp_ that finds the shared models (its "models" is relative to itself).
  std::string TruthCopy(const std::string& name = "gt.json") {
    nlohmann::json j = nlohmann::json::parse(ReadAll(in_->truth));
    j["models"] = in_->db;
    WriteAll(tmp_ + "/" + name, j.dump());
    return tmp_ + "/" + name;
  }
  std::string Write(const std::string& name, const std::string& bytes) {
    WriteAll(tmp_ + "/" + name, bytes);
    return tmp_ + "/" + name;
  }
};

TEST_F(Eval, ResultAtTheTruePoseSucceeds) {
  const nlohmann::json gt = nlohmann::json::parse(ReadAll(in_->truth));
  nlohmann::json r = {{"command", "recognize"}, {"status", "ok"}, {"detections", nlohmann::json::array()}};
  r["detections"].push_back({{"model", gt["objects"][0]["model"]}, {"score", 1.0},
                             {"R", gt["objects"][0]["R"]}, {"t", gt["objects"][0]["t"]}});
  const Proc p = EvalOf(TruthCopy(), Write("true.json", r.dump()));
  ASSERT_EQ(p.code, 0) << p.err;
  const nlohmann::json j = nlohmann::json::parse(p.out);
  EXPECT_TRUE(j["objects"][0]["success"].get<bool>()) << p.out;
}
TEST_F(Eval, MissingTruthIs66) { EXPECT_ONE_ERROR(EvalOf(tmp_ + "/no.json", in_->result), 66, "no.json"); }
TEST_F(Eval, MissingResultIs66) { EXPECT_ONE_ERROR(EvalOf(TruthCopy(), tmp_ + "/nr.json"), 66, "nr.json"); }
TEST_F(Eval, EmptyTruthIs65) { EXPECT_ONE_ERROR(EvalOf(Write("e.json", ""), in_->result), 65, "e.json"); }
TEST_F(Eval, PngNamedJsonIs65) {
  EXPECT_ONE_ERROR(EvalOf(TruthCopy(), Write("r.json", PngBytes())), 65, "r.json");
}
TEST_F(Eval, TruncatedResultIs65NamingTheLine) {
  const std::string r = ReadAll(in_->result);
  const Proc p = EvalOf(TruthCopy(), Write("r.json", r.substr(0, r.size() / 2)));
  EXPECT_ONE_ERROR(p, 65, "r.json");
  EXPECT_NE(p.err.find("line"), std::string::npos) << p.err;
}
TEST_F(Eval, NumberBeyondDoubleIs65) {  // fuzz_truth_json: was "internal", 70
  EXPECT_ONE_ERROR(EvalOf(Write("gt.json", R"({"objects": [], "x": 1e999999})"), in_->result), 65, "gt.json");
}
TEST_F(Eval, TruthWithoutObjectsIs65NamingTheKey) {
  EXPECT_ONE_ERROR(EvalOf(Write("gt.json", R"({"cloud": "x.pcd", "models": "."})"), in_->result), 65,
                   "objects");
}
TEST_F(Eval, ResultWithABadRotationIs65) {
  nlohmann::json j = nlohmann::json::parse(ReadAll(in_->result));
  j["detections"][0]["R"] = {1, 0, 0};
  j["detections"][0].erase("T");
  EXPECT_ONE_ERROR(EvalOf(TruthCopy(), Write("r.json", j.dump())), 65, "R");
}
TEST_F(Eval, BadOptionsAre64) {
  const std::vector<std::pair<std::vector<std::string>, const char*>> cases = {
      {{"--threshold", "0"}, "--threshold"},   {{"--threshold", "nan"}, "--threshold"},
      {{"--min-visible", "2"}, "--min-visible"}, {{"--min-visible", "nan"}, "--min-visible"},
      {{"--frobnicate"}, "--frobnicate"}};
  const std::string gt = TruthCopy();
  for (const auto& [args, option] : cases) {
    SCOPED_TRACE(args[0]);
    EXPECT_ONE_ERROR(EvalOf(gt, in_->result, args), 64, option);
  }
}
TEST_F(Eval, JsonEqualToInputIs73AndInputUntouched) {
  const std::string gt = TruthCopy();
  const std::string before = ReadAll(gt);
  EXPECT_ONE_ERROR(EvalOf(gt, in_->result, {"--json", gt}), 73, "gt.json");
  EXPECT_EQ(ReadAll(gt), before);
}
TEST_F(Eval, JsonUnderARegularFileIs73) {
  const std::string f = Write("plain", "x");
  EXPECT_ONE_ERROR(EvalOf(TruthCopy(), in_->result, {"--json", f + "/e.json"}), 73, "e.json");
}
TEST_F(Eval, WriteFaultKeepsOldOutput) {
  const std::string out = Write("e.json", "OLD");
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "file_write:1"}};
  const Proc p = EvalOf(TruthCopy(), in_->result, {"--json", out}, o);
  EXPECT_TRUE(p.code == 74 || p.code == 73) << p.code << " " << p.err;
  EXPECT_ONE_ERROR(p, p.code, "e.json");
  EXPECT_EQ(ReadAll(out), "OLD");
  EXPECT_EQ(FilesContaining(tmp_, "e.json").size(), 1u);
}
TEST_F(Eval, OddPathsWork) {
  fs::create_directories(tmp_ + "/é v");
  const std::string gt = TruthCopy("é v/真 值.json");
  fs::create_symlink(in_->result, tmp_ + "/res link.json");
  const Proc p = EvalOf(gt, tmp_ + "/res link.json");
  EXPECT_EQ(p.code, 0) << p.err;
}

}  // namespace
}  // namespace evorec::clitest
