// The detector on small seeded clutter scenes from src/scene (CPU backend): every instance at
// least 40 % visible found with ADD(-S) < 0.1 d, no false positives; noise only -> nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <thread>

#include "clutter_fixture.h"
#include "core/error.h"
#include "core/random.h"
#include "fitness/backend.h"

namespace evorec::detect {
namespace {

// The hypothesis a generator gives for a truth instance: its pose, in the frame the detector
// hands generators (model sample centroid, scene offset).
PoseHypothesis TruthHypothesis(const io::ModelDatabase& db, const GeneratorInput& in,
                               const testing::TruthObject& t) {
  PoseHypothesis h;
  h.model = int(db.Find(t.model) - db.models.data());
  h.pose.R = t.pose.R;
  h.pose.t = t.pose.R * in.centroids[size_t(h.model)] + t.pose.t - in.offset;
  return h;
}

scene::Scene Clutter(uint64_t seed, size_t objects, const std::vector<std::string>& names = {}) {
  return testing::ClutterScene(seed, objects, 1500, names);
}

DetectOptions Options() {
  DetectOptions o;
  o.scene.remove_plane = true;
  return o;
}

void ExpectAllFound(const scene::Scene& sc, const DetectResult& r) {
  const auto& db = testing::BuiltinDatabase();
  const testing::Tally t = testing::Evaluate(db, testing::TruthObjects(sc.truth), r.detections);
  EXPECT_GT(t.relevant, 0);
  EXPECT_EQ(t.found, t.relevant);
  EXPECT_EQ(t.false_positives, 0);
  for (const auto& m : t.misses) ADD_FAILURE() << "missed " << m;
  for (const auto& f : t.false_alarms) ADD_FAILURE() << "false positive " << f;
}

TEST(Detector, FindsEveryVisibleInstanceInClutter) {
  for (uint64_t seed : {11u, 12u}) {
    const scene::Scene sc = Clutter(seed, 4);
    auto backend = testing::CpuBackend();
    const DetectResult r = Detect(testing::BuiltinDatabase(), sc.cloud, Options(), *backend);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectAllFound(sc, r);
    for (const Detection& d : r.detections) {
      EXPECT_GE(d.score, 0.0);
      EXPECT_LE(d.score, 1.0);
      EXPECT_FALSE(d.scene_points.empty());
    }
  }
}

TEST(Detector, FindsTwoInstancesOfTheSameModel) {
  // The first seed whose two cubes are both at least 40 % visible.
  scene::Scene sc;
  for (uint64_t seed = 21;; ++seed) {
    sc = Clutter(seed, 2, {"box_cube"});
    const auto truth = testing::TruthObjects(sc.truth);
    if (truth[0].visible_fraction >= 0.4 && truth[1].visible_fraction >= 0.4) break;
  }
  auto backend = testing::CpuBackend();
  const DetectResult r = Detect(testing::BuiltinDatabase(), sc.cloud, Options(), *backend);
  ExpectAllFound(sc, r);
  int cubes = 0;
  for (const Detection& d : r.detections) cubes += d.model == "box_cube";
  EXPECT_EQ(cubes, 2);
}

TEST(Detector, NoiseOnlySceneGivesNoDetections) {
  Cloud c;
  SplitMix64 rng(4);
  for (int i = 0; i < 6000; ++i)
    c.points.emplace_back(float(0.3 * rng.Uniform()), float(0.3 * rng.Uniform()),
                          float(0.2 * rng.Uniform()));
  c.sensor_origin = Eigen::Vector3d(0, -0.8, 0.8);
  auto backend = testing::CpuBackend();
  const DetectResult r = Detect(testing::BuiltinDatabase(), c, Options(), *backend);
  EXPECT_TRUE(r.detections.empty());
}

TEST(Detector, EmptySceneWarnsAndFindsNothing) {
  Cloud c;
  c.points.emplace_back(std::nanf(""), 0.0f, 0.0f);
  auto backend = testing::CpuBackend();
  const DetectResult r = Detect(testing::BuiltinDatabase(), c, Options(), *backend);
  EXPECT_TRUE(r.detections.empty());
  EXPECT_EQ(r.dropped.nan, 1u);
  EXPECT_FALSE(r.warnings.empty());
}

TEST(Detector, BadOptionsAreUsageErrors) {
  auto backend = testing::CpuBackend();
  Cloud c;
  c.points.emplace_back(0.0f, 0.0f, 0.0f);
  DetectOptions o;
  o.verify.min_score = 2;
  try {
    Detect(testing::BuiltinDatabase(), c, o, *backend);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("--min-score"), std::string::npos);
  }
  o = DetectOptions();
  o.scene.voxel = std::nan("");
  EXPECT_THROW(Detect(testing::BuiltinDatabase(), c, o, *backend), Error);
  const std::vector<std::function<void(DetectOptions&)>> bad_scene = {
      [](DetectOptions& x) { x.scene.flying_pixel_angle = 90; },
      [](DetectOptions& x) { x.scene.depth_smoothing = -1; },
      [](DetectOptions& x) { x.scene.depth_smoothing_tolerance = 0; }};
  for (const auto& bad : bad_scene) {
    o = DetectOptions();
    bad(o);
    EXPECT_THROW(Detect(testing::BuiltinDatabase(), c, o, *backend), Error);
  }
}

// The experiment's proposal recall (testing::ClosestHypothesis): a rejected hypothesis at the
// truth pose reaches the instance whatever verification said; another model's does not; a
// hypothesis 0.2 d away does not count as within 0.1 d.
TEST(Detector, ProposalReachLooksAtRejectedHypothesesOfTheInstancesModel) {
  const io::ModelDatabase& db = testing::BuiltinDatabase();
  // A model without symmetry, so that a shift of 0.2 d is an ADD of 0.2 d.
  const io::Model& mug = *std::find_if(db.models.begin(), db.models.end(),
                                       [](const io::Model& m) { return !m.symmetric; });
  testing::TruthObject truth{mug.name, Pose(), 0.5};
  truth.pose.t = Eigen::Vector3d(0.1, 0.2, 0.3);
  DetectResult r;
  EXPECT_TRUE(std::isinf(testing::ClosestHypothesis(db, truth, r)));
  Detection other;
  other.model = db.models[0].name == mug.name ? db.models[1].name : db.models[0].name;
  other.pose = truth.pose;
  r.detections.push_back(other);
  EXPECT_TRUE(std::isinf(testing::ClosestHypothesis(db, truth, r)));
  Detection off;
  off.model = mug.name;
  off.pose = truth.pose;
  off.pose.t.x() += 0.2 * mug.diameter;
  off.rejected = "thresholds";
  r.rejected.push_back(off);
  EXPECT_NEAR(testing::ClosestHypothesis(db, truth, r), 0.2, 1e-6);
  Detection right = off;
  right.pose = truth.pose;
  r.rejected.push_back(right);
  EXPECT_LT(testing::ClosestHypothesis(db, truth, r), 1e-9);
}

}  // namespace
}  // namespace evorec::detect

