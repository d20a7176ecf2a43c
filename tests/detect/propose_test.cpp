// The propose stage's generator modes (src/detect/propose.cpp): with GeneratorMode::kUnion the
// swarms' best poses and an external generator's hypotheses go through the same refinement,
// verification and selection, so the union finds what either finds alone.
#include <gtest/gtest.h>

#include <set>

#include "clutter_fixture.h"

namespace evorec::detect {
// A named namespace: the sanitizer build compiles test_detect as one unity translation unit,
// where file-scope helpers of different test files would clash.
namespace propose_test {

scene::Scene UnionScene() { return testing::ClutterScene(11, 6, 1500); }

// Swarms far too small for this scene: one swarm of 4 random particles per cluster.
DetectOptions TinySwarms() {
  DetectOptions o;
  o.scene.remove_plane = true;
  o.propose.search.population = 4;
  o.propose.search.generations = 0;
  o.propose.swarms_per_seed = 1;
  o.propose.max_seeds_per_cluster = 1;
  return o;
}

// Indices of the truth instances (>= 40 % visible) that some detection matches.
std::set<size_t> FoundInstances(const std::vector<testing::TruthObject>& truth,
                                const DetectResult& r) {
  const io::ModelDatabase& db = testing::BuiltinDatabase();
  std::set<size_t> found;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].visible_fraction < 0.4) continue;
    const io::Model& m = *db.Find(truth[i].model);
    for (const Detection& d : r.detections)
      if (d.model == truth[i].model &&
          testing::PoseError(m, d.pose, truth[i].pose) < 0.1 * m.diameter)
        found.insert(i);
  }
  return found;
}

// The truth poses of `which` in the frame the detector hands generators.
HypothesisGenerator TruthGenerator(const std::vector<testing::TruthObject>& truth,
                                   const std::set<size_t>& which, int* calls) {
  return [&truth, which, calls](const GeneratorInput& in) {
    ++*calls;
    const io::ModelDatabase& db = testing::BuiltinDatabase();
    std::vector<PoseHypothesis> out;
    for (size_t i : which) {
      PoseHypothesis h;
      h.model = int(db.Find(truth[i].model) - db.models.data());
      h.pose.R = truth[i].pose.R;
      h.pose.t = truth[i].pose.R * in.centroids[size_t(h.model)] + truth[i].pose.t - in.offset;
      out.push_back(h);
    }
    return out;
  };
}

TEST(Propose, UnionFindsWhatTheSwarmsAndTheGeneratorFindAlone) {
  const scene::Scene sc = UnionScene();
  const auto& db = testing::BuiltinDatabase();
  const auto truth = testing::TruthObjects(sc.truth);
  auto backend = testing::CpuBackend();
  const DetectResult swarms = Detect(db, sc.cloud, TinySwarms(), *backend);
  const std::set<size_t> by_swarms = FoundInstances(truth, swarms);
  std::set<size_t> missed;
  for (size_t i = 0; i < truth.size(); ++i)
    if (truth[i].visible_fraction >= 0.4 && !by_swarms.count(i)) missed.insert(i);
  // The premise: the tiny swarms find some instances and miss others.
  ASSERT_FALSE(by_swarms.empty());
  ASSERT_FALSE(missed.empty());

  // The generator alone (it replaces the swarms) finds only what it proposes.
  int calls = 0;
  DetectOptions replace = TinySwarms();
  replace.propose.generator = TruthGenerator(truth, missed, &calls);
  const DetectResult alone = Detect(db, sc.cloud, replace, *backend);
  EXPECT_EQ(alone.swarms, 0);
  const std::set<size_t> by_generator = FoundInstances(truth, alone);
  ASSERT_FALSE(by_generator.empty());
  for (size_t i : by_generator) EXPECT_TRUE(missed.count(i)) << truth[i].model;

  // The union: the swarms run as before and the generator's hypotheses join them.
  calls = 0;
  DetectOptions both = replace;
  both.propose.generator_mode = GeneratorMode::kUnion;
  const DetectResult r = Detect(db, sc.cloud, both, *backend);
  EXPECT_GE(calls, 1);
  EXPECT_GT(r.swarms, 0);
  std::set<size_t> all = by_swarms;
  all.insert(by_generator.begin(), by_generator.end());
  EXPECT_EQ(FoundInstances(truth, r), all);
  const testing::Tally t = testing::Evaluate(db, truth, r.detections);
  EXPECT_EQ(t.false_positives, 0);
  EXPECT_GE(r.timing.generator_cpu, 0.0);
  EXPECT_LE(r.timing.generator_cpu, r.timing.search_cpu + 1.0);
}

// A generator that proposes nothing leaves the union's detections those of the swarms alone
// (same seed, same poses): the union adds hypotheses and changes nothing else.
TEST(Propose, UnionWithAnEmptyGeneratorIsTheSwarms) {
  const scene::Scene sc = UnionScene();
  const auto& db = testing::BuiltinDatabase();
  auto backend = testing::CpuBackend();
  DetectOptions o = TinySwarms();
  o.propose.search.generations = 3;
  const DetectResult swarms = Detect(db, sc.cloud, o, *backend);
  int calls = 0;
  o.propose.generator = [&calls](const GeneratorInput&) {
    ++calls;
    return std::vector<PoseHypothesis>{};
  };
  o.propose.generator_mode = GeneratorMode::kUnion;
  const DetectResult both = Detect(db, sc.cloud, o, *backend);
  EXPECT_EQ(calls, both.rounds);
  EXPECT_EQ(both.swarms, swarms.swarms);
  ASSERT_EQ(both.detections.size(), swarms.detections.size());
  ASSERT_FALSE(both.detections.empty());
  for (size_t i = 0; i < both.detections.size(); ++i) {
    EXPECT_EQ(both.detections[i].model, swarms.detections[i].model);
    EXPECT_EQ(both.detections[i].score, swarms.detections[i].score);
    EXPECT_TRUE(both.detections[i].pose.t == swarms.detections[i].pose.t);
    EXPECT_TRUE(both.detections[i].pose.R == swarms.detections[i].pose.R);
  }
}

}  // namespace propose_test
}  // namespace evorec::detect
