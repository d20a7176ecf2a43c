// The scene-detector baseline (FPFH + geometric consistency grouping feeding detect's
// verification) on a small seeded clutter scene, and its option checks.
#include <gtest/gtest.h>

#include "../detect/clutter_fixture.h"
#include "baseline/fpfh_detect.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "fitness/backend.h"

namespace evorec::baseline {
namespace {

// detect_experiment's scene 0: three boxes, about half of each visible.
scene::Scene ThreeBoxes() { return detect::testing::ClutterScene(1000, 3, 4000); }

TEST(FpfhDetect, FindsInstancesInASmallClutterScene) {
  const scene::Scene sc = ThreeBoxes();
  const auto& db = detect::testing::BuiltinDatabase();
  detect::DetectOptions o;
  o.scene.remove_plane = true;
  int calls = 0;
  const detect::HypothesisGenerator fpfh = MakeFpfhGcGenerator();
  o.propose.generator = [&](const detect::GeneratorInput& in) {
    ++calls;
    const auto h = fpfh(in);
    if (in.round == 0) {
      EXPECT_FALSE(h.empty());
    }
    return h;
  };
  fitness::BackendOptions bo;
  bo.kind = fitness::BackendKind::kCpu;
  auto backend = fitness::CreateBackend(bo);
  const detect::DetectResult r = detect::Detect(db, sc.cloud, o, *backend);
  EXPECT_GE(calls, 1);
  EXPECT_EQ(r.swarms, 0);
  const auto t = detect::testing::Evaluate(db, detect::testing::TruthObjects(sc.truth), r.detections);
  ASSERT_GT(t.relevant, 0);
  EXPECT_GE(t.found, t.relevant - 1) << "relevant " << t.relevant;
  EXPECT_EQ(t.false_positives, 0);
}

// Beside the swarms (GeneratorMode::kUnion, `--method both`): the swarms run, the generator
// is asked every round, and the union finds at least what FPFH alone finds.
TEST(FpfhDetect, BesideTheSwarmsFindsWhatFpfhAloneFinds) {
  const scene::Scene sc = ThreeBoxes();
  const auto& db = detect::testing::BuiltinDatabase();
  const auto truth = detect::testing::TruthObjects(sc.truth);
  detect::DetectOptions o;
  o.scene.remove_plane = true;
  auto backend = detect::testing::CpuBackend();
  o.propose.generator = MakeFpfhGcGenerator();
  const detect::DetectResult alone = detect::Detect(db, sc.cloud, o, *backend);
  int calls = 0;
  const detect::HypothesisGenerator fpfh = MakeFpfhGcGenerator();
  o.propose.generator = [&](const detect::GeneratorInput& in) {
    ++calls;
    return fpfh(in);
  };
  o.propose.generator_mode = detect::GeneratorMode::kUnion;
  const detect::DetectResult both = detect::Detect(db, sc.cloud, o, *backend);
  EXPECT_EQ(calls, both.rounds);
  EXPECT_GT(both.swarms, 0);
  EXPECT_GT(both.timing.generator_cpu, 0.0);
  const auto a = detect::testing::Evaluate(db, truth, alone.detections);
  const auto t = detect::testing::Evaluate(db, truth, both.detections);
  ASSERT_GT(t.relevant, 0);
  EXPECT_GE(t.found, a.found);
  EXPECT_EQ(t.found, t.relevant);
  EXPECT_EQ(t.false_positives, 0);
}

// An interrupt while the models are described ends the round with nothing, and the generator
// keeps no partial model cache: the next detection with it finds the instances as before.
TEST(FpfhDetect, AnInterruptKeepsNoPartialModelFeatures) {
  const scene::Scene sc = ThreeBoxes();
  const auto& db = detect::testing::BuiltinDatabase();
  detect::DetectOptions o;
  o.scene.remove_plane = true;
  const detect::HypothesisGenerator fpfh = MakeFpfhGcGenerator();
  bool interrupt = true;
  o.propose.generator = [&](const detect::GeneratorInput& in) {
    if (interrupt) RequestInterrupt();
    const auto h = fpfh(in);
    if (interrupt) {
      EXPECT_TRUE(h.empty());
    }
    return h;
  };
  auto backend = detect::testing::CpuBackend();
  const detect::DetectResult cut = detect::Detect(db, sc.cloud, o, *backend);
  ClearInterrupt();
  EXPECT_EQ(cut.status, optim::Status::kInterrupted);
  interrupt = false;
  const detect::DetectResult r = detect::Detect(db, sc.cloud, o, *backend);
  const auto t = detect::testing::Evaluate(db, detect::testing::TruthObjects(sc.truth), r.detections);
  ASSERT_GT(t.relevant, 0);
  EXPECT_GE(t.found, t.relevant - 1) << "relevant " << t.relevant;
  EXPECT_EQ(t.false_positives, 0);
}

TEST(FpfhDetect, BadOptionsAreUsageErrors) {
  FpfhDetectOptions o;
  o.gc_threshold = 1;
  try {
    MakeFpfhGcGenerator(o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
  }
  o = FpfhDetectOptions();
  o.voxel = -1;
  EXPECT_THROW(MakeFpfhGcGenerator(o), Error);
}

}  // namespace
}  // namespace evorec::baseline
