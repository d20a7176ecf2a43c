// `evorec-scene` and `evorec detect` end to end: missing inputs, bad options, outputs that
// cannot or must not be written (old files untouched, nothing partial), odd paths, repeatability,
// and for detect the time budget and SIGINT.
#include <signal.h>

#include <cstdio>

#include <filesystem>

#include "bad_files.h"
#include "cli_fixture.h"
#include "core/cloud.h"
#include "io/cloud_io.h"
#include "io/organized_pcd.h"

namespace evorec::clitest {
namespace {
namespace fs = std::filesystem;

class Scene : public CliTest {
 protected:
  Proc Target(const std::string& out, const std::string& truth, const std::vector<std::string>& extra = {},
              const RunOptions& o = {}, const std::string& db = "") {
    return Exec(WithOptions({SceneBin(), "target", "--models", db.empty() ? in_->db : db, "--model", "mug",
                            "--out", out, "--truth", truth, "--points", "800", "--seed", "2"},
                           extra),
               o);
  }
};

TEST_F(Scene, MissingModelFolderIs66) {
  EXPECT_ONE_ERROR(Target(tmp_ + "/t.pcd", tmp_ + "/t.json", {}, {}, tmp_ + "/nodb"), 66, "nodb");
  EXPECT_FALSE(Exists(tmp_ + "/t.pcd"));
}
TEST_F(Scene, EmptyModelFileIs65) {
  fs::create_directories(tmp_ + "/db");
  WriteAll(tmp_ + "/db/mug.ply", "");
  EXPECT_ONE_ERROR(Target(tmp_ + "/t.pcd", tmp_ + "/t.json", {}, {}, tmp_ + "/db"), 65, "mug.ply");
}
TEST_F(Scene, BrokenModelsJsonIs65) {
  fs::create_directories(tmp_ + "/db");
  fs::copy_file(in_->db + "/mug.ply", tmp_ + "/db/mug.ply");
  WriteAll(tmp_ + "/db/models.json", "{\"models\": [ {\"name\": \"mug\", ");
  EXPECT_ONE_ERROR(Target(tmp_ + "/t.pcd", tmp_ + "/t.json", {}, {}, tmp_ + "/db"), 65, "models.json");
}
TEST_F(Scene, BadOptionsAre64) {
  const std::vector<std::pair<std::vector<std::string>, const char*>> cases = {
      {{"--noise", "nan"}, "--noise"},         {{"--noise", "-1"}, "--noise"},
      {{"--voxel", "-0.01"}, "--voxel"},       {{"--voxel", "nan"}, "--voxel"},
      {{"--occlusion", "2"}, "--occlusion"},   {{"--points", "0"}, "--points"},
      {{"--dropout", "1.5"}, "--dropout"},     {{"--model", "teapot"}, "teapot"},
      {{"--fov", "60 abc"}, "--fov"},          {{"--noise-kind", "pink"}, "--noise-kind"}};
  for (const auto& [args, option] : cases) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    EXPECT_ONE_ERROR(Target(tmp_ + "/t.pcd", tmp_ + "/t.json", args), 64, option);
    EXPECT_FALSE(Exists(tmp_ + "/t.pcd"));
  }
}
TEST_F(Scene, OutUnderARegularFileIs73) {
  WriteAll(tmp_ + "/plain", "x");
  EXPECT_ONE_ERROR(Target(tmp_ + "/plain/t.pcd", tmp_ + "/t.json"), 73, "t.pcd");
  EXPECT_FALSE(Exists(tmp_ + "/t.json"));
}
TEST_F(Scene, OutEqualToTruthIs64) {  // bad-inputs.md case 29: two outputs naming one file
  EXPECT_ONE_ERROR(Target(tmp_ + "/same.pcd", tmp_ + "/same.pcd"), 64, "name the same file");
  EXPECT_FALSE(Exists(tmp_ + "/same.pcd"));
}
TEST_F(Scene, OutEqualToAModelIs73AndModelUntouched) {
  fs::create_directories(tmp_ + "/db");
  for (const auto& e : fs::directory_iterator(in_->db)) fs::copy_file(e.path(), tmp_ + "/db/" + e.path().filename().string());
  const std::string before = ReadAll(tmp_ + "/db/mug.ply");
  const Proc p = Target(tmp_ + "/db/mug.ply", tmp_ + "/t.json", {"--force"}, {}, tmp_ + "/db");
  EXPECT_ONE_ERROR(p, 73, "mug.ply");
  EXPECT_EQ(ReadAll(tmp_ + "/db/mug.ply"), before);
}
TEST_F(Scene, ExistingOutputWithoutForceIs73AndUntouched) {
  WriteAll(tmp_ + "/t.pcd", "OLD");
  EXPECT_ONE_ERROR(Target(tmp_ + "/t.pcd", tmp_ + "/t.json"), 73, "t.pcd");
  EXPECT_EQ(ReadAll(tmp_ + "/t.pcd"), "OLD");
}
TEST_F(Scene, WriteFaultLeavesOldFilesAndNothingPartial) {
  WriteAll(tmp_ + "/t.pcd", "OLD");
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "file_write:1"}};
  const Proc p = Target(tmp_ + "/t.pcd", tmp_ + "/t.json", {"--force"}, o);
  EXPECT_TRUE(p.code == 74 || p.code == 73) << p.code << " " << p.err;
  EXPECT_ONE_ERROR(p, p.code, "t.pcd");
  EXPECT_EQ(ReadAll(tmp_ + "/t.pcd"), "OLD");
  EXPECT_FALSE(Exists(tmp_ + "/t.json"));
  EXPECT_EQ(FilesContaining(tmp_, "t.").size(), 1u) << "a temporary file was left behind";
}
TEST_F(Scene, OddPathsWorkAndTheSameSeedIsByteIdentical) {
  fs::create_directories(tmp_ + "/a b/ç");
  const std::string a = tmp_ + "/a b/ç/scan 1.pcd", b = tmp_ + "/a b/ç/scan 2.pcd";
  ASSERT_EQ(Target(a, tmp_ + "/a b/ç/gt 1.json").code, 0);
  ASSERT_EQ(Target(b, tmp_ + "/a b/ç/gt 2.json").code, 0);
  EXPECT_EQ(ReadAll(a), ReadAll(b));
  const Proc info = Exec({EvorecBin(), "info", a});
  EXPECT_EQ(info.code, 0) << info.err;
}

