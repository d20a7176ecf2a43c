// kernels_cl/optim_math.h compiled as OpenCL C: Philox and the uniforms are bit-identical to the
// host, and a whole PSO / DE loop run inside one kernel reproduces Optimize() (bit for bit in
// double precision, closely in float). Skips when no OpenCL device is present.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <sstream>

#include "device/opencl.h"
#include "kernels_cl/optim_math.h"
#include "optim/optimizer.h"
#include "test_functions.h"

namespace evorec::optim {
namespace {

const char* kKernels = R"CL(
__kernel void philox(__global const uint* ctr, __global const uint* key, __global uint* out) {
  int i = get_global_id(0);
  uint c[4], k[2], o[4];
  for (int j = 0; j < 4; ++j) c[j] = ctr[4 * i + j];
  k[0] = key[2 * i]; k[1] = key[2 * i + 1];
  evorec_philox4x32_10(c, k, o);
  for (int j = 0; j < 4; ++j) out[4 * i + j] = o[j];
}
__kernel void uniforms(__global const uint* w, __global float* out) {
  int i = get_global_id(0);
  out[i] = (float)evorec_u01(w[i]);
}
static evorec_real sphere(__global const evorec_real* x, __global const evorec_real* shift) {
  evorec_real sum = 0;
  for (int d = 0; d < 6; ++d) sum += (x[d] - shift[d]) * (x[d] - shift[d]);
  return sum;
}
/* One work-item runs one swarm's whole PSO (method 0 global, 1 ring) or DE (method 2) loop. */
__kernel void run(int method, int adaptive, int n, int gens, ulong seed, evorec_real omega,
                  evorec_real phi1, evorec_real phi2, evorec_real vmaxf, evorec_real F, evorec_real CR,
                  __global const evorec_real* lo_all, __global const evorec_real* hi_all,
                  __global const int* per_all, __global const evorec_real* shift_all,
                  __global evorec_real* x_all, __global evorec_real* v_all, __global evorec_real* pb_all,
                  __global evorec_real* pf_all, __global evorec_real* fi_all, __global evorec_real* cri_all,
                  __global evorec_real* tf_all, __global evorec_real* tcr_all, __global evorec_real* hist) {
  int s = get_global_id(0);
  __global const evorec_real* lo = lo_all + 6 * s;
  __global const evorec_real* hi = hi_all + 6 * s;
  __global const int* per = per_all + 6 * s;
  __global const evorec_real* shift = shift_all + 6 * s;
  __global evorec_real* x = x_all + 6 * n * s;
  __global evorec_real* v = v_all + 6 * n * s;   /* PSO velocity; DE trial */
  __global evorec_real* pb = pb_all + 6 * n * s;
  __global evorec_real* pf = pf_all + n * s;
  __global evorec_real* fi = fi_all + n * s;
  __global evorec_real* cri = cri_all + n * s;
  __global evorec_real* tf = tf_all + n * s;
  __global evorec_real* tcr = tcr_all + n * s;
  int de = method == 2, i, d, g, best;
  for (i = 0; i < n; ++i) {
    evorec_init_particle(x + 6 * i, de ? 0 : v + 6 * i, lo, hi, vmaxf, seed, (uint)s, (uint)i);
    pf[i] = sphere(x + 6 * i, shift);
    for (d = 0; d < 6; ++d) pb[6 * i + d] = x[6 * i + d];
    fi[i] = F;
    cri[i] = CR;
  }
  best = evorec_argmin(pf, n);
  hist[(gens + 1) * s] = pf[best];
  for (g = 1; g <= gens; ++g) {
    /* adaptive inertia with the default omega_start = 0.9, omega_end = 0.4 */
    evorec_real w = adaptive ? (evorec_real)0.9 + ((evorec_real)0.4 - (evorec_real)0.9) * (evorec_real)(g - 1) /
                                                       (evorec_real)(gens > 1 ? gens - 1 : 1)
                             : omega;
    for (i = 0; i < n; ++i) {
      if (de) {
        evorec_real fp = F, cp = CR;
        if (adaptive) evorec_jde_adapt(fi[i], cri[i], seed, (uint)s, (uint)g, (uint)i, &fp, &cp);
        tf[i] = fp;
        tcr[i] = cp;
        evorec_de_trial(x, n, i, best, fp, cp, lo, hi, per, seed, (uint)s, (uint)g, v + 6 * i);
      } else {
        int nb = method == 1 ? evorec_ring_best(pf, n, i) : best;
        evorec_pso_particle(x + 6 * i, v + 6 * i, pb + 6 * i, pb + 6 * nb, lo, hi, per, w, phi1,
                            phi2, vmaxf, seed, (uint)s, (uint)g, (uint)i);
      }
    }
    for (i = 0; i < n; ++i) {
      __global evorec_real* c = de ? v + 6 * i : x + 6 * i;
      evorec_real f = sphere(c, shift);
      if (de ? !(f > pf[i]) : f < pf[i]) {
        for (d = 0; d < 6; ++d) {
          if (de) x[6 * i + d] = c[d]; else pb[6 * i + d] = c[d];
        }
        pf[i] = f;
        if (de) { fi[i] = tf[i]; cri[i] = tcr[i]; }
      }
    }
    best = evorec_argmin(pf, n);
    hist[(gens + 1) * s + g] = pf[best];
  }
}
)CL";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace cl = device::cl;

class OpenClParity : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    const std::vector<cl::DeviceId> devices = cl::Enumerate(&why);
    if (devices.empty()) GTEST_SKIP() << "no OpenCL device: " << why;
    context_ = std::make_unique<cl::Context>(devices[0]);
    queue_ = std::make_unique<cl::Queue>(*context_);
    math_ = ReadFile(std::string(EVOREC_SOURCE_DIR) + "/kernels_cl/optim_math.h");
    ASSERT_FALSE(math_.empty());
  }
  void TearDown() override {
    buffers_.clear();
    program_.reset();
  }
  // Builds the kernels above on optim_math.h; contraction off so double results match the host.
  // A failure throws with the build log.
  void Build(bool use_float) {
    std::string prelude = "#pragma OPENCL FP_CONTRACT OFF\n#define EVOREC_GLOBAL __global\n";
    prelude += use_float ? "#define EVOREC_REAL_FLOAT\n"
                         : "#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n";
    program_.reset();
    program_ = std::make_unique<cl::Program>(
        *context_, std::vector<const char*>{prelude.c_str(), math_.c_str(), kKernels}, "-cl-std=CL1.2",
        "the parity kernels");
  }
  // A device copy of `host` (kept until the test ends).
  template <class T>
  cl_mem Buffer(const std::vector<T>& host) {
    buffers_.push_back(std::make_unique<cl::Buffer<unsigned char>>());
    cl::Buffer<unsigned char>& b = *buffers_.back();
    b.Allocate(*context_, host.size() * sizeof(T), "a test buffer", "");
    queue_->Write(b.get(), 0, host.size() * sizeof(T), host.data());
    return b.get();
  }
  template <class T>
  void Read(cl_mem m, std::vector<T>& host) {
    queue_->Read(m, 0, host.size() * sizeof(T), host.data());
  }
  void Launch(const cl::Kernel& k, size_t global) {
    queue_->Launch(k, 1, &global, nullptr);
    queue_->Finish();
  }

  // Runs `swarms` swarms of method m in one kernel and returns each swarm's history.
  template <class Real>
  std::vector<std::vector<double>> DeviceRun(const Params& p, const std::vector<Box>& boxes,
                                             const std::vector<Vec>& shifts) {
    const int n = p.population, gens = p.generations, ns = static_cast<int>(boxes.size());
    std::vector<Real> lo, hi, shift, x(6 * n * ns), v(6 * n * ns), pb(6 * n * ns), pf(n * ns),
        fi(n * ns), cri(n * ns), tf(n * ns), tcr(n * ns), hist((gens + 1) * ns);
    std::vector<int> per;
    for (int s = 0; s < ns; ++s) {
      for (int d = 0; d < kDim; ++d) {
        lo.push_back(static_cast<Real>(boxes[s].lower[d]));
        hi.push_back(static_cast<Real>(boxes[s].upper[d]));
        per.push_back(boxes[s].periodic[d] ? 1 : 0);
        shift.push_back(static_cast<Real>(shifts[s][d]));
      }
    }
    cl::Kernel k(*program_, "run");
    const int method = static_cast<int>(p.method), adaptive = p.adaptive ? 1 : 0;
    const cl_ulong seed = p.seed;
    int a = k.Args(0, method, adaptive, n, gens, seed, static_cast<Real>(p.omega), static_cast<Real>(p.phi1),
                   static_cast<Real>(p.phi2), static_cast<Real>(p.vmax_fraction), static_cast<Real>(p.f),
                   static_cast<Real>(p.cr));
    const std::vector<cl_mem> bufs = {Buffer(lo), Buffer(hi),  Buffer(per), Buffer(shift), Buffer(x),
                                      Buffer(v),  Buffer(pb),  Buffer(pf),  Buffer(fi),    Buffer(cri),
                                      Buffer(tf), Buffer(tcr), Buffer(hist)};
    for (cl_mem m : bufs) k.Arg(a++, m);
    Launch(k, static_cast<size_t>(ns));
    Read(bufs.back(), hist);
    std::vector<std::vector<double>> out(ns);
    for (int s = 0; s < ns; ++s)
      out[s].assign(hist.begin() + (gens + 1) * s, hist.begin() + (gens + 1) * (s + 1));
    return out;
  }

  static RunResult HostRun(const Params& p, const std::vector<Box>& boxes,
                           const std::vector<Vec>& shifts) {
    return Optimize(p, boxes,
                    SwarmBatchFitness([&](const std::vector<Vec>& x, const std::vector<int>& swarm,
                                          std::vector<double>& f) {
                      for (size_t k = 0; k < x.size(); ++k) {
                        f[k] =
                            testing::Evaluate(testing::Function::kSphere, x[k], shifts[swarm[k]]);
                      }
                    }));
  }

  std::unique_ptr<cl::Context> context_;
  std::unique_ptr<cl::Queue> queue_;
  std::unique_ptr<cl::Program> program_;
  std::vector<std::unique_ptr<cl::Buffer<unsigned char>>> buffers_;
  std::string math_;
};

