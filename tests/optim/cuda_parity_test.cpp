// kernels_cl/optim_math.h compiled by nvcc: Philox and uniforms bit-identical to the host, and
// whole PSO / DE loops on the GPU reproduce Optimize() (bit for bit in double without FMA
// contraction, closely in float). Skips without a CUDA device.
#include "cuda_parity.h"

#include <gtest/gtest.h>

#include <random>

#include "kernels_cl/optim_math.h"
#include "optim/optimizer.h"
#include "test_functions.h"

namespace evorec::optim {
namespace {

class CudaParity : public ::testing::Test {
 protected:
  void SetUp() override {
    if (ParityDeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  }
};

TEST_F(CudaParity, PhiloxAndUniformsAreBitIdentical) {
  const int n = 1 << 16;
  std::vector<uint32_t> ctr(4 * n), key(2 * n), out(4 * n);
  std::vector<float> u(n);
  std::mt19937 rng(11);
  for (auto& c : ctr) c = rng();
  for (auto& k : key) k = rng();
  ASSERT_TRUE(ParityPhilox(ctr.data(), key.data(), out.data(), u.data(), n));
  for (int i = 0; i < n; ++i) {
    evorec_u32 expect[4];
    evorec_philox4x32_10(&ctr[4 * i], &key[2 * i], expect);
    for (int j = 0; j < 4; ++j) ASSERT_EQ(out[4 * i + j], expect[j]) << i;
    ASSERT_EQ(static_cast<double>(u[i]), evorec_u01(ctr[4 * i])) << i;
  }
}

template <class Real>
std::vector<std::vector<double>> DeviceRun(const Params& p, const std::vector<Box>& boxes,
                                           const std::vector<Vec>& shifts) {
  const int ns = static_cast<int>(boxes.size());
  ParityLoop a{static_cast<int>(p.method),
               p.adaptive ? 1 : 0,
               p.population,
               p.generations,
               ns,
               p.seed,
               p.omega,
               p.phi1,
               p.phi2,
               p.vmax_fraction,
               p.f,
               p.cr,
               p.omega_start,
               p.omega_end};
  std::vector<Real> lo, hi, shift, hist((p.generations + 1) * ns);
  std::vector<int> per;
  for (int s = 0; s < ns; ++s) {
    for (int d = 0; d < kDim; ++d) {
      lo.push_back(static_cast<Real>(boxes[s].lower[d]));
      hi.push_back(static_cast<Real>(boxes[s].upper[d]));
      per.push_back(boxes[s].periodic[d] ? 1 : 0);
      shift.push_back(static_cast<Real>(shifts[s][d]));
    }
  }
  bool ok;
  if constexpr (std::is_same_v<Real, double>) {
    ok = ParityRunDouble(a, lo.data(), hi.data(), per.data(), shift.data(), hist.data());
  } else {
    ok = ParityRunFloat(a, lo.data(), hi.data(), per.data(), shift.data(), hist.data());
  }
  EXPECT_TRUE(ok);
  std::vector<std::vector<double>> out(ns);
  for (int s = 0; s < ns; ++s) {
    out[s].assign(hist.begin() + (p.generations + 1) * s,
                  hist.begin() + (p.generations + 1) * (s + 1));
  }
  return out;
}

TEST_F(CudaParity, DeviceLoopReproducesTheHostLoop) {
  std::vector<Box> boxes(64, testing::CubeBox());
  std::vector<Vec> shifts;
  for (int s = 0; s < 64; ++s) {
    if (s % 2) boxes[s] = testing::CubeBox(2.0), boxes[s].periodic[2] = true;
    shifts.push_back(testing::ShiftFor(100 + s));
    for (double& v : shifts.back()) v *= 0.7;
  }
  for (Method m : {Method::kPsoGlobal, Method::kPsoRing, Method::kDe}) {
    for (bool adaptive : {false, true}) {
      Params p = Params::Defaults(m);
      p.adaptive = adaptive;
      p.seed = 2024;
      const RunResult host =
          Optimize(p, boxes,
                   SwarmBatchFitness([&](const std::vector<Vec>& x, const std::vector<int>& swarm,
                                         std::vector<double>& f) {
                     for (size_t k = 0; k < x.size(); ++k)
                       f[k] = testing::Evaluate(testing::Function::kSphere, x[k], shifts[swarm[k]]);
                   }));
      const auto dd = DeviceRun<double>(p, boxes, shifts);
      const auto df = DeviceRun<float>(p, boxes, shifts);
      int float_close = 0;
      for (size_t s = 0; s < boxes.size(); ++s) {
        const std::string what =
            MethodName(m) + (adaptive ? " adaptive" : "") + " swarm " + std::to_string(s);
        EXPECT_EQ(dd[s], host.swarms[s].history) << what << " (double)";
        EXPECT_NEAR(df[s][0], host.swarms[s].history[0], 1e-5 * host.swarms[s].history[0]) << what;
        // float runs follow the host until rounding flips a comparison; count the agreeing ones
        float_close +=
            std::abs(df[s][10] - host.swarms[s].history[10]) <= 1e-3 * host.swarms[s].history[10];
      }
      std::printf("[ float    ] %s%s: %d/64 swarms within 1e-3 of the host after 10 generations\n",
                  MethodName(m).c_str(), adaptive ? " adaptive" : "", float_close);
    }
  }
}

}  // namespace
}  // namespace evorec::optim
