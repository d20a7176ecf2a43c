// Fault injection (own process: the fault table reads EVOREC_FAULT once): an OpenCL build
// failure reports its build log (70), a device allocation failure with nothing smaller to try is
// 75 naming the stage and bytes, a failed launch is 70 naming the kernel, and the backend works
// afterwards.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/error.h"
#include "fitness/backend.h"
#include "oracle.h"

namespace evorec::fitness::test {
namespace {

// Set before main, so before the first FaultHit. Device allocations of the OpenCL backend, in
// order: 1 = clouds and fields (1.5x headroom), 2 = jobs, 3 = partial sums, 4 = results.
const bool kFaultEnv = [] {
  setenv("EVOREC_FAULT", "opencl_build:1,device_alloc:3,kernel_launch:1", 1);
  return true;
}();

TEST(FitnessFault, BuildAllocAndLaunchFailures) {
  ASSERT_TRUE(kFaultEnv);
  BackendOptions o;
  o.kind = BackendKind::kOpenCL;
  o.strategy = Strategy::kExact;
  try {
    CreateBackend(o);
    FAIL() << "the injected OpenCL build failure must throw";
  } catch (const Error& e) {
    if (e.code() == ExitCode::kUnavailable) GTEST_SKIP() << "no OpenCL device: " << e.what();
    EXPECT_EQ(e.code(), ExitCode::kSoftware);
    std::string m = e.what();
    EXPECT_NE(m.find("build log"), std::string::npos) << m;
    EXPECT_NE(m.find("opencl_build"), std::string::npos) << m;
    EXPECT_NE(m.find("error", m.find("build log")), std::string::npos) << "the compiler's own log must follow: " << m;
  }
  auto b = CreateBackend(o);  // the second build succeeds
  std::mt19937 rng(7);
  Cloud ref = RandomObject(rng, 300, 0.2);
  Cloud target = Transform(ref, RandomRigid(rng, 1.0, 0.05));
  b->AddReference(ref);
  b->SetTarget(target);
  std::vector<PoseQuery> one = {ToQuery(RandomRigid(rng, 1.0, 0.05), 0)};
  std::vector<float> f;
  try {
    b->EvaluateTargetCentric(one, f);  // allocation 3 fails; one pose cannot be split further
    FAIL() << "the injected allocation failure must throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kTempFail);
    std::string m = e.what();
    EXPECT_NE(m.find("stage: evaluate"), std::string::npos) << m;
    EXPECT_NE(m.find("bytes"), std::string::npos) << m;
  }
  try {
    b->EvaluateTargetCentric(one, f);
    FAIL() << "the injected launch failure must throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kSoftware);
    EXPECT_NE(std::string(e.what()).find("evorec_exact"), std::string::npos) << e.what();
  }
  b->EvaluateTargetCentric(one, f);
  ASSERT_EQ(f.size(), 1u);
  double want = TargetCentric(ref, target, one[0]);
  EXPECT_NEAR(f[0], want, 1e-5 * want);
}

}  // namespace
}  // namespace evorec::fitness::test
