// The ambiguity-aware success (an ambiguous answer counts when one of its alternatives passes
// ADD(-S)) and the camera through which BOP's image metrics see a generated target.
#include "eval/target_view.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "eval/eval.h"

namespace evorec::eval {
namespace {

Mesh Cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? 0.05f : -0.05f, i & 2 ? 0.05f : -0.05f, i & 4 ? 0.05f : -0.05f);
  m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// A "cube" scored as an asymmetric model: a quarter turn moves every vertex 7 cm (ADD fails)
// although it looks the same from anywhere.
EvalModel CubeModel() {
  EvalModel e;
  e.name = "cube";
  e.mesh = Cube();
  for (const Point& p : e.mesh.vertices) {
    e.points.push_back(p);
    e.bop_points.push_back(p.cast<double>());
  }
  e.diameter = std::sqrt(3.0) * 0.1;
  return e;
}

Pose Turned(const Pose& p, double deg) {
  Pose turn;
  turn.R = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p * turn;
}

Truth OneCube(const Pose& gt) {
  Truth t;
  t.path = "truth.json";
  t.objects.push_back({"cube", gt, 1.0});
  return t;
}

Result Answer(const Pose& pose, bool ambiguous, std::vector<Pose> alternatives) {
  Result r;
  r.command = "recognize";
  Detection d{"cube", 0.9, pose};
  d.ambiguous = ambiguous;
  d.alternatives = std::move(alternatives);
  r.detections.push_back(d);
  return r;
}

TEST(AmbiguityAware, AnAlternativeWithinTheThresholdCountsOnlyWhenFlagged) {
  const ModelMap models = {{"cube", CubeModel()}};
  Pose gt;
  gt.t = Eigen::Vector3d(0.1, 0, 0.02);
  const Pose wrong = Turned(gt, 90), near = Turned(gt, 2);
  const Truth truth = OneCube(gt);
  auto object = [&](const Result& r) { return Evaluate(truth, r, models).objects.at(0); };
  ObjectEval e = object(Answer(wrong, true, {Turned(gt, 45), near}));
  EXPECT_FALSE(e.success);
  EXPECT_TRUE(e.ambiguous);
  EXPECT_TRUE(e.ambiguity_aware_success);
  e = object(Answer(wrong, false, {near}));  // alternatives without the flag do not count
  EXPECT_FALSE(e.ambiguity_aware_success);
  e = object(Answer(wrong, true, {Turned(gt, 45)}));  // none within 0.1 d
  EXPECT_FALSE(e.ambiguity_aware_success);
  e = object(Answer(near, false, {}));
  EXPECT_TRUE(e.success && e.ambiguity_aware_success);
  // The same threshold as success: --threshold 0.5 accepts the 45 degree alternative.
  EvalOptions loose;
  loose.threshold = 0.5;
  EXPECT_TRUE(Evaluate(truth, Answer(wrong, true, {Turned(gt, 45)}), models, loose)
                  .objects[0]
                  .ambiguity_aware_success);
  const auto sum = Summarize({Evaluate(truth, Answer(wrong, true, {near}), models),
                              Evaluate(truth, Answer(wrong, false, {}), models)});
  EXPECT_DOUBLE_EQ(sum["success_rate"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(sum["ambiguity_aware_success_rate"].get<double>(), 0.5);
  EXPECT_EQ(sum["ambiguous"], 1);
}

TEST(AmbiguityAware, ReadResultTakesTheFlagAndAlternatives) {
  const auto dir = std::filesystem::temp_directory_path() / "evorec_target_view_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "r.json").string();
  std::ofstream(path) << R"({"command": "recognize", "detections": [{"model": "cube", "score": 0.5,
    "R": [1,0,0,0,1,0,0,0,1], "t": [0,0,0], "ambiguous": true,
    "alternatives": [{"fitness": 1e-6, "R": [0,-1,0,1,0,0,0,0,1], "t": [0.01,0,0]}]}]})";
  const Result r = ReadResult(path);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_TRUE(r.detections[0].ambiguous);
  ASSERT_EQ(r.detections[0].alternatives.size(), 1u);
  EXPECT_DOUBLE_EQ(r.detections[0].alternatives[0].t.x(), 0.01);
  std::ofstream(path)
      << R"({"detections": [{"model": "cube", "R": [1,0,0,0,1,0,0,0,1], "t": [0,0,0],
    "alternatives": [{"t": [0,0,0]}]}]})";
  try {
    ReadResult(path);
    FAIL() << "an alternative without a rotation was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_NE(std::string(e.what()).find("detections[0].alternatives[0]"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(TargetView, LooksFromTheNoiseOriginAndDrawsThePointsAndTheBoard) {
  std::vector<Eigen::Vector3d> cloud;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j) cloud.emplace_back(0.01 * i, 0.01 * j, 0.05);  // a 10 cm patch
  nlohmann::json truth = {{"noise_origin", {0.0, 0.0, 0.65}}, {"objects", nlohmann::json::array()}};
  ASSERT_TRUE(IsGeneratedTarget(truth));
  TruthCamera c = GeneratedTargetCamera(truth, cloud);
  const render::Intrinsics K = TargetIntrinsics();
  EXPECT_EQ(c.width, 640);
  EXPECT_NEAR((c.world_to_camera * Eigen::Vector3d(0, 0, 0.05)).z(), 0.6, 1e-12);
  ASSERT_TRUE(c.depth_image.has_value());
  // The patch's centre falls on the principal point (rounded), at 0.6 m; far corners are empty.
  EXPECT_FLOAT_EQ(c.depth_image->at(int(std::lround(K.cx)), int(std::lround(K.cy))), 0.6f);
  EXPECT_EQ(c.depth_image->at(0, 0), 0.0f);
  // A ray cut's board 0.3 m from the sensor over scene x > 0 shows in front of the points there.
  truth["degradations"]["occluder"] = {
      {"origin", {0.0, 0.0, 0.65}},
      {"look_at", {0.0, 0.0, 0.0}},
      {"vertices", {{0.0, -1.0, 0.35}, {1.0, -1.0, 0.35}, {1.0, 1.0, 0.35}, {0.0, 1.0, 0.35}}},
      {"faces", {{0, 1, 2}, {0, 2, 3}}}};
  c = GeneratedTargetCamera(truth, cloud);
  const Eigen::Vector3d right = c.world_to_camera * Eigen::Vector3d(0.04, 0.0, 0.05);
  const int col = int(std::lround(K.fx * right.x() / right.z() + K.cx)),
            row = int(std::lround(K.fy * right.y() / right.z() + K.cy));
  EXPECT_NEAR(c.depth_image->at(col, row), 0.3, 1e-5);
  const Eigen::Vector3d left = c.world_to_camera * Eigen::Vector3d(-0.04, 0.0, 0.05);
  EXPECT_FLOAT_EQ(c.depth_image->at(int(std::lround(K.fx * left.x() / left.z() + K.cx)),
                                    int(std::lround(K.fy * left.y() / left.z() + K.cy))),
                  0.6f);
  truth["camera"] = nlohmann::json::object();
  EXPECT_FALSE(IsGeneratedTarget(truth));
}

