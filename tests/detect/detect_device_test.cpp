// The detector on a GPU backend (CUDA, or an OpenCL GPU), whose swarms run the scene objective on
// the device loop: on seeded clutter it finds what the CPU finds (every instance at least 40 %
// visible, ADD(-S) < 0.1 d, no false positive). Skipped without a GPU.
#include <gtest/gtest.h>

#include <cstdio>

#include "clutter_fixture.h"
#include "core/error.h"
#include "fitness/backend.h"

namespace evorec::detect {
namespace {

// A GPU backend, or null with the reason.
std::unique_ptr<fitness::Backend> Gpu(std::string& why) {
  for (fitness::BackendKind kind : {fitness::BackendKind::kCuda, fitness::BackendKind::kOpenCL}) {
    try {
      fitness::BackendOptions bo;
      bo.kind = kind;
      std::unique_ptr<fitness::Backend> b = fitness::CreateBackend(bo);
      if (b->on_gpu()) return b;
      why += b->name() + " runs on " + b->device() + ", not a GPU; ";
    } catch (const Error& e) {
      why += std::string(e.what()) + "; ";
    }
  }
  return nullptr;
}

TEST(DetectorOnTheDevice, FindsEveryVisibleInstanceInClutter) {
  std::string why;
  if (!Gpu(why)) GTEST_SKIP() << "no GPU backend: " << why;
  for (uint64_t seed : {11u, 12u}) {
    const scene::Scene sc = testing::ClutterScene(seed, 4, 1500);
    DetectOptions o;
    o.propose.device_loop = true;
    o.scene.remove_plane = true;
    std::unique_ptr<fitness::Backend> backend = Gpu(why);
    const DetectResult r = Detect(testing::BuiltinDatabase(), sc.cloud, o, *backend);
    SCOPED_TRACE("seed " + std::to_string(seed) + " on " + backend->device());
    const testing::Tally t = testing::Evaluate(testing::BuiltinDatabase(),
                                               testing::TruthObjects(sc.truth), r.detections);
    EXPECT_GT(t.relevant, 0);
    EXPECT_EQ(t.found, t.relevant);
    EXPECT_EQ(t.false_positives, 0);
    for (const auto& m : t.misses) ADD_FAILURE() << "missed " << m;
    for (const auto& f : t.false_alarms) ADD_FAILURE() << "false positive " << f;
    std::printf(
        "seed %llu on %s: %d of %d found, %d false positives, search %.1f ms, total %.1f ms\n",
        static_cast<unsigned long long>(seed), backend->device().c_str(), t.found, t.relevant,
        t.false_positives, r.timing.search, r.timing.total);
  }
}

}  // namespace
}  // namespace evorec::detect
