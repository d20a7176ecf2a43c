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
  BackendOptions o;
  o.strategy = Strategy::kField;
  for (BackendKind k : {BackendKind::kCuda, BackendKind::kOpenCL}) {
    o.kind = k;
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
  // What the retried, smaller batches must reproduce: the same evaluation on a second backend of
  // the same kind, the fault spent (a query's sum may be split into other chunks: float rounding).
  auto again = CreateBackend(o);
  again->AddReference(ref);
  again->SetTarget(target);
  std::vector<float> want;
  again->EvaluateTargetCentric(q, want);
  ASSERT_EQ(want.size(), q.size());
  for (size_t i = 0; i < q.size(); ++i)
    EXPECT_NEAR(f[i], want[i], 2e-6 * want[i] + 1e-12) << "query " << i;
  // And the CPU backend on the same field geometry agrees within the two field paths' float
  // differences (their bound against the exact fitness is fitness_test's).
  BackendOptions c = o;
  c.kind = BackendKind::kCpu;
  auto cpu = CreateBackend(c);
  cpu->AddReference(ref);
  cpu->SetTarget(target);
  cpu->EvaluateTargetCentric(q, want);
  for (size_t i = 0; i < q.size(); ++i)
    EXPECT_NEAR(f[i], want[i], 1e-4 * want[i] + 1e-9) << "query " << i;
}

}  // namespace
}  // namespace evorec::fitness::test