TEST_F(OpenClParity, PhiloxAndUniformsAreBitIdentical) {
  Build(true);
  const int n = 4096;
  std::vector<cl_uint> ctr(4 * n), key(2 * n), out(4 * n);
  std::mt19937 rng(3);
  for (auto& c : ctr) c = rng();
  for (auto& k : key) k = rng();
  cl::Kernel k(*program_, "philox");
  const cl_mem bo = Buffer(out);
  k.Args(0, Buffer(ctr), Buffer(key), bo);
  Launch(k, n);
  Read(bo, out);
  for (int i = 0; i < n; ++i) {
    evorec_u32 expect[4];
    evorec_philox4x32_10(&ctr[4 * i], &key[2 * i], expect);
    for (int j = 0; j < 4; ++j) ASSERT_EQ(out[4 * i + j], expect[j]) << i;
  }
  std::vector<float> u(n);
  cl::Kernel ku(*program_, "uniforms");
  const cl_mem bu = Buffer(u);
  ku.Args(0, Buffer(ctr), bu);
  Launch(ku, n);
  Read(bu, u);
  for (int i = 0; i < n; ++i) ASSERT_EQ(static_cast<double>(u[i]), evorec_u01(ctr[i])) << i;
}

TEST_F(OpenClParity, DeviceLoopReproducesTheHostLoop) {
  const bool fp64 = context_->fp64();
  if (!fp64) std::printf("[ note     ] no cl_khr_fp64: only the float loop is compared\n");
  std::vector<Box> boxes = {testing::CubeBox(), testing::CubeBox(2.0)};
  boxes[1].periodic[2] = true;
  const std::vector<Vec> shifts = {testing::ShiftFor(1), {0.5, -1.0, 1.9, 0.0, 0.3, -0.2}};
  for (bool use_float : {false, true}) {
    if (!use_float && !fp64) continue;
    Build(use_float);
    for (Method m : {Method::kPsoGlobal, Method::kPsoRing, Method::kDe}) {
      for (bool adaptive : {false, true}) {
        Params p = Params::Defaults(m);
        p.adaptive = adaptive;
        p.seed = 77;
        const RunResult host = HostRun(p, boxes, shifts);
        const auto device =
            use_float ? DeviceRun<float>(p, boxes, shifts) : DeviceRun<double>(p, boxes, shifts);
        for (size_t s = 0; s < boxes.size(); ++s) {
          const std::string what = MethodName(m) + (adaptive ? " adaptive" : "") +
                                   (use_float ? " float" : " double") + " swarm " +
                                   std::to_string(s);
          if (!use_float) {
            EXPECT_EQ(device[s], host.swarms[s].history) << what;
          } else {
            // Same uniforms, float arithmetic: the initial population agrees to float precision,
            // and both runs converge.
            EXPECT_NEAR(device[s][0], host.swarms[s].history[0], 1e-5 * host.swarms[s].history[0])
                << what;
            EXPECT_LT(device[s].back(), 1e-3) << what;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace evorec::optim
