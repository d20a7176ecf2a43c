// `evorec recognize` end to end: bad-inputs.md's file cases, bad options, outputs, odd paths,
// NaN/outlier/offset robustness, backend faults, the time budget and SIGINT/SIGTERM.
#include <signal.h>

#include <cstdio>
#include <filesystem>

#include "bad_files.h"
#include "cli_fixture.h"
#include "core/cloud.h"
#include "io/cloud_io.h"

namespace evorec::clitest {
namespace {
namespace fs = std::filesystem;

class Recognize : public CliTest {
 protected:
  Proc Rec(const std::string& target, const std::vector<std::string>& extra = {},
           const RunOptions& o = {}) {
    return Exec(RecognizeArgs(target, extra), o);
  }
  std::string Write(const std::string& name, const std::string& bytes) {
    const std::string p = tmp_ + "/" + name;
    WriteAll(p, bytes);
    return p;
  }
  Pose12 Baseline() { return FirstDetection(ReadAll(in_->result)); }
  // Same model and the same pose within `deg` / `m` as the fixture's result.
  void ExpectSameAsBaseline(const Proc& p, double deg = 1e-6, double m = 1e-7) {
    ASSERT_EQ(p.code, 0) << p.err;
    const Pose12 a = FirstDetection(p.out), b = Baseline();
    EXPECT_EQ(a.model, b.model);
    EXPECT_LE(RotationDeg(a.R, b.R), deg);
    EXPECT_LE(Distance(a.t, b.t), m);
  }
  bool HaveOpenCL() {
    static const bool have =
        Exec(RecognizeArgs(in_->target, {"--backend", "opencl", "--generations", "1"})).code == 0;
    return have;
  }
};

// --- files (cases 1, 2, 3, 6, 7) ---
TEST_F(Recognize, MissingTargetIs66) { EXPECT_ONE_ERROR(Rec(tmp_ + "/nope.pcd"), 66, "nope.pcd"); }
TEST_F(Recognize, TargetDirectoryIs66) { EXPECT_ONE_ERROR(Rec(tmp_), 66, tmp_); }
TEST_F(Recognize, MissingModelFolderIs66) {
  EXPECT_ONE_ERROR(Exec(RecognizeArgs(in_->target, {}, tmp_ + "/nodb")), 66, "nodb");
}
TEST_F(Recognize, ModelsJsonNumberBeyondDoubleIs65) {  // fuzz_models_json: was "internal", 70
  const std::string db = tmp_ + "/db";
  std::filesystem::create_directories(db);
  std::filesystem::copy_file(in_->db + "/mug.ply", db + "/mug.ply");
  WriteAll(db + "/models.json",
           R"({"models": [{"name": "mug", "file": "mug.ply", "points": 1e999999}]})");
  EXPECT_ONE_ERROR(Exec(RecognizeArgs(in_->target, {}, db)), 65, "models.json");
}
TEST_F(Recognize, EmptyFileIs65) {
  const Proc p = Rec(Write("empty.pcd", ""));
  EXPECT_ONE_ERROR(p, 65, "empty.pcd");
  EXPECT_NE(p.err.find("empty file"), std::string::npos) << p.err;
}
TEST_F(Recognize, PngRenamedPlyIs65AndSaysPng) {
  const Proc p = Rec(Write("image.ply", PngBytes()));
  EXPECT_ONE_ERROR(p, 65, "image.ply");
  EXPECT_NE(p.err.find("PNG"), std::string::npos) << p.err;
}
TEST_F(Recognize, PlyNamedPcdIs65AndSaysPly) {
  const Proc p = Rec(Write("cloud.pcd", PlyAscii()));
  EXPECT_ONE_ERROR(p, 65, "cloud.pcd");
  EXPECT_NE(p.err.find("PLY"), std::string::npos) << p.err;
}
TEST_F(Recognize, FourBillionPointClaimIs65BeforeAllocating) {
  const Proc p = Rec(Write("huge.pcd", HugeClaimPcd()));
  EXPECT_ONE_ERROR(p, 65, "huge.pcd");
  EXPECT_LT(p.seconds, 10.0);
}
TEST_F(Recognize, TruncatedBinaryPcdIs65) {
  const Proc p = Rec(Write("short.pcd", TruncatedPcd()));
  EXPECT_ONE_ERROR(p, 65, "short.pcd");
  EXPECT_NE(p.err.find("expected"), std::string::npos) << p.err;
}
TEST_F(Recognize, TruncatedBinaryPlyIs65) {
  EXPECT_ONE_ERROR(Rec(Write("short.ply", TruncatedPly())), 65, "short.ply");
}

// --- options (case 24) ---
struct BadOption {
  std::vector<std::string> args;
  const char* option;
};
TEST_F(Recognize, BadOptionsAre64NamingTheOption) {
  const std::vector<BadOption> cases = {{{"--field-voxel", "-0.01"}, "--field-voxel"},
                                        {{"--field-voxel", "nan"}, "--field-voxel"},
                                        {{"--particles", "0"}, "--particles"},
                                        {{"--particles", "nan"}, "--particles"},
                                        {{"--generations", "0"}, "--generations"},
                                        {{"--time-budget-ms", "-5"}, "--time-budget-ms"},
                                        {{"--time-budget-ms", "nan"}, "--time-budget-ms"},
                                        {{"--backend", "gpu"}, "--backend"},
                                        {{"--method", "annealing"}, "annealing"},
                                        {{"--refine", "magic"}, "--refine"},
                                        {{"--min-score", "2"}, "--min-score"}};
  for (const BadOption& c : cases) {
    SCOPED_TRACE(c.args[0] + " " + c.args[1]);
    EXPECT_ONE_ERROR(Rec(in_->target, c.args), 64, c.option);
  }
}

// --- outputs (case 25) ---
TEST_F(Recognize, JsonIntoMissingFolderIs73) {
  EXPECT_ONE_ERROR(Rec(in_->target, {"--json", tmp_ + "/no/such/dir/out.json"}), 73, "out.json");
}
TEST_F(Recognize, JsonUnderARegularFileIs73) {
  const std::string f = Write("plain", "x");
  EXPECT_ONE_ERROR(Rec(in_->target, {"--json", f + "/out.json"}), 73, "out.json");
}
TEST_F(Recognize, JsonEqualToTargetIs73AndTargetUntouched) {
  const std::string copy = tmp_ + "/t.pcd";
  fs::copy_file(in_->target, copy);
  const std::string before = ReadAll(copy);
  EXPECT_ONE_ERROR(Rec(copy, {"--json", copy}), 73, "t.pcd");
  EXPECT_EQ(ReadAll(copy), before);
}
TEST_F(Recognize, SaveAlignedEqualToTargetIs73AndTargetUntouched) {
  const std::string copy = tmp_ + "/t.pcd";
  fs::copy_file(in_->target, copy);
  const std::string before = ReadAll(copy);
  EXPECT_ONE_ERROR(Rec(copy, {"--save-aligned", copy}), 73, "t.pcd");
  EXPECT_EQ(ReadAll(copy), before);
}
TEST_F(Recognize, InjectedWriteFaultKeepsOldOutputAndLeavesNothingPartial) {
  const std::string out = Write("out.json", "OLD");
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "file_write:1"}};
  const Proc p = Rec(in_->target, {"--json", out}, o);
  EXPECT_TRUE(p.code == 74 || p.code == 73) << p.code << " " << p.err;
  EXPECT_ONE_ERROR(p, p.code, "out.json");
  EXPECT_EQ(ReadAll(out), "OLD");
  EXPECT_EQ(FilesContaining(tmp_, "out.json").size(), 1u) << "a temporary file was left behind";
}
TEST_F(Recognize, JsonFileGetsTheSameResultAsStdout) {
  const std::string out = tmp_ + "/r.json";
  const Proc p = Rec(in_->target, {"--json", out});
  ASSERT_EQ(p.code, 0) << p.err;
  const Pose12 a = FirstDetection(ReadAll(out)), b = Baseline();
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.R, b.R);
}