namespace evorec::detect {
namespace {

// The hypothesis-generator hook (the FPFH baseline's entry point): the truth poses as the only
// proposals are refined, verified and accepted; an empty generator finds nothing; every
// rejected hypothesis names its reason when asked to keep them.
TEST(Detector, GeneratorHookProposalsAreVerifiedLikeTheSwarms) {
  const scene::Scene sc = Clutter(31, 3);
  const auto& db = testing::BuiltinDatabase();
  const auto truth = testing::TruthObjects(sc.truth);
  DetectOptions o = Options();
  o.keep_rejected = true;
  int calls = 0;
  o.propose.generator = [&](const GeneratorInput& in) {
    ++calls;
    EXPECT_NE(in.rest, nullptr);
    EXPECT_EQ(in.models.size(), db.models.size());
    EXPECT_EQ(in.full.size(), db.models.size());
    EXPECT_GT(in.tau, 0.0);
    std::vector<PoseHypothesis> out;
    if (in.round > 0) return out;
    for (const auto& t : truth) {
      const PoseHypothesis h = TruthHypothesis(db, in, t);
      out.push_back(h);
      // A wrong model at the same place must lose to the right one.
      PoseHypothesis wrong = h;
      wrong.model = (h.model + 1) % int(db.models.size());
      out.push_back(wrong);
    }
    return out;
  };
  auto backend = testing::CpuBackend();
  const DetectResult r = Detect(db, sc.cloud, o, *backend);
  EXPECT_GE(calls, 1);
  EXPECT_EQ(r.swarms, 0);
  ExpectAllFound(sc, r);
  for (const Detection& d : r.rejected) {
    EXPECT_FALSE(d.rejected.empty()) << d.model;
    const std::vector<std::string> reasons = {"screen",         "thresholds", "conflict",
                                              "final-conflict", "limit",      "turn"};
    EXPECT_NE(std::find(reasons.begin(), reasons.end(), d.rejected), reasons.end()) << d.rejected;
  }
  for (const Detection& d : r.detections) EXPECT_TRUE(d.rejected.empty());

  o.propose.generator = [](const GeneratorInput&) { return std::vector<PoseHypothesis>{}; };
  auto backend2 = testing::CpuBackend();
  EXPECT_TRUE(Detect(db, sc.cloud, o, *backend2).detections.empty());
}

// The per-hypothesis refinement and the CPU fitness batches run on thread pools; each
// hypothesis (pose) is computed on its own and the results are merged in a fixed order, so one
// thread and four give the same answer, bit for bit, rejected hypotheses included.
TEST(Detector, SameDetectionsForAnyThreadCount) {
  const scene::Scene sc = Clutter(12, 4);
  const auto& db = testing::BuiltinDatabase();
  auto run = [&](int threads) {
    DetectOptions o = Options();
    o.threads = threads;
    o.keep_rejected = true;
    auto backend = testing::CpuBackend(threads);
    return Detect(db, sc.cloud, o, *backend);
  };
  const DetectResult one = run(1), four = run(4);
  ASSERT_FALSE(one.detections.empty());
  auto expect_same = [](const std::vector<Detection>& a, const std::vector<Detection>& b,
                        const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (size_t i = 0; i < a.size(); ++i) {
      SCOPED_TRACE(std::string(what) + " " + std::to_string(i) + " " + a[i].model);
      EXPECT_EQ(a[i].model, b[i].model);
      EXPECT_EQ(a[i].score, b[i].score);
      EXPECT_EQ(a[i].fitness, b[i].fitness);
      EXPECT_EQ(a[i].inliers, b[i].inliers);
      EXPECT_EQ(a[i].clutter_fraction, b[i].clutter_fraction);
      EXPECT_EQ(a[i].pose.R, b[i].pose.R);
      EXPECT_EQ(a[i].pose.t, b[i].pose.t);
      EXPECT_EQ(a[i].scene_points, b[i].scene_points);
      EXPECT_EQ(a[i].rejected, b[i].rejected);
      EXPECT_EQ(a[i].round, b[i].round);
    }
  };
  expect_same(one.detections, four.detections, "detection");
  expect_same(one.candidates, four.candidates, "candidate");
  expect_same(one.rejected, four.rejected, "rejected");
  ExpectAllFound(sc, four);
}

// --time-budget-ms is polled inside the CPU fitness batch, not only between generations: here
// one generation is 20 000 particles x 4000 model points per swarm (seconds in a release build,
// far longer under a sanitizer), and the search still ends soon after its 200 ms budget, with
// status timeout.
TEST(Detector, TimeBudgetStopsInsideAFitnessBatch) {
  const scene::Scene sc = Clutter(11, 2, {"box_cube"});
  io::ModelDatabase db;
  db.folder = testing::BuiltinDatabase().folder;
  db.models.push_back(*testing::BuiltinDatabase().Find("box_cube"));
  DetectOptions o = Options();
  o.propose.search.population = 20000;
  o.propose.search.generations = 1000;
  o.propose.swarms_per_seed = 1;
  o.models.search_points = 4000;
  o.time_budget_ms = 200;
  auto backend = testing::CpuBackend();
  const DetectResult r = Detect(db, sc.cloud, o, *backend);
  EXPECT_EQ(r.status, optim::Status::kTimeout);
  EXPECT_LE(r.generations, 1);
  // The search stage (field build and the cut batch) ends near the budget; the refinement of
  // what it gave (about one hypothesis per cluster) comes after and depends on the machine.
  EXPECT_LT(r.timing.search, o.time_budget_ms + 1000.0) << "total " << r.timing.total;
}

// A generator (the FPFH path) that outlasts the budget: the round's first fitness batch, in the
// refinement, then meets a passed deadline while building the scene's distance field, and the
// detection ends with status timeout instead of an escaped exception.
TEST(Detector, TimeBudgetPassedInAGeneratorRoundIsATimeout) {
  const scene::Scene sc = Clutter(31, 3);
  const auto& db = testing::BuiltinDatabase();
  const auto truth = testing::TruthObjects(sc.truth);
  DetectOptions o = Options();
  o.time_budget_ms = 20;
  o.propose.generator = [&](const GeneratorInput& in) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::vector<PoseHypothesis> out;
    for (const auto& t : truth) {
      out.push_back(TruthHypothesis(db, in, t));
    }
    return out;
  };
  auto backend = testing::CpuBackend();
  DetectResult r;
  EXPECT_NO_THROW(r = Detect(db, sc.cloud, o, *backend));
  EXPECT_EQ(r.status, optim::Status::kTimeout);
}

TEST(Detector, NewOptionsAreValidated) {
  DetectOptions o;
  o.verify.max_clutter_fraction = -1;
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.refine.spin_candidates = -1;
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.refine.slide_steps = 1000;
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.refine.wide_spin_candidates = 65;
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.refine.wide_spin_score = std::nan("");
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.refine.seen_turn_candidates = 65;
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.refine.seen_turn_score = std::nan("");
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.refine.turn_passes = 0;
  EXPECT_THROW(ValidateOptions(o), Error);
  o = DetectOptions();
  o.threads = -1;
  EXPECT_THROW(ValidateOptions(o), Error);
  EXPECT_NO_THROW(ValidateOptions(DetectOptions()));
}

}  // namespace
}  // namespace evorec::detect
