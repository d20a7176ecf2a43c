// Engine::RunBatch: several target-centric searches in one run give, search for search, exactly
// what each gives alone (Run with its seed over its target): on fresh random clouds, targets of
// different sizes (so the batch's chunk grid is wider than some targets need), PSO and DE, on
// OpenCL (PoCL in CI) and CUDA (skipped without a GPU; buffer and half-texture lookups); and
// the batch's bad inputs.
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "optim/encoding.h"
#include "resident/resident.h"

namespace evorec::resident {
namespace {

Cloud RandomBlob(std::mt19937& rng, int n, double size) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(0.6f, 1.0f);
  Cloud c;
  for (int i = 0; i < n; ++i) {
    const Point d = Point(g(rng), g(rng), g(rng)).normalized();
    c.points.push_back(d.cwiseProduct(Point(1.0f, 0.7f, 0.4f)) * float(0.5 * size) * u(rng));
  }
  return c;
}

Cloud Posed(const Cloud& c, const Pose& pose) {
  Cloud out;
  for (const Point& p : c.points) out.points.push_back((pose * p.cast<double>()).cast<float>());
  return out;
}

class BatchTest : public ::testing::TestWithParam<DeviceKind> {
 protected:
  void SetUp() override {
    std::string why;
    if (!EngineAvailable(GetParam(), &why))
      GTEST_SKIP() << "no device for the device loop: " << why;
    clouds_seed_ = std::random_device{}();
    std::mt19937 rng(clouds_seed_);
    refs_ = {RandomBlob(rng, 500, 0.1), RandomBlob(rng, 400, 0.08)};
    std::uniform_real_distribution<double> a(0.0, 6.28), t(-0.02, 0.02);
    for (int n : {300, 700, 450}) {  // 2, 3 and 2 chunks of 256 points
      const Pose pose = optim::DecodeRigid({a(rng), a(rng), a(rng), t(rng), t(rng), t(rng)});
      const Cloud& ref = refs_[targets_.size() % 2];
      Cloud sample;
      for (int i = 0; i < n; ++i) sample.points.push_back(ref.points[size_t(i) % ref.size()]);
      targets_.push_back(Posed(sample, pose));
    }
    seed_base_ = rng();
  }
  std::unique_ptr<Engine> Make(bool texture = false) const {
    EngineOptions o;
    o.kind = GetParam();
    o.field_voxel = 0.004f;
    o.texture = o.texture_half = texture;  // as the recognizer's device loop on CUDA
    auto e = CreateEngine(o);
    for (const Cloud& r : refs_) e->AddReference(r);
    return e;
  }
  // Search k: k + 1 swarms per reference over target k.
  std::vector<BatchSearch> Searches() const {
    std::vector<BatchSearch> out;
    for (int k = 0; k < int(targets_.size()); ++k) {
      BatchSearch s;
      s.target = k;
      s.seed = seed_base_ + uint64_t(k) * 7919;
      for (int r = 0; r < int(refs_.size()); ++r) {
        for (int j = 0; j <= k; ++j) {
          s.boxes.push_back(optim::RigidBox(0.05));
          s.swarm_reference.push_back(r);
        }
      }
      out.push_back(s);
    }
    return out;
  }
  std::vector<Cloud> refs_, targets_;
  uint32_t clouds_seed_ = 0;
  uint64_t seed_base_ = 0;
};

TEST_P(BatchTest, EachSearchOfABatchGivesWhatItGivesAlone) {
  SCOPED_TRACE("clouds seed " + std::to_string(clouds_seed_));
  for (int variant = 0; variant < (GetParam() == DeviceKind::kCuda ? 4 : 2); ++variant) {
    const optim::Method method = variant % 2 ? optim::Method::kDe : optim::Method::kPsoGlobal;
    const bool texture = variant >= 2;
    optim::Params p;
    p.method = method;
    p.population = 12;
    p.generations = 15;
    const std::vector<BatchSearch> searches = Searches();
    std::unique_ptr<Engine> batch = Make(texture);
    batch->SetTarget(targets_[0]);  // the backend's target is not the batch's
    batch->SetBatchTargets(targets_);
    const ResidentResult all = batch->RunBatch(p, searches);
    std::unique_ptr<Engine> alone = Make(texture);
    size_t at = 0;
    for (const BatchSearch& s : searches) {
      alone->SetTarget(targets_[size_t(s.target)]);
      optim::Params own = p;
      own.seed = s.seed;
      const ResidentResult one = alone->Run(own, s.boxes, s.swarm_reference);
      ASSERT_EQ(one.swarms.size(), s.boxes.size());
      for (const optim::SwarmResult& want : one.swarms) {
        ASSERT_LT(at, all.swarms.size());
        const optim::SwarmResult& got = all.swarms[at++];
        EXPECT_EQ(got.best_f, want.best_f) << "search " << s.target << " variant " << variant;
        for (int d = 0; d < optim::kDim; ++d) EXPECT_EQ(got.best_x[d], want.best_x[d]);
        EXPECT_EQ(got.generations, want.generations);
        EXPECT_EQ(got.history, want.history);
      }
    }
    EXPECT_EQ(at, all.swarms.size());
  }
}

TEST_P(BatchTest, RefusesWhatItCannotRun) {
  optim::Params p;
  p.population = 8;
  p.generations = 2;
  std::unique_ptr<Engine> engine = Make();
  std::vector<BatchSearch> searches = Searches();
  try {  // no batch targets uploaded yet
    engine->RunBatch(p, searches);
    ADD_FAILURE() << "a batch over targets never uploaded ran";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("SetBatchTargets"), std::string::npos) << e.what();
  }
  engine->SetBatchTargets(targets_);
  searches[1].swarm_reference[0] = 5;
  EXPECT_THROW(engine->RunBatch(p, searches), Error);
  searches[1].swarm_reference.pop_back();
  EXPECT_THROW(engine->RunBatch(p, searches), Error);  // one reference per box
  EXPECT_TRUE(engine->RunBatch(p, {}).swarms.empty());
}

INSTANTIATE_TEST_SUITE_P(Engines, BatchTest,
                         ::testing::Values(DeviceKind::kOpenCL, DeviceKind::kCuda),
                         [](const ::testing::TestParamInfo<DeviceKind>& i) {
                           return std::string(i.param == DeviceKind::kCuda ? "cuda" : "opencl");
                         });

}  // namespace
}  // namespace evorec::resident
