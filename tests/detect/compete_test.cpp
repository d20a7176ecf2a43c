// The compete stage (src/detect/compete.cpp): a small box accepted on a face of a larger box
// that the rounds missed loses its region to the larger box once the region is proposed
// again with every model; with nothing to correct, competing keeps the detections.
#include <gtest/gtest.h>

#include "clutter_fixture.h"
#include "core/error.h"

namespace evorec::detect {
// A named namespace: test_detect may be compiled as one unity translation unit.
namespace compete_test {

const io::ModelDatabase& BoxDatabase() {
  static const io::ModelDatabase db = [] {
    io::ModelDatabase d;
    for (const char* name : {"box_cereal", "box_small"})
      d.models.push_back(*testing::BuiltinDatabase().Find(name));
    return d;
  }();
  return db;
}

Eigen::Vector3d Centre(const Cloud& c) {
  const Bounds b = ComputeBounds(c.points);
  return 0.5 * (b.min + b.max);
}

// box_small sunk into the face of the cereal box that most faces the sensor, its outer face
// flush with that face: it explains a patch of the face, and its other faces are hidden inside.
testing::TruthObject SmallBoxOnFace(const testing::TruthObject& cereal,
                                    const Eigen::Vector3d& eye) {
  const io::Model& big = *BoxDatabase().Find("box_cereal");
  const io::Model& small = *BoxDatabase().Find("box_small");
  const Eigen::Vector3d half_big = 0.5 * ComputeBounds(big.cloud.points).Extent();
  const Eigen::Vector3d half_small = 0.5 * ComputeBounds(small.cloud.points).Extent();
  const Eigen::Vector3d c = Centre(big.cloud);
  const Pose& P = cereal.pose;
  Eigen::Vector3d best_q = c;
  double best = -2.0;
  for (int a = 0; a < 3; ++a)
    for (double s : {-1.0, 1.0}) {
      Eigen::Vector3d q = c;
      q[a] += s * half_big[a];
      const Eigen::Vector3d n = P.R * (s * Eigen::Vector3d::Unit(a));
      const double facing = n.dot((eye - P * q).normalized());
      if (facing > best) best = facing, best_q = c, best_q[a] += s * (half_big[a] - half_small[a]);
    }
  testing::TruthObject o;
  o.model = "box_small";
  o.pose.R = P.R;
  // p_scene = R p + t places the small box's centre at the cereal box's best_q.
  o.pose.t = P * best_q - P.R * Centre(small.cloud);
  return o;
}

// The rounds' swarms seed nothing (every cluster is "too small" for every model), the
// clutter probe is off (so the sunk box passes), and a generator proposes only the small box.
DetectOptions MissTheCereal(const testing::TruthObject& small) {
  DetectOptions o;
  o.scene.remove_plane = true;
  o.propose.min_cluster_fraction = 10.0;
  o.verify.clutter_radius_tau = 0.0;
  o.propose.generator_mode = GeneratorMode::kUnion;
  o.propose.generator = [small](const GeneratorInput& in) {
    std::vector<PoseHypothesis> out;
    if (in.round != 0) return out;
    PoseHypothesis h;
    h.model = 1;
    h.pose.R = small.pose.R;
    h.pose.t = small.pose.R * in.centroids[1] + small.pose.t - in.offset;
    out.push_back(h);
    return out;
  };
  return o;
}

bool Has(const DetectResult& r, const std::string& model) {
  for (const Detection& d : r.detections)
    if (d.model == model) return true;
  return false;
}

TEST(Compete, TheMissedLargerBoxWinsTheSmallBoxsRegion) {
  const scene::Scene sc = testing::ClutterScene(3, 1, 2000, {"box_cereal"});
  const auto truth = testing::TruthObjects(sc.truth);
  ASSERT_EQ(truth.size(), 1u);
  ASSERT_TRUE(sc.cloud.sensor_origin.has_value());
  const testing::TruthObject small = SmallBoxOnFace(truth[0], *sc.cloud.sensor_origin);
  auto backend = testing::CpuBackend();
  DetectOptions o = MissTheCereal(small);

  // The premise: without competition the small box is the only detection, the cereal missed.
  const DetectResult before = Detect(BoxDatabase(), sc.cloud, o, *backend);
  ASSERT_EQ(before.detections.size(), 1u);
  ASSERT_EQ(before.detections[0].model, "box_small");
  EXPECT_EQ(testing::Evaluate(BoxDatabase(), truth, before.detections).found, 0);
  EXPECT_EQ(before.timing.compete_cpu, 0.0);

  o.compete.enabled = true;
  const DetectResult after = Detect(BoxDatabase(), sc.cloud, o, *backend);
  const testing::Tally t = testing::Evaluate(BoxDatabase(), truth, after.detections);
  EXPECT_EQ(t.found, 1);
  EXPECT_EQ(t.false_positives, 0);
  EXPECT_FALSE(Has(after, "box_small"));
  EXPECT_GT(after.timing.compete_cpu, 0.0);
  EXPECT_EQ(after.rounds, before.rounds);  // competing is not a round
  for (const Detection& d : after.detections) EXPECT_EQ(d.round, o.select.max_rounds);
}

// The generator proposes on each winner's region too (CompeteOptions::generator): here it is
// the only source of rivals, and it sees only the scene around the small box.
TEST(Compete, TheGeneratorProposesOnTheRegion) {
  const scene::Scene sc = testing::ClutterScene(3, 1, 2000, {"box_cereal"});
  const auto truth = testing::TruthObjects(sc.truth);
  ASSERT_EQ(truth.size(), 1u);
  const testing::TruthObject small = SmallBoxOnFace(truth[0], *sc.cloud.sensor_origin);
  DetectOptions o = MissTheCereal(small);
  o.compete.enabled = true;
  o.compete.swarms = 0;
  o.compete.generator = true;
  o.compete.generator_reach = 0.5;
  const HypothesisGenerator rounds = o.propose.generator;
  std::vector<size_t> region_sizes;
  const testing::TruthObject cereal = truth[0];
  o.propose.generator = [&, cereal](const GeneratorInput& in) {
    if (in.round != o.select.max_rounds) return rounds(in);
    region_sizes.push_back(in.rest->size());
    PoseHypothesis h;
    h.model = 0;
    h.pose.R = cereal.pose.R;
    h.pose.t = cereal.pose.R * in.centroids[0] + cereal.pose.t - in.offset;
    return std::vector<PoseHypothesis>{h};
  };
  auto backend = testing::CpuBackend();
  const DetectResult r = Detect(BoxDatabase(), sc.cloud, o, *backend);
  ASSERT_EQ(region_sizes.size(), 1u);  // one winner, one region
  EXPECT_GT(region_sizes[0], o.verify.min_inliers);
  EXPECT_LT(region_sizes[0], r.scene.size());
  const testing::Tally t = testing::Evaluate(BoxDatabase(), truth, r.detections);
  EXPECT_EQ(t.found, 1);
  EXPECT_EQ(t.false_positives, 0);
  EXPECT_EQ(r.swarms, 0);
}

// Where every instance is found, the competition finds no better explanation: the same
// instances, no false positive.
TEST(Compete, KeepsCorrectDetections) {
  const scene::Scene sc = testing::ClutterScene(12, 4, 1500);
  const auto& db = testing::BuiltinDatabase();
  const auto truth = testing::TruthObjects(sc.truth);
  auto backend = testing::CpuBackend();
  DetectOptions o;
  o.scene.remove_plane = true;
  const DetectResult before = Detect(db, sc.cloud, o, *backend);
  const testing::Tally tb = testing::Evaluate(db, truth, before.detections);
  ASSERT_EQ(tb.found, tb.relevant);
  o.compete.enabled = true;
  const DetectResult after = Detect(db, sc.cloud, o, *backend);
  const testing::Tally ta = testing::Evaluate(db, truth, after.detections);
  EXPECT_EQ(ta.found, tb.found);
  EXPECT_EQ(ta.false_positives, 0);
  EXPECT_EQ(after.detections.size(), before.detections.size());
}

TEST(Compete, BadOptionsAreUsageErrors) {
  DetectOptions o;
  o.compete.swarms = -1;
  EXPECT_THROW(ValidateOptions(o), Error);
  o.compete.swarms = 2;
  o.compete.generator_reach = -1.0;
  EXPECT_THROW(ValidateOptions(o), Error);
}

}  // namespace compete_test
}  // namespace evorec::detect