// detect: runs once the detect command is in the binary.
// Case 18 through the whole chain: models 1e6 m from zero -> evorec-scene target (a far scan and
// a truth in file coordinates) -> recognize -> eval: success, sub-millimetre TE, as at the origin.
TEST_F(Scene, FarModelsGiveAFarTargetThatRecognizeAndEvalGetRight) {
  const Eigen::Vector3d o(1e6, -1e6, 1e6);
  const std::string db = ShiftedDatabase(tmp_ + "/db", o);
  const std::string target = tmp_ + "/t.pcd", truth = tmp_ + "/t.json", result = tmp_ + "/r.json";
  ASSERT_EQ(Target(target, truth, {"--model", "horse", "--points", "1500"}, {}, db).code, 0);
  const Cloud t = io::ReadCloud(target);
  EXPECT_LT((Centroid(t) - o).norm(), 1.0) << "the scan lies at the models' place";
  const Proc r = Exec(RecognizeArgs(target, {"--json", result}, db));
  ASSERT_EQ(r.code, 0) << r.err;
  const Proc e = Exec({EvorecBin(), "eval", "--models", db, "--truth", truth, "--result", result});
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  ASSERT_EQ(j["objects"].size(), 1u) << e.out;
  EXPECT_TRUE(j["objects"][0]["success"].get<bool>()) << e.out;
  EXPECT_LT(j["objects"][0]["te_m"].get<double>(), 0.002) << e.out;
  EXPECT_LT(j["objects"][0]["add"].get<double>(), 0.003) << e.out;
}

class Detect : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    // `evorec detect --help` exits 0 even without detect (the root's help): look for --scene.
    if (Exec({EvorecBin(), "detect", "--help"}).out.find("--scene") == std::string::npos)
      GTEST_SKIP() << "this evorec binary has no detect command (layer not built yet)";
  }
  Proc Det(const std::string& scene, const std::vector<std::string>& extra = {}, const RunOptions& o = {}) {
    return Exec(WithOptions({EvorecBin(), "detect", "--models", in_->db, "--scene", scene, "--backend", "cpu",
                            "--seed", "1"},
                           extra),
               o);
  }
  std::string Write(const std::string& name, const std::string& bytes) {
    WriteAll(tmp_ + "/" + name, bytes);
    return tmp_ + "/" + name;
  }
};

