// kernels_cl/optim_math.h compiled as OpenCL C: Philox and the uniforms are bit-identical to the
// host, and a whole PSO / DE loop run inside one kernel reproduces Optimize() (bit for bit in
// double precision, closely in float). Skips when no OpenCL device is present.
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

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

class OpenClParity : public ::testing::Test {
 protected:
  void SetUp() override {
    cl_uint n = 0;
    if (clGetPlatformIDs(0, nullptr, &n) != CL_SUCCESS || n == 0)
      GTEST_SKIP() << "no OpenCL platform";
    std::vector<cl_platform_id> platforms(n);
    clGetPlatformIDs(n, platforms.data(), nullptr);
    for (cl_platform_id p : platforms) {
      if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 1, &device_, nullptr) == CL_SUCCESS) break;
      device_ = nullptr;
    }
    if (!device_) GTEST_SKIP() << "no OpenCL device";
    cl_int s;
    ctx_ = clCreateContext(nullptr, 1, &device_, nullptr, nullptr, &s);
    ASSERT_EQ(s, CL_SUCCESS);
    queue_ = clCreateCommandQueue(ctx_, device_, 0, &s);
    ASSERT_EQ(s, CL_SUCCESS);
    math_ = ReadFile(std::string(EVOREC_SOURCE_DIR) + "/kernels_cl/optim_math.h");
    ASSERT_FALSE(math_.empty());
  }
  void TearDown() override {
    for (cl_mem m : mems_) clReleaseMemObject(m);
    if (program_) clReleaseProgram(program_);
    if (queue_) clReleaseCommandQueue(queue_);
    if (ctx_) clReleaseContext(ctx_);
  }
  bool HasDouble() {
    size_t size = 0;
    clGetDeviceInfo(device_, CL_DEVICE_EXTENSIONS, 0, nullptr, &size);
    std::string ext(size, '\0');
    clGetDeviceInfo(device_, CL_DEVICE_EXTENSIONS, size, ext.data(), nullptr);
    return ext.find("cl_khr_fp64") != std::string::npos;
  }
  // Builds the kernels above on optim_math.h; contraction off so double results match the host.
  void Build(bool use_float) {
    std::string prelude = "#pragma OPENCL FP_CONTRACT OFF\n#define EVOREC_GLOBAL __global\n";
    prelude += use_float ? "#define EVOREC_REAL_FLOAT\n"
                         : "#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n";
    const std::string source = prelude + math_ + kKernels;
    const char* src = source.c_str();
    cl_int s;
    program_ = clCreateProgramWithSource(ctx_, 1, &src, nullptr, &s);
    ASSERT_EQ(s, CL_SUCCESS);
    if (clBuildProgram(program_, 1, &device_, "-cl-std=CL1.2", nullptr, nullptr) != CL_SUCCESS) {
      size_t n = 0;
      clGetProgramBuildInfo(program_, device_, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
      std::string log(n, '\0');
      clGetProgramBuildInfo(program_, device_, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
      FAIL() << "OpenCL build failed:\n" << log;
    }
  }
  template <class T>
  cl_mem Buffer(std::vector<T>& host) {
    cl_int s;
    cl_mem m = clCreateBuffer(ctx_, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR,
                              host.size() * sizeof(T), host.data(), &s);
    EXPECT_EQ(s, CL_SUCCESS);
    mems_.push_back(m);
    return m;
  }
  template <class T>
  void Read(cl_mem m, std::vector<T>& host) {
    ASSERT_EQ(clEnqueueReadBuffer(queue_, m, CL_TRUE, 0, host.size() * sizeof(T), host.data(), 0,
                                  nullptr, nullptr),
              CL_SUCCESS);
  }
  void Launch(cl_kernel k, size_t global) {
    ASSERT_EQ(clEnqueueNDRangeKernel(queue_, k, 1, nullptr, &global, nullptr, 0, nullptr, nullptr),
              CL_SUCCESS);
    ASSERT_EQ(clFinish(queue_), CL_SUCCESS);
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
    cl_int st;
    cl_kernel k = clCreateKernel(program_, "run", &st);
    EXPECT_EQ(st, CL_SUCCESS);
    const int method = static_cast<int>(p.method), adaptive = p.adaptive ? 1 : 0;
    const cl_ulong seed = p.seed;
    const Real omega = static_cast<Real>(p.omega), phi1 = static_cast<Real>(p.phi1),
               phi2 = static_cast<Real>(p.phi2), vmaxf = static_cast<Real>(p.vmax_fraction),
               F = static_cast<Real>(p.f), CR = static_cast<Real>(p.cr);
    int a = 0;
    clSetKernelArg(k, a++, sizeof(int), &method);
    clSetKernelArg(k, a++, sizeof(int), &adaptive);
    clSetKernelArg(k, a++, sizeof(int), &n);
    clSetKernelArg(k, a++, sizeof(int), &gens);
    clSetKernelArg(k, a++, sizeof(cl_ulong), &seed);
    for (const Real* r : {&omega, &phi1, &phi2, &vmaxf, &F, &CR})
      clSetKernelArg(k, a++, sizeof(Real), r);
    std::vector<cl_mem> bufs = {Buffer(lo), Buffer(hi),  Buffer(per), Buffer(shift), Buffer(x),
                                Buffer(v),  Buffer(pb),  Buffer(pf),  Buffer(fi),    Buffer(cri),
                                Buffer(tf), Buffer(tcr), Buffer(hist)};
    for (cl_mem& m : bufs) clSetKernelArg(k, a++, sizeof(cl_mem), &m);
    Launch(k, static_cast<size_t>(ns));
    Read(bufs.back(), hist);
    clReleaseKernel(k);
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

  cl_device_id device_ = nullptr;
  cl_context ctx_ = nullptr;
  cl_command_queue queue_ = nullptr;
  cl_program program_ = nullptr;
  std::vector<cl_mem> mems_;
  std::string math_;
};

TEST_F(OpenClParity, PhiloxAndUniformsAreBitIdentical) {
  Build(true);
  const int n = 4096;
  std::vector<cl_uint> ctr(4 * n), key(2 * n), out(4 * n);
  std::mt19937 rng(3);
  for (auto& c : ctr) c = rng();
  for (auto& k : key) k = rng();
  cl_int s;
  cl_kernel k = clCreateKernel(program_, "philox", &s);
  ASSERT_EQ(s, CL_SUCCESS);
  cl_mem bc = Buffer(ctr), bk = Buffer(key), bo = Buffer(out);
  clSetKernelArg(k, 0, sizeof(cl_mem), &bc);
  clSetKernelArg(k, 1, sizeof(cl_mem), &bk);
  clSetKernelArg(k, 2, sizeof(cl_mem), &bo);
  Launch(k, n);
  Read(bo, out);
  clReleaseKernel(k);
  for (int i = 0; i < n; ++i) {
    evorec_u32 expect[4];
    evorec_philox4x32_10(&ctr[4 * i], &key[2 * i], expect);
    for (int j = 0; j < 4; ++j) ASSERT_EQ(out[4 * i + j], expect[j]) << i;
  }
  std::vector<float> u(n);
  cl_kernel ku = clCreateKernel(program_, "uniforms", &s);
  cl_mem bw = Buffer(ctr), bu = Buffer(u);
  clSetKernelArg(ku, 0, sizeof(cl_mem), &bw);
  clSetKernelArg(ku, 1, sizeof(cl_mem), &bu);
  Launch(ku, n);
  Read(bu, u);
  clReleaseKernel(ku);
  for (int i = 0; i < n; ++i) ASSERT_EQ(static_cast<double>(u[i]), evorec_u01(ctr[i])) << i;
}

TEST_F(OpenClParity, DeviceLoopReproducesTheHostLoop) {
  const bool fp64 = HasDouble();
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
    clReleaseProgram(program_);
    program_ = nullptr;
  }
}

}  // namespace
}  // namespace evorec::optim