// --- the PCL baseline, both consensus variants ---
TEST_F(Recognize, FpfhMethodsFindTheHorseAndSayWhichMethodRan) {
  const std::string target = tmp_ + "/horse.pcd", truth = tmp_ + "/horse.json";
  const Proc g = Exec({SceneBin(), "-q", "target", "--models", in_->db, "--model", "horse",
                       "--seed", "2", "--points", "1500", "--out", target, "--truth", truth});
  ASSERT_EQ(g.code, 0) << g.err;
  for (const char* method : {"fpfh", "fpfh-prerejective"}) {
    const std::string result = tmp_ + "/" + method + ".json";
    const Proc p = Rec(target, {"--method", method, "--json", result});
    if (p.code == 69) GTEST_SKIP() << "this build has no PCL baseline: " << p.err;
    ASSERT_EQ(p.code, 0) << method << ": " << p.err;
    EXPECT_NE(ReadAll(result).find(std::string("\"method\": \"") + method + "\""),
              std::string::npos);
    EXPECT_EQ(FirstDetection(ReadAll(result)).model, "horse") << method;
    const Proc e =
        Exec({EvorecBin(), "eval", "--models", in_->db, "--truth", truth, "--result", result});
    ASSERT_EQ(e.code, 0) << e.err;
    EXPECT_NE(e.out.find("\"recall\": 1.0"), std::string::npos)
        << method << ": pose off the truth\n"
        << e.out;
  }
}

