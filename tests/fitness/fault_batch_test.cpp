// Fault injection (own process): when the device cannot hold a batch's scratch buffers the
// backend halves the batch and retries, and the results stay exact. Runs on CUDA when present,
// else on OpenCL.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/error.h"
#include "fitness/backend.h"
#include "oracle.h"

namespace evorec::fitness::test {
namespace {

// Device allocations, in order: 1 = clouds and fields, 2 = jobs, 3 = partial sums, 4 = results.
const bool kFaultEnv = [] {
  setenv("EVOREC_FAULT", "device_alloc:3", 1);
  return true;
}();

TEST(FitnessFault, OutOfMemoryRetriesInSmallerBatches) {
  ASSERT_TRUE(kFaultEnv);
  std::unique_ptr<Backend> b;
  std::string why;
  for (BackendKind k : {BackendKind::kCuda, BackendKind::kOpenCL}) {
    BackendOptions o;
    o.kind = k;
    o.strategy = Strategy::kField;
    try {
      b = CreateBackend(o);
      break;
    } catch (const Error& e) {
      if (e.code() != ExitCode::kUnavailable) throw;
      why += std::string(e.what()) + "; ";
    }
  }
  if (!b) GTEST_SKIP() << "no device backend: " << why;
  std::cout << "[ backend  ] " << b->name() << " / " << b->device() << "\n";
  std::mt19937 rng(11);
  Cloud ref = RandomObject(rng, 400, 0.2);
  Cloud target = Transform(ref, RandomRigid(rng, 1.0, 0.05));
  b->AddReference(ref);
  b->SetTarget(target);
  std::vector<PoseQuery> q;
  for (int i = 0; i < 100; ++i) q.push_back(ToQuery(RandomRigid(rng, 1.0, 0.05), 0));
  std::vector<float> f;
  b->EvaluateTargetCentric(q, f);
  ASSERT_EQ(f.size(), q.size());
  // Compare with the CPU backend on the same field geometry (same defaults).
  BackendOptions c;
  c.kind = BackendKind::kCpu;
  c.strategy = Strategy::kField;
  auto cpu = CreateBackend(c);
  cpu->AddReference(ref);
  cpu->SetTarget(target);
  std::vector<float> want;
  cpu->EvaluateTargetCentric(q, want);
  for (size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(f[i], want[i], 1e-5 * want[i] + 1e-9) << "query " << i;
}

}  // namespace
}  // namespace evorec::fitness::test