TEST(TargetView, VsdOfAGeneratedTargetForgivesWhatTheViewCannotTell) {
  // The cube's surface seen from the generator's default view: the truth and a quarter turn
  // about the view axis look the same (VSD 0 at every tau: AR_VSD 1) while ADD and MSSD fail.
  Pose gt;
  gt.t = Eigen::Vector3d(0.02, -0.01, 0.0);
  std::vector<Eigen::Vector3d> cloud;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j)
      cloud.push_back(gt * Eigen::Vector3d(0.005 * i, 0.005 * j, 0.05));
  Truth truth = OneCube(gt);
  truth.camera = GeneratedTargetCamera({{"noise_origin", {0.0, 0.0, 0.65}}}, cloud);
  const ModelMap models = {{"cube", CubeModel()}};
  SceneEval s = Evaluate(truth, Answer(gt, false, {}), models);
  nlohmann::ordered_json ar = ArJson(s.bop);
  EXPECT_DOUBLE_EQ(ar["ar"].get<double>(), 1.0);
  s = Evaluate(truth, Answer(Turned(gt, 90), false, {}), models);
  ar = ArJson(s.bop);
  EXPECT_FALSE(s.objects[0].success);
  EXPECT_DOUBLE_EQ(ar["ar_vsd"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(ar["ar_mssd"].get<double>(), 0.0);
  // Moved 3 cm sideways the view does tell: VSD fails at the small taus.
  Pose moved = gt;
  moved.t.x() += 0.03;
  EXPECT_LT(ArJson(Evaluate(truth, Answer(moved, false, {}), models).bop)["ar_vsd"].get<double>(),
            0.9);
}

}  // namespace
}  // namespace evorec::eval