// --- paths (case 26) ---
TEST_F(Recognize, PathWithSpacesWorks) {
  fs::create_directories(tmp_ + "/a dir");
  fs::copy_file(in_->target, tmp_ + "/a dir/my target.pcd");
  ExpectSameAsBaseline(Rec(tmp_ + "/a dir/my target.pcd"));
}
TEST_F(Recognize, NonAsciiPathWorks) {
  fs::create_directories(tmp_ + "/données");
  fs::copy_file(in_->target, tmp_ + "/données/点群_é.pcd");
  ExpectSameAsBaseline(Rec(tmp_ + "/données/点群_é.pcd"));
}
TEST_F(Recognize, SymlinkedTargetAndModelFolderWork) {
  fs::create_symlink(in_->target, tmp_ + "/link.pcd");
  fs::create_directory_symlink(in_->db, tmp_ + "/dblink");
  ExpectSameAsBaseline(Exec(RecognizeArgs(tmp_ + "/link.pcd", {}, tmp_ + "/dblink")));
}
TEST_F(Recognize, StdinTargetWorks) {
  RunOptions o;
  o.stdin_file = in_->target;
  ExpectSameAsBaseline(Rec("-", {}, o));
}

// --- robustness (cases 16, 17, 18) ---
TEST_F(Recognize, NanPointsInADensePcdGiveThePrefilteredResult) {
  Cloud c = io::ReadCloud(in_->target);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Cloud dirty;
  for (size_t i = 0; i < c.size(); ++i) {
    dirty.points.push_back(c.points[i]);
    if (i % 7 == 0) dirty.points.push_back(Point(nan, nan, nan));
    if (i % 11 == 0) dirty.points.push_back(Point(c.points[i].x(), nan, 0.f));
  }
  // HEIGHT 1 with no organisation: a file that declares itself dense.
  const std::string path = tmp_ + "/nan.pcd";
  io::WriteCloud(path, dirty, io::Format::kPcdBinary);
  const Proc p = Rec(path);
  ExpectSameAsBaseline(p);
  const nlohmann::json j = nlohmann::json::parse(p.out);
  EXPECT_EQ(j["input"]["dropped_nan"].get<size_t>(), dirty.size() - c.size());
}
TEST_F(Recognize, OneOutlierAt1e30DoesNotChangeTheResult) {
  Cloud c = io::ReadCloud(in_->target);
  c.points.insert(c.points.begin() + long(c.size() / 2), Point(1e30f, 1e30f, -1e30f));
  const std::string path = tmp_ + "/outlier.pcd";
  io::WriteCloud(path, c, io::Format::kPcdBinary);
  const Proc p = Rec(path);
  ASSERT_EQ(p.code, 0) << p.err;
  const Pose12 a = FirstDetection(p.out), b = Baseline();
  EXPECT_EQ(a.model, b.model);
  // One point in 1500 may move the subsample; the pose must stay where it was.
  EXPECT_LT(RotationDeg(a.R, b.R), 1.0);
  EXPECT_LT(Distance(a.t, b.t), 0.002);
  EXPECT_FALSE(WarningLines(p.err).empty()) << "the outlier should be reported: " << p.err;
}
// Case 18: the same scene and models 1e6 m from zero. Readers keep a double origin (the files
// hold double coordinates), so the pose is the origin's pose moved by o, to the millimetre.
TEST_F(Recognize, SceneAndModelsAt1e6MetresGiveTheOriginPose) {
  const Eigen::Vector3d o(1e6, -1e6, 1e6);
  const std::string db = ShiftedDatabase(tmp_ + "/db", o);
  for (const char* m : {"mug", "horse", "box_cube"})  // the same vertices, 1e6 m away: as doubles
    ASSERT_NE(ReadAll(db + "/" + m + ".ply").find("property double x"), std::string::npos);
  const std::string target = tmp_ + "/far.pcd";
  Cloud far = io::ReadCloud(in_->target);
  far.origin += o;
  io::WriteCloud(target, far, io::Format::kPcdBinary);
  ASSERT_NE(ReadAll(target).find("SIZE 8 8 8"), std::string::npos);
  const Proc p = Exec(RecognizeArgs(target, {}, db));
  ASSERT_EQ(p.code, 0) << p.err;
  const Pose12 a = FirstDetection(p.out), b = Baseline();
  EXPECT_EQ(a.model, b.model);
  EXPECT_LT(RotationDeg(a.R, b.R), 1.0);
  // p_scene = R (x + o) + t' = R x + t + o  =>  t' = t + o - R o.
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = b.R[size_t(i)];
  const Eigen::Vector3d t_expected = Eigen::Vector3d(b.t[0], b.t[1], b.t[2]) + o - R * o;
  EXPECT_LT(Distance(a.t, {t_expected.x(), t_expected.y(), t_expected.z()}), 0.002);
  // --save-aligned lands on the far target, in double precision.
  const std::string aligned = tmp_ + "/aligned.pcd";
  ASSERT_EQ(Exec(RecognizeArgs(target, {"--save-aligned", aligned}, db)).code, 0);
  const Cloud al = io::ReadCloud(aligned);
  EXPECT_LT((Centroid(al) - Centroid(io::ReadCloud(target))).norm(), 0.05);
}
// Only the target far away (models at zero): the pose carries the whole offset.
TEST_F(Recognize, TargetAt1e6MetresWithModelsAtZeroGivesTheShiftedPose) {
  const Eigen::Vector3d o(-3e6, 2e6, 5e5);
  Cloud far = io::ReadCloud(in_->target);
  far.origin += o;
  const std::string target = tmp_ + "/far.xyz";
  io::WriteCloud(target, far);
  const Proc p = Rec(target);
  ASSERT_EQ(p.code, 0) << p.err;
  const Pose12 a = FirstDetection(p.out), b = Baseline();
  EXPECT_EQ(a.model, b.model);
  EXPECT_LT(RotationDeg(a.R, b.R), 1.0);
  EXPECT_LT(Distance(a.t, {b.t[0] + o.x(), b.t[1] + o.y(), b.t[2] + o.z()}), 0.002);
}

