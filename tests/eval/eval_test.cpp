// Evaluation metrics, matching and readers on hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "eval/bop.h"
#include "eval/eval.h"

namespace evorec::eval {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Two points at (+-L, 0, 0): diameter 2L; a turn by theta about z through the centroid moves
// each by 2 L sin(theta / 2), so ADD = 2 L sin(theta / 2) and ADD/d = sin(theta / 2).
EvalModel Bar(const std::string& name, bool symmetric = false) {
  EvalModel m;
  m.name = name;
  m.points = {Point(-0.1f, 0, 0), Point(0.1f, 0, 0)};
  m.diameter = 0.2;
  m.symmetric = symmetric;
  return m;
}

ModelMap Models() { return {{"a", Bar("a")}, {"b", Bar("b")}, {"s", Bar("s", true)}}; }

Pose At(double x, double y, double yaw_deg = 0) {
  Pose p;
  p.R = Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.t = Eigen::Vector3d(x, y, 0.5);
  return p;
}

Truth OneObject(const std::string& model, const Pose& pose) {
  Truth t;
  t.path = "gt.json";
  t.objects.push_back({model, pose, 1.0});
  return t;
}

Result Recognized(const std::string& model, const Pose& pose) {
  Result r;
  r.path = "r.json";
  r.command = "recognize";
  r.detections.push_back({model, 0.9, pose});
  return r;
}

TEST(Eval, PerfectResultIsASuccess) {
  const SceneEval s = Evaluate(OneObject("a", At(0.1, 0)), Recognized("a", At(0.1, 0)), Models());
  ASSERT_EQ(s.objects.size(), 1u);
  const ObjectEval& e = s.objects[0];
  EXPECT_TRUE(e.correct_model);
  EXPECT_TRUE(e.success);
  EXPECT_NEAR(e.re_deg, 0.0, 1e-6);
  EXPECT_NEAR(e.te_m, 0.0, 1e-12);
  EXPECT_NEAR(e.add, 0.0, 1e-12);
  EXPECT_EQ(s.true_positives, 1u);
  EXPECT_DOUBLE_EQ(s.f1, 1.0);
}

TEST(Eval, TenDegreesOffPassesAndTwelveFailsOnAddOverDiameter) {
  for (double deg : {10.0, 12.0}) {
    const SceneEval s = Evaluate(OneObject("a", At(0, 0)), Recognized("a", At(0, 0, deg)), Models());
    const ObjectEval& e = s.objects[0];
    EXPECT_NEAR(e.re_deg, deg, 1e-9);
    EXPECT_NEAR(e.te_m, 0.0, 1e-12);  // the turn is about the centroid
    EXPECT_NEAR(e.add, 0.2 * std::sin(deg / 2 * kDeg), 1e-7);
    EXPECT_NEAR(e.add_rel, std::sin(deg / 2 * kDeg), 1e-6);  // 0.0872 and 0.1045
    EXPECT_EQ(e.success, deg == 10.0);
    EXPECT_EQ(s.false_positives, deg == 10.0 ? 0u : 1u);
    EXPECT_EQ(s.false_negatives, deg == 10.0 ? 0u : 1u);
  }
}

TEST(Eval, SwappedModelIsNotCorrect) {
  const SceneEval s = Evaluate(OneObject("a", At(0, 0)), Recognized("b", At(0, 0)), Models());
  EXPECT_FALSE(s.objects[0].correct_model);
  EXPECT_FALSE(s.objects[0].success);
  EXPECT_EQ(*s.objects[0].detected_model, "b");
}

TEST(Eval, SymmetricModelsSucceedOnAddS) {
  // A half-turn maps the bar onto itself: ADD = mean distance 0.2 (each end swaps), ADD-S = 0.
  const SceneEval sym = Evaluate(OneObject("s", At(0, 0)), Recognized("s", At(0, 0, 180)), Models());
  EXPECT_NEAR(sym.objects[0].add, 0.2, 1e-7);
  EXPECT_NEAR(sym.objects[0].adds, 0.0, 1e-7);
  EXPECT_TRUE(sym.objects[0].success);
  const SceneEval plain = Evaluate(OneObject("a", At(0, 0)), Recognized("a", At(0, 0, 180)), Models());
  EXPECT_FALSE(plain.objects[0].success);
}

TEST(Eval, NothingDetectedIsAFalseNegative) {
  Result r;
  r.command = "recognize";
  const SceneEval s = Evaluate(OneObject("a", At(0, 0)), r, Models());
  EXPECT_FALSE(s.objects[0].detected_model.has_value());
  EXPECT_EQ(s.false_negatives, 1u);
  EXPECT_EQ(s.false_positives, 0u);
  EXPECT_DOUBLE_EQ(s.precision, 0.0);
  EXPECT_DOUBLE_EQ(s.recall, 0.0);
}

TEST(Eval, SceneWithThreeInstancesAndOneFalsePositive) {
  Truth t;
  t.objects = {{"a", At(0, 0), 0.1}, {"a", At(0.3, 0), 0.6}, {"b", At(0, 0.3), 0.7}};
  Result r;
  r.command = "detect";
  r.detections = {{"a", 0.9, At(0.3, 0, 2)},  // instance 1, 2 degrees off: TP
                  {"b", 0.8, At(0, 0.3)},     // instance 2: TP
                  {"a", 0.7, At(1.0, 1.0)}};  // nowhere near an "a": FP; instance 0 is FN
  const SceneEval s = Evaluate(t, r, Models());
  EXPECT_EQ(s.true_positives, 2u);
  EXPECT_EQ(s.false_positives, 1u);
  EXPECT_EQ(s.false_negatives, 1u);
  EXPECT_NEAR(s.precision, 2.0 / 3, 1e-12);
  EXPECT_NEAR(s.recall, 2.0 / 3, 1e-12);
  EXPECT_NEAR(s.f1, 2.0 / 3, 1e-12);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_FALSE(s.objects[0].success);
  EXPECT_TRUE(s.objects[1].success);
  EXPECT_NEAR(s.objects[1].re_deg, 2.0, 1e-9);
  EXPECT_TRUE(s.objects[2].success);

  // Instance 0 is barely visible (0.1): with --min-visible 0.5 it is no longer a false negative.
  EvalOptions o;
  o.min_visible = 0.5;
  const SceneEval lax = Evaluate(t, r, Models(), o);
  EXPECT_EQ(lax.true_positives, 2u);
  EXPECT_EQ(lax.false_positives, 1u);
  EXPECT_EQ(lax.false_negatives, 0u);
  EXPECT_DOUBLE_EQ(lax.recall, 1.0);
  // At 0.65 instance 1 (0.6) is matched but not required: it counts neither way.
  o.min_visible = 0.65;
  const SceneEval laxer = Evaluate(t, r, Models(), o);
  EXPECT_EQ(laxer.true_positives, 1u);
  EXPECT_EQ(laxer.false_positives, 1u);
  EXPECT_EQ(laxer.false_negatives, 0u);
}

TEST(Eval, GreedyMatchingGoesByScore) {
  Truth t;
  t.objects = {{"a", At(0, 0), 1.0}};
  Result r;
  r.command = "detect";
  r.detections = {{"a", 0.2, At(0, 0)}, {"a", 0.9, At(0.001, 0)}};
  const SceneEval s = Evaluate(t, r, Models());
  EXPECT_EQ(s.true_positives, 1u);
  EXPECT_EQ(s.false_positives, 1u);
  EXPECT_NEAR(s.objects[0].score, 0.9, 1e-12) << "the higher-scored detection takes the instance";
}

TEST(Eval, SummaryMeanMedianAndSuccessRate) {
  std::vector<SceneEval> evals;
  for (double deg : {0.0, 4.0, 12.0})
    evals.push_back(Evaluate(OneObject("a", At(0, 0)), Recognized("a", At(0, 0, deg)), Models()));
  const auto j = Summarize(evals);
  EXPECT_EQ(j["pairs"].get<size_t>(), 3u);
  EXPECT_NEAR(j["success_rate"].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_NEAR(j["re_deg"]["mean"].get<double>(), 16.0 / 3, 1e-6);
  EXPECT_NEAR(j["re_deg"]["median"].get<double>(), 4.0, 1e-6);
  EXPECT_EQ(j["true_positives"].get<size_t>(), 2u);
}

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("evorec_eval_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::filesystem::path dir_;
};

ExitCode CodeOf(const std::function<void()>& f, std::string* message) {
  try {
    f();
  } catch (const Error& e) {
    *message = e.what();
    return e.code();
  }
  return ExitCode::kOk;
}

TEST_F(Files, ReadersNameTheLineOrTheKey) {
  std::string msg;
  const std::string bad = Write("bad.json", "{\n  \"objects\": [\n    {\"model\": \"a\",, }\n  ]\n}\n");
  EXPECT_EQ(CodeOf([&] { ReadTruth(bad); }, &msg), ExitCode::kDataErr);
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  const std::string nokey = Write("nokey.json", R"({"objects": [{"model": "a", "t": [0, 0, 0]}]})");
  EXPECT_EQ(CodeOf([&] { ReadTruth(nokey); }, &msg), ExitCode::kDataErr);
  EXPECT_NE(msg.find("objects[0]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"R\""), std::string::npos) << msg;
  const std::string short_r = Write("short.json", R"({"detections": [{"model": "a", "R": [1, 0], "t": [0, 0, 0]}]})");
  EXPECT_EQ(CodeOf([&] { ReadResult(short_r); }, &msg), ExitCode::kDataErr);
  EXPECT_NE(msg.find("detections[0].R"), std::string::npos) << msg;
  EXPECT_EQ(CodeOf([&] { ReadResult((dir_ / "missing.json").string()); }, &msg), ExitCode::kNoInput);
  const std::string empty = Write("empty.json", "");
  EXPECT_EQ(CodeOf([&] { ReadResult(empty); }, &msg), ExitCode::kDataErr);
}

TEST_F(Files, ReadsTheInterfaceExamples) {
  const std::string gt = Write("gt.json", R"({"cloud": "scene_0001.pcd", "seed": 1, "models": "m",
    "objects": [{"model": "mug", "R": [1,0,0, 0,1,0, 0,0,1], "t": [0.1, 0.0, 0.5], "visible_fraction": 0.55}]})");
  const std::string res = Write("r.json", R"({"command": "detect", "status": "ok", "timing_ms": {"total": 250},
    "detections": [{"model": "mug", "score": 0.93, "T": [1,0,0,0.1, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]}]})");
  const Truth t = ReadTruth(gt);
  EXPECT_EQ(t.models, "m");
  EXPECT_NEAR(t.objects[0].visible_fraction, 0.55, 1e-12);
  const Result r = ReadResult(res);
  EXPECT_EQ(r.command, "detect");
  EXPECT_NEAR(r.detections[0].pose.t.z(), 0.5, 1e-12);
  EXPECT_NEAR(*r.total_ms, 250.0, 1e-12);

  const auto rows = BopRows(r, 3, 7, BopObjectIds({"box", "mug"}));
  EXPECT_EQ(BopCsv(rows),
            "scene_id,im_id,obj_id,score,R,t,time\n"
            "3,7,2,0.93,1 0 0 0 1 0 0 0 1,100.000000 0.000000 500.000000,0.25\n");
}

}  // namespace
}  // namespace evorec::eval