TEST_F(Detect, MissingSceneIs66) { EXPECT_ONE_ERROR(Det(tmp_ + "/none.pcd"), 66, "none.pcd"); }
TEST_F(Detect, EmptySceneIs65) { EXPECT_ONE_ERROR(Det(Write("e.pcd", "")), 65, "e.pcd"); }
TEST_F(Detect, WrongMagicIs65) { EXPECT_ONE_ERROR(Det(Write("p.ply", PngBytes())), 65, "p.ply"); }
TEST_F(Detect, HugeClaimIs65) { EXPECT_ONE_ERROR(Det(Write("h.pcd", HugeClaimPcd())), 65, "h.pcd"); }
TEST_F(Detect, TruncatedIs65) { EXPECT_ONE_ERROR(Det(Write("t.pcd", TruncatedPcd())), 65, "t.pcd"); }
TEST_F(Detect, BadOptionsAre64) {
  const std::vector<std::pair<std::vector<std::string>, const char*>> cases = {
      {{"--min-score", "2"}, "--min-score"}, {{"--min-score", "nan"}, "--min-score"},
      {{"--max-instances", "-1"}, "--max-instances"}, {{"--backend", "gpu"}, "--backend"},
      {{"--method", "annealing"}, "annealing"}, {{"--voxel", "0"}, "--voxel"},
      {{"--voxel", "-0.01"}, "--voxel"},        {{"--voxel", "nan"}, "--voxel"},
      {{"--max-range", "-1"}, "--max-range"},   {{"--particles", "0"}, "--particles"},
      {{"--max-clutter", "-0.1"}, "--max-clutter"},
      {{"--max-clutter", "nan"}, "--max-clutter"},
      {{"--continuation-angle", "91"}, "--continuation-angle"},
      {{"--continuation-angle", "-1"}, "--continuation-angle"},
      {{"--continuation-tol", "-1"}, "--continuation-tol"},
      {{"--continuation-tol", "inf"}, "--continuation-tol"},
      {{"--veil-incidence", "120"}, "--veil-incidence"},
      {{"--unobserved-incidence", "nan"}, "--unobserved-incidence"},
      {{"--unobserved-incidence", "x"}, "--unobserved-incidence"}};
  for (const auto& [args, option] : cases) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    EXPECT_ONE_ERROR(Det(in_->target, args), 64, option);
  }
}
TEST_F(Detect, JsonEqualToSceneIs73AndSceneUntouched) {
  const std::string s = tmp_ + "/s.pcd";
  fs::copy_file(in_->target, s);
  const std::string before = ReadAll(s);
  EXPECT_ONE_ERROR(Det(s, {"--json", s}), 73, "s.pcd");
  EXPECT_EQ(ReadAll(s), before);
}
TEST_F(Detect, SaveLabelsEqualToSceneIs73AndSceneUntouched) {
  const std::string s = tmp_ + "/s.pcd";
  fs::copy_file(in_->target, s);
  const std::string before = ReadAll(s);
  EXPECT_ONE_ERROR(Det(s, {"--save-labels", s}), 73, "s.pcd");
  EXPECT_EQ(ReadAll(s), before);
}
TEST_F(Detect, WriteFaultKeepsOldOutputAndLeavesNothingPartial) {
  const std::string out = Write("d.json", "OLD");
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "file_write:1"}};
  const Proc p = Det(in_->target, {"--json", out}, o);
  EXPECT_TRUE(p.code == 74 || p.code == 73) << p.code << " " << p.err;
  EXPECT_ONE_ERROR(p, p.code, "d.json");
  EXPECT_EQ(ReadAll(out), "OLD");
  EXPECT_EQ(FilesContaining(tmp_, "d.json").size(), 1u);
}
TEST_F(Detect, TimeBudgetGivesStatusTimeout) {
  const Proc p = Det(in_->target, {"--time-budget-ms", "1", "--generations", "100000"});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(nlohmann::json::parse(p.out)["status"], "timeout");
  EXPECT_LT(p.seconds, 20.0);
}
// --method fpfh replaces the swarms with FPFH + geometric consistency, --method both adds its
// hypotheses to the swarms'; the result names what ran, and both find the mug.
TEST_F(Detect, FpfhAndBothMethodsFindTheMugAndSayWhichRan) {
  for (const auto& [method, name] :
       {std::pair{"fpfh", "fpfh-gc"}, {"both", "pso-global+fpfh-gc"}}) {
    const Proc p = Det(in_->target, {"--method", method});
    if (p.code == 69) GTEST_SKIP() << "this build has no PCL baseline: " << p.err;
    ASSERT_EQ(p.code, 0) << method << ": " << p.err;
    const nlohmann::json j = nlohmann::json::parse(p.out);
    EXPECT_EQ(j["method"], name);
    ASSERT_FALSE(j["detections"].empty()) << method;
    EXPECT_EQ(j["detections"][0]["model"], "mug") << method;
  }
}
// --compete / --no-compete: the accepted regions proposed again with every model (more
// swarms: the competition's own) or not; on the small scene both find the mug.
TEST_F(Detect, CompeteAndNoCompeteFindTheMug) {
  std::vector<int> swarms;
  for (const char* flag : {"--compete", "--no-compete"}) {
    const Proc p = Det(in_->target, {flag, "--method", "pso"});
    ASSERT_EQ(p.code, 0) << flag << ": " << p.err;
    const nlohmann::json j = nlohmann::json::parse(p.out);
    ASSERT_FALSE(j["detections"].empty()) << flag;
    EXPECT_EQ(j["detections"][0]["model"], "mug") << flag;
    swarms.push_back(j["search"]["swarms"].get<int>());
  }
  EXPECT_GT(swarms[0], swarms[1]);
}
// Verification's terms reach the detector: their opt-in values find the mug; with the
// continuation rule off and no clutter allowed, every detection has none.
TEST_F(Detect, VerificationTermFlagsReachTheDetector) {
  const Proc found = Det(in_->target, {"--method", "pso", "--continuation-angle", "45",
                                       "--continuation-tol", "1", "--veil-incidence", "75",
                                       "--unobserved-incidence", "60", "--max-clutter", "0.12"});
  ASSERT_EQ(found.code, 0) << found.err;
  const nlohmann::json f = nlohmann::json::parse(found.out);
  ASSERT_FALSE(f["detections"].empty());
  EXPECT_EQ(f["detections"][0]["model"], "mug");
  const Proc strict =
      Det(in_->target, {"--method", "pso", "--continuation-angle", "0", "--max-clutter", "0"});
  ASSERT_EQ(strict.code, 0) << strict.err;
  const nlohmann::json s = nlohmann::json::parse(strict.out);  // outlives the loop over it
  for (const auto& d : s["detections"]) EXPECT_EQ(d["clutter_fraction"].get<double>(), 0.0);
}
// The depth filter (the default) on an organized PCD (a 64 x 48 depth image: a plane at 1 m
// beside one at 1.2 m, a column of flying pixels between them): the 48 flying pixels are
// dropped and reported; with --no-depth-filter, or on an unorganized scan, nothing is.
TEST_F(Detect, DepthFilterDropsTheFlyingPixelsOfAnOrganizedScanOnly) {
  Cloud image;
  for (size_t y = 0; y < 48; ++y)
    for (size_t x = 0; x < 64; ++x) {
      const double z = x < 32 ? 1.0 : x == 32 ? (y % 2 ? 1.05 : 1.15) : 1.2;
      const Eigen::Vector3d ray((double(x) - 32) / 570.0, (double(y) - 24) / 570.0, 1.0);
      image.points.push_back((z * ray).cast<float>());
    }
  image.sensor_origin = Eigen::Vector3d::Zero();
  const std::string organized = tmp_ + "/organized.pcd";
  io::WriteOrganizedPcd(organized, image, 64, 48);
  const std::vector<std::string> quick = {"--method", "pso", "--rounds", "1", "--generations", "3",
                                          "--viewpoint", "0 0 0"};
  auto flying = [&](const std::string& scene, const std::string& flag) {
    std::vector<std::string> args = quick;
    if (!flag.empty()) args.push_back(flag);
    const Proc p = Det(scene, args);
    EXPECT_EQ(p.code, 0) << flag << ": " << p.err;
    return p.code == 0 ? nlohmann::json::parse(p.out)["input"]["dropped_flying"].get<int>() : -1;
  };
  EXPECT_EQ(flying(organized, ""), 48);
  EXPECT_EQ(flying(organized, "--depth-filter"), 48);
  EXPECT_EQ(flying(organized, "--no-depth-filter"), 0);
  EXPECT_EQ(flying(in_->target, ""), 0);
  EXPECT_EQ(flying(in_->target, "--depth-filter"), 0);
}
// Cases 16 and 17 for detect: NaN points and one point at 1e30 leave the detections as they were.
TEST_F(Detect, NanPointsAndA1e30OutlierDoNotChangeTheDetections) {
  const Proc base = Det(in_->target);
  ASSERT_EQ(base.code, 0) << base.err;
  Cloud c = io::ReadCloud(in_->target);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < c.size(); i += 9) c.points[i] = Point(nan, nan, nan);
  const Cloud clean = [&] {
    Cloud k = c;
    DropNonFinite(k);
    return k;
  }();
  io::WriteCloud(tmp_ + "/clean.pcd", clean, io::Format::kPcdBinary);
  io::WriteCloud(tmp_ + "/nan.pcd", c, io::Format::kPcdBinary);
  Cloud far = clean;
  far.points.push_back(Point(1e30f, -1e30f, 1e30f));
  io::WriteCloud(tmp_ + "/far.pcd", far, io::Format::kPcdBinary);
  const Proc a = Det(tmp_ + "/clean.pcd"), b = Det(tmp_ + "/nan.pcd"), f = Det(tmp_ + "/far.pcd");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  ASSERT_EQ(f.code, 0) << f.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out),
                       jf = nlohmann::json::parse(f.out);
  EXPECT_EQ(ja["detections"], jb["detections"]) << "NaN points changed the detections";
  ASSERT_EQ(jf["detections"].size(), ja["detections"].size()) << f.out;
  for (size_t i = 0; i < ja["detections"].size(); ++i) {
    const Pose12 x = FirstDetection(nlohmann::json{{"detections", {ja["detections"][i]}}}.dump());
    const Pose12 y = FirstDetection(nlohmann::json{{"detections", {jf["detections"][i]}}}.dump());
    EXPECT_EQ(x.model, y.model);
    EXPECT_LT(RotationDeg(x.R, y.R), 1.0);
    EXPECT_LT(Distance(x.t, y.t), 0.002);
  }
  EXPECT_FALSE(jf["warnings"].empty()) << "the far point should be warned about";
}
// Case 18 for detect: the scene (and, second, the models too) 1e6 m away give the same
// detections moved by the offset, and --save-labels keeps the far coordinates in double.
TEST_F(Detect, SceneAt1e6MetresGivesTheOriginDetectionsShifted) {
  const Proc base = Det(in_->target);
  ASSERT_EQ(base.code, 0) << base.err;
  const nlohmann::json jb = nlohmann::json::parse(base.out);
  ASSERT_FALSE(jb["detections"].empty()) << base.out;
  const Eigen::Vector3d o(1e6, -1e6, 2e6);
  Cloud far = io::ReadCloud(in_->target);
  far.origin += o;
  if (far.sensor_origin) *far.sensor_origin += o;
  io::WriteCloud(tmp_ + "/far.pcd", far, io::Format::kPcdBinary);
  const std::string db = ShiftedDatabase(tmp_ + "/db", o);
  const std::string labels = tmp_ + "/labels.ply";
  const Proc scene_far = Det(tmp_ + "/far.pcd", {"--save-labels", labels});
  const Proc both_far = Exec(WithOptions({EvorecBin(), "detect", "--models", db, "--scene", tmp_ + "/far.pcd",
                                          "--backend", "cpu", "--seed", "1"},
                                         {}));
  for (const Proc* p : {&scene_far, &both_far}) {
    ASSERT_EQ(p->code, 0) << p->err;
    const nlohmann::json jf = nlohmann::json::parse(p->out);
    ASSERT_EQ(jf["detections"].size(), jb["detections"].size()) << p->out;
    const bool models_far = p == &both_far;
    for (size_t i = 0; i < jb["detections"].size(); ++i) {
      const Pose12 x = FirstDetection(nlohmann::json{{"detections", {jb["detections"][i]}}}.dump());
      const Pose12 y = FirstDetection(nlohmann::json{{"detections", {jf["detections"][i]}}}.dump());
      EXPECT_EQ(x.model, y.model);
      EXPECT_LT(RotationDeg(x.R, y.R), 1.0);
      // p = R x + t  =>  with the scene at +o: t + o; with the models at +o too: t + o - R o.
      Eigen::Matrix3d R;
      for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = x.R[size_t(k)];
      const Eigen::Vector3d t = Eigen::Vector3d(x.t[0], x.t[1], x.t[2]) + o - (models_far ? Eigen::Vector3d(R * o) : Eigen::Vector3d::Zero());
      EXPECT_LT(Distance(y.t, {t.x(), t.y(), t.z()}), 0.003) << (models_far ? "models far too" : "scene far");
    }
  }
  const std::string ply = ReadAll(labels);
  EXPECT_NE(ply.find("property double x"), std::string::npos);
}
// F7 with a huge swarm: one generation's batch takes seconds; the CPU fitness polls per pose.
TEST_F(Detect, SigtermDuringAHugeSwarmStopsWithin1sCooperatively) {
  RunOptions o;
  o.signal = SIGTERM;
  o.signal_after_s = 1.0;
  o.signal_after_cpu_s = 1.0;                   // in the huge batches, however loaded the machine
  o.env = {{"EVOREC_INTERRUPT_GRACE_S", "0"}};  // no watchdog: the cooperative path alone
  const std::string out = tmp_ + "/d.json", labels = tmp_ + "/labels.ply", bop = tmp_ + "/d.csv";
  const Proc p = Det(in_->target, {"--time-budget-ms", "86400000", "--generations", "1000", "--particles", "20000", "--swarms", "16", "--json", out,
                                   "--save-labels", labels, "--bop", bop},
                     o);
  EXPECT_EQ(p.code, 130) << p.err;
  EXPECT_GE(p.after_signal, 0.0);
  // Time spent waiting for a CPU on a loaded machine is not the child's (Proc::starved).
  EXPECT_LT(p.OwnSecondsAfterSignal(), 1.0)
      << "took " << p.after_signal << " s to stop, " << p.starved_after_signal
      << " s of it waiting for a CPU";
  std::fprintf(stderr, "detect huge swarm: stopped %.3f s after SIGTERM (%.3f s waiting)\n",
               p.after_signal, p.starved_after_signal);
  EXPECT_FALSE(Exists(out));
  EXPECT_FALSE(Exists(labels));
  EXPECT_FALSE(Exists(bop));
  for (const char* part : {"d.json", "labels", "d.csv", ".tmp"})
    EXPECT_TRUE(FilesContaining(tmp_, part).empty()) << part;
}
TEST_F(Detect, StdinSceneWorks) {
  RunOptions o;
  o.stdin_file = in_->target;
  const Proc p = Det("-", {"--time-budget-ms", "3000"}, o);
  EXPECT_EQ(p.code, 0) << p.err;
}
TEST_F(Detect, SigintStopsWithin1sExit130NoPartialFiles) {
  RunOptions o;
  o.signal = SIGINT;
  o.signal_after_s = 1.5;
  o.signal_after_cpu_s = 0.5;  // detecting, however loaded the machine
  const std::string out = tmp_ + "/d.json", labels = tmp_ + "/labels.ply";
  const Proc p = Det(in_->target, {"--time-budget-ms", "86400000", "--generations", "1000000", "--particles", "200", "--swarms", "8", "--json", out, "--save-labels", labels}, o);
  if (p.code == 0) GTEST_SKIP() << "detect finished within 1 s; nothing to interrupt";
  EXPECT_EQ(p.code, 130) << p.err;
  EXPECT_LT(p.OwnSecondsAfterSignal(), 1.0)
      << "took " << p.after_signal << " s, " << p.starved_after_signal << " s waiting for a CPU";
  EXPECT_FALSE(Exists(out));
  EXPECT_FALSE(Exists(labels));
}

}  // namespace
}  // namespace evorec::clitest