// --- backends and faults (F1, F2, F5, F9) ---
TEST_F(Recognize, CudaBackendWithoutCudaIs69) {
  if (Rec(in_->target, {"--backend", "cuda", "--generations", "1"}).code == 0)
    GTEST_SKIP() << "a CUDA device is usable here";
  EXPECT_ONE_ERROR(Rec(in_->target, {"--backend", "cuda"}), 69, "CUDA");
}
TEST_F(Recognize, OpenCLBuildFaultIs70WithTheBuildLog) {
  if (!HaveOpenCL()) GTEST_SKIP() << "no usable OpenCL device";
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "opencl_build:1"}};
  const Proc p = Rec(in_->target, {"--backend", "opencl"}, o);
  EXPECT_ONE_ERROR(p, 70, "build");
  EXPECT_NE(p.err.find("log"), std::string::npos) << p.err;
}
TEST_F(Recognize, OpenCLBuildFaultUnderAutoFallsBackWithAWarning) {
  if (!HaveOpenCL()) GTEST_SKIP() << "no usable OpenCL device";
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "opencl_build:1"}};
  const Proc p = Rec(in_->target, {"--backend", "auto"}, o);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(ErrorLines(p.err).empty()) << p.err;
  EXPECT_FALSE(WarningLines(p.err).empty()) << p.err;
  EXPECT_EQ(FirstDetection(p.out).model, Baseline().model);
}
TEST_F(Recognize, DeviceAllocFaultRetriesOrIs75NamingTheStage) {
  if (!HaveOpenCL()) GTEST_SKIP() << "no usable OpenCL device";
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "device_alloc:1"}};
  const Proc p = Rec(in_->target, {"--backend", "opencl", "--json", tmp_ + "/r.json"}, o);
  if (p.code == 0) {
    EXPECT_TRUE(ErrorLines(p.err).empty()) << p.err;
    EXPECT_EQ(FirstDetection(ReadAll(tmp_ + "/r.json")).model, Baseline().model);
  } else {
    EXPECT_ONE_ERROR(p, 75, "alloc");
    EXPECT_FALSE(Exists(tmp_ + "/r.json"));
  }
}
TEST_F(Recognize, HostAllocFaultIs75OrRecovered) {
  RunOptions o;
  o.env = {{"EVOREC_FAULT", "host_alloc:1"}};
  const Proc p = Rec(in_->target, {"--json", tmp_ + "/r.json"}, o);
  if (p.code != 0) {
    EXPECT_ONE_ERROR(p, 75, "memory");
    EXPECT_FALSE(Exists(tmp_ + "/r.json"));
  }
}
TEST_F(Recognize, TimeBudgetReturnsBestSoFarWithStatusTimeout) {
  const Proc p = Rec(in_->target, {"--time-budget-ms", "1", "--generations", "100000"});
  ASSERT_EQ(p.code, 0) << p.err;
  const nlohmann::json j = nlohmann::json::parse(p.out);
  EXPECT_EQ(j["status"], "timeout");
  EXPECT_FALSE(j["detections"].empty());
  EXPECT_LT(p.seconds, 20.0);
}

// --- interruption (F7) ---
void ExpectStopsOn(int sig, const std::string& tmp) {
  RunOptions o;
  o.signal = sig;
  o.signal_after_s = 1.5;
  o.signal_after_cpu_s = 0.5;  // searching, however loaded the machine
  const std::string out = tmp + "/r.json";
  const Proc p =
      // A day's budget: a search this long is refused without one (case 34).
      Exec(RecognizeArgs(SharedInputs().target, {"--generations", "10000000", "--time-budget-ms",
                                                 "86400000", "--json", out}),
           o);
  EXPECT_EQ(p.code, 130) << p.err;
  EXPECT_GE(p.after_signal, 0.0);
  // Time spent waiting for a CPU on a loaded machine is not the child's (Proc::starved).
  EXPECT_LT(p.OwnSecondsAfterSignal(), 1.0)
      << "took " << p.after_signal << " s to stop, " << p.starved_after_signal
      << " s of it waiting for a CPU";
  EXPECT_FALSE(Exists(out));
  EXPECT_TRUE(FilesContaining(tmp, "r.json").empty());
}
TEST_F(Recognize, SigintDuringSearchStopsWithin1sExit130NoOutput) { ExpectStopsOn(SIGINT, tmp_); }
TEST_F(Recognize, SigtermDuringSearchStopsWithin1sExit130NoOutput) { ExpectStopsOn(SIGTERM, tmp_); }

// A huge swarm: one generation's fitness batch takes seconds, so a per-generation poll is not
// enough (it took ~1.6 s). `grace` "0" turns the watchdog off, proving the cooperative path
// (the CPU fitness polls per pose); the default keeps it as the backstop.
void ExpectHugeSwarmStops(const std::string& tmp, const std::string& grace) {
  RunOptions o;
  o.signal = SIGTERM;
  o.signal_after_s = 1.0;
  o.signal_after_cpu_s = 1.0;  // in the huge batches, however loaded the machine
  if (!grace.empty()) o.env = {{"EVOREC_INTERRUPT_GRACE_S", grace}};
  const std::string out = tmp + "/r.json", aligned = tmp + "/aligned.pcd";
  const Proc p = Exec(RecognizeArgs(SharedInputs().target,
                                    {"--time-budget-ms", "86400000", "--particles", "100000", "--swarms", "4", "--generations",
                                     "1000", "--search-points", "1000", "--max-points", "1000",
                                     "--json", out, "--save-aligned", aligned}),
                      o);
  EXPECT_EQ(p.code, 130) << p.err;
  EXPECT_GE(p.after_signal, 0.0);
  // Time spent waiting for a CPU on a loaded machine is not the child's (Proc::starved).
  EXPECT_LT(p.OwnSecondsAfterSignal(), 1.0)
      << "took " << p.after_signal << " s to stop, " << p.starved_after_signal
      << " s of it waiting for a CPU";
  std::fprintf(stderr, "huge swarm, grace '%s': stopped %.3f s after SIGTERM (%.3f s waiting)\n",
               grace.c_str(), p.after_signal, p.starved_after_signal);
  if (grace == "0") {
    EXPECT_EQ(p.err.find("without waiting"), std::string::npos) << p.err;
  }
  EXPECT_FALSE(Exists(out));
  EXPECT_FALSE(Exists(aligned));
  EXPECT_TRUE(FilesContaining(tmp, "r.json").empty());
  EXPECT_TRUE(FilesContaining(tmp, "aligned").empty());
}
TEST_F(Recognize, SigtermDuringAHugeSwarmStopsWithin1sCooperatively) {
  ExpectHugeSwarmStops(tmp_, "0");
}
TEST_F(Recognize, SigtermDuringAHugeSwarmStopsWithin1sWithTheWatchdog) {
  ExpectHugeSwarmStops(tmp_, "");
}

}  // namespace
}  // namespace evorec::clitest
