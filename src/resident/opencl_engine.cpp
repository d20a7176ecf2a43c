// OpenCL engine: compiles kernels_cl/search.cl (embedded) with the fitness math and optim_math.h
// at start, in double when the device has cl_khr_fp64 (else float), and enqueues a whole run back
// to back on one in-order queue: no host read until the final results.
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <algorithm>
#include <map>
#include <sstream>

#include "core/error.h"
#include "resident/engine_base.h"
#include "resident/engines.h"
#include "search_source.h"

namespace evorec::resident {
namespace {

void Check(cl_int s, const char* what) {
  if (s != CL_SUCCESS) {
    Fail(ExitCode::kSoftware, std::string("OpenCL (device loop): ") + what + " failed: status " + std::to_string(s));
  }
}

cl_device_id FirstDevice(int index, std::string* why) {
  cl_uint np = 0;
  if (clGetPlatformIDs(0, nullptr, &np) != CL_SUCCESS || np == 0) {
    if (why) *why = "no OpenCL platform";
    return nullptr;
  }
  std::vector<cl_platform_id> platforms(np);
  clGetPlatformIDs(np, platforms.data(), nullptr);
  std::vector<cl_device_id> all;
  for (cl_platform_id p : platforms) {
    cl_uint nd = 0;
    if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &nd) != CL_SUCCESS || nd == 0) continue;
    std::vector<cl_device_id> d(nd);
    clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, nd, d.data(), nullptr);
    all.insert(all.end(), d.begin(), d.end());
  }
  if (index < 0 || index >= static_cast<int>(all.size())) {
    if (why) *why = std::to_string(all.size()) + " OpenCL device(s), index " + std::to_string(index) + " asked for";
    return nullptr;
  }
  return all[index];
}

std::string DeviceString(cl_device_id d, cl_device_info what) {
  size_t n = 0;
  Check(clGetDeviceInfo(d, what, 0, nullptr, &n), "clGetDeviceInfo");
  std::string s(n, '\0');
  Check(clGetDeviceInfo(d, what, n, s.data(), nullptr), "clGetDeviceInfo");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

class OpenClEngine final : public EngineBase {
 public:
  OpenClEngine(const EngineOptions& options, cl_device_id device) : EngineBase(options), device_(device) {
    name_ = DeviceString(device, CL_DEVICE_NAME);
    fp64_ = DeviceString(device, CL_DEVICE_EXTENSIONS).find("cl_khr_fp64") != std::string::npos;
    real_ = fp64_ ? sizeof(double) : sizeof(float);
    cl_device_type type = 0;
    Check(clGetDeviceInfo(device, CL_DEVICE_TYPE, sizeof(type), &type, nullptr), "clGetDeviceInfo");
    rows_ = options.rows == EngineOptions::Rows::kOn ||
            (options.rows == EngineOptions::Rows::kAuto && (type & CL_DEVICE_TYPE_CPU) != 0);
    cl_int s = CL_SUCCESS;
    ctx_ = clCreateContext(nullptr, 1, &device_, nullptr, nullptr, &s);
    Check(s, "clCreateContext");
    queue_ = clCreateCommandQueue(ctx_, device_, 0, &s);
    Check(s, "clCreateCommandQueue");
    Build();
  }
  ~OpenClEngine() override {
    for (auto& [name, b] : buffers_) {
      if (b.mem) clReleaseMemObject(b.mem);
    }
    for (cl_kernel k : {init_, eval_, step_, fused_, rows_kernel_}) {
      if (k) clReleaseKernel(k);
    }
    if (program_) clReleaseProgram(program_);
    if (queue_) clReleaseCommandQueue(queue_);
    if (ctx_) clReleaseContext(ctx_);
  }
  std::string name() const override { return "opencl"; }
  std::string device() const override {
    return name_ + (fp64_ ? " (double state" : " (float state") + (rows_ ? ", per-particle eval)" : ")");
  }
  size_t DeviceBytes() const override {
    size_t n = 0;
    for (const auto& [name, b] : buffers_) n += b.bytes;
    return n;
  }

 protected:
  void Execute(const HostRun& r, RawResult& out) override {
    const size_t S = r.swarms, N = r.particles(), G1 = r.generations + 1;
    const std::vector<float>& data = layout_.data();
    size_t from = layout_.dirty_from();
    const size_t need = data.size() * sizeof(float);  // headroom as in the CUDA engine
    if (need > buffers_["static"].bytes && Grow("static", need + need / 2)) from = 0;
    if (from < data.size()) Write("static", data.data() + from, (data.size() - from) * sizeof(float), from * sizeof(float));
    layout_.MarkUploaded();
    Grow("cfg", r.cfg.size() * sizeof(int));
    Grow("coef", r.coef.size() * real_);
    Grow("ref", S * sizeof(int));
    Grow("lo", S * 6 * real_);
    Grow("hi", S * 6 * real_);
    Grow("per", S * 6 * sizeof(int));
    Grow("tmpl", r.tmpl.size() * sizeof(evorec_job));
    for (const char* n : {"x", "v", "pb", "tr"}) Grow(n, N * 6 * real_);
    for (const char* n : {"pf", "fi", "cri", "tfp", "tcrp"}) Grow(n, N * real_);
    for (const char* n : {"best", "stag", "running", "gens_run", "counter"}) Grow(n, S * sizeof(int));
    Grow("res_x", S * 6 * real_);
    Grow("res_f", S * real_);
    Grow("hist", S * G1 * real_);
    Grow("pose", N * 12 * sizeof(float));
    Grow("partial", r.blocks() * sizeof(float));

    Write("cfg", r.cfg.data(), r.cfg.size() * sizeof(int));
    WriteReal("coef", r.coef);
    Write("ref", r.ref.data(), S * sizeof(int));
    WriteReal("lo", r.lo);
    WriteReal("hi", r.hi);
    Write("per", r.per.data(), S * 6 * sizeof(int));
    Write("tmpl", r.tmpl.data(), r.tmpl.size() * sizeof(evorec_job));
    const cl_int zero = 0;
    Check(clEnqueueFillBuffer(queue_, Mem("counter"), &zero, sizeof(zero), 0, S * sizeof(int), 0, nullptr, nullptr),
          "clEnqueueFillBuffer");

    int a = SetState(init_, 0);
    (void)a;
    Launch(init_, "evorec_search_init", (N + 63) / 64 * 64, 64);
    const size_t groups = r.blocks();
    const bool fused = options_.launch != EngineOptions::Launch::kSplit && !rows_;
    cl_kernel eval = rows_ ? rows_kernel_ : eval_;
    if (!fused) {
      int k = 0;
      for (const char* n : {"static", "tmpl", "cfg", "ref", "running", "pose", "partial"}) Arg(eval, k++, Mem(n));
      Arg(step_, 1, Mem("tmpl"));
      Arg(step_, 2, Mem("partial"));
      SetState(step_, 3);
    } else {
      int k = 1;
      for (const char* n : {"static", "tmpl", "partial", "counter"}) Arg(fused_, k++, Mem(n));
      SetState(fused_, 5);
    }
    for (int g = 0; g <= r.generations; ++g) {
      if (fused) {
        Arg(fused_, 0, g);
        Launch(fused_, "evorec_search_fused", groups * EVOREC_BLOCK, EVOREC_BLOCK);
      } else {
        if (rows_) {
          Launch(eval, "evorec_search_eval_rows", (N + 15) / 16 * 16, 16);
        } else {
          Launch(eval, "evorec_search_eval", groups * EVOREC_BLOCK, EVOREC_BLOCK);
        }
        Arg(step_, 0, g);
        Launch(step_, "evorec_search_step", S * EVOREC_BLOCK, EVOREC_BLOCK);
      }
    }
    out.res_x = ReadReal("res_x", S * 6);
    out.res_f = ReadReal("res_f", S);
    out.hist = ReadReal("hist", S * G1);
    out.gens_run.resize(S);
    Read("gens_run", out.gens_run.data(), S * sizeof(int));
    if (r.keep_population) {
      out.cand = ReadReal(r.cfg[2] == 2 ? "tr" : "x", N * 6);
      out.partial.resize(r.blocks());
      Read("partial", out.partial.data(), r.blocks() * sizeof(float));
    }
  }

 private:
  struct Buffer {
    cl_mem mem = nullptr;
    size_t bytes = 0;
  };

  void Build() {
    std::string prelude = "#pragma OPENCL FP_CONTRACT OFF\n";
    prelude += fp64_ ? "#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n" : "#define EVOREC_REAL_FLOAT 1\n";
    const char* parts[2] = {prelude.c_str(), kSearchSource};
    cl_int s = CL_SUCCESS;
    program_ = clCreateProgramWithSource(ctx_, 2, parts, nullptr, &s);
    Check(s, "clCreateProgramWithSource");
    s = clBuildProgram(program_, 1, &device_, "-cl-std=CL1.2", nullptr, nullptr);
    if (s != CL_SUCCESS) {
      size_t n = 0;
      clGetProgramBuildInfo(program_, device_, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
      std::string log(n, '\0');
      clGetProgramBuildInfo(program_, device_, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
      Fail(ExitCode::kSoftware, "OpenCL (device loop): clBuildProgram of kernels_cl/search.cl failed (status " +
                                    std::to_string(s) + ") on " + name_ + "; build log:\n" + log);
    }
    init_ = Kernel("evorec_search_init");
    eval_ = Kernel("evorec_search_eval");
    step_ = Kernel("evorec_search_step");
    fused_ = Kernel("evorec_search_fused");
    rows_kernel_ = Kernel("evorec_search_eval_rows");
  }
  cl_kernel Kernel(const char* name) {
    cl_int s = CL_SUCCESS;
    cl_kernel k = clCreateKernel(program_, name, &s);
    Check(s, "clCreateKernel");
    return k;
  }
  /// Ensures buffer `name` holds `bytes`; true when it was (re)allocated.
  bool Grow(const std::string& name, size_t bytes) {
    Buffer& b = buffers_[name];
    if (b.mem && b.bytes >= bytes) return false;
    if (b.mem) clReleaseMemObject(b.mem);
    cl_int s = CL_SUCCESS;
    b.mem = clCreateBuffer(ctx_, CL_MEM_READ_WRITE, std::max<size_t>(bytes, 64), nullptr, &s);
    if (s != CL_SUCCESS) {
      b.mem = nullptr;
      b.bytes = 0;
      std::ostringstream m;
      m << "OpenCL (device loop): cannot allocate " << bytes << " bytes for " << name << " on " << name_
        << " (status " << s << "); hint: fewer swarms or particles, or a larger field voxel";
      Fail(ExitCode::kTempFail, m.str());
    }
    b.bytes = bytes;
    return true;
  }
  cl_mem Mem(const std::string& name) { return buffers_.at(name).mem; }
  void Write(const std::string& name, const void* p, size_t bytes, size_t offset = 0) {
    if (bytes == 0) return;
    Check(clEnqueueWriteBuffer(queue_, Mem(name), CL_TRUE, offset, bytes, p, 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
  }
  void WriteReal(const std::string& name, const std::vector<double>& v) {
    if (fp64_) {
      Write(name, v.data(), v.size() * sizeof(double));
    } else {
      std::vector<float> f(v.begin(), v.end());
      Write(name, f.data(), f.size() * sizeof(float));
    }
  }
  void Read(const std::string& name, void* p, size_t bytes) {
    if (bytes == 0) return;
    Check(clEnqueueReadBuffer(queue_, Mem(name), CL_TRUE, 0, bytes, p, 0, nullptr, nullptr), "clEnqueueReadBuffer");
  }
  std::vector<double> ReadReal(const std::string& name, size_t n) {
    if (fp64_) {
      std::vector<double> v(n);
      Read(name, v.data(), n * sizeof(double));
      return v;
    }
    std::vector<float> f(n);
    Read(name, f.data(), n * sizeof(float));
    return std::vector<double>(f.begin(), f.end());
  }
  template <typename T>
  void Arg(cl_kernel k, int i, const T& v) {
    Check(clSetKernelArg(k, static_cast<cl_uint>(i), sizeof(T), &v), "clSetKernelArg");
  }
  /// The EVOREC_STATE_PARAMS arguments from index `first`; returns the next index.
  int SetState(cl_kernel k, int first) {
    for (const char* n : {"cfg", "coef", "ref", "lo", "hi", "per", "x", "v", "pb", "tr", "pf", "fi", "cri", "tfp",
                          "tcrp", "best", "stag", "running", "res_x", "res_f", "hist", "gens_run", "pose"}) {
      Arg(k, first++, Mem(n));
    }
    return first;
  }
  void Launch(cl_kernel k, const char* name, size_t global, size_t local) {
    cl_int s = clEnqueueNDRangeKernel(queue_, k, 1, nullptr, &global, &local, 0, nullptr, nullptr);
    if (s != CL_SUCCESS) {
      Fail(ExitCode::kSoftware, std::string("OpenCL (device loop): enqueue of kernel ") + name + " failed: status " +
                                    std::to_string(s) + " on " + name_);
    }
  }

  cl_device_id device_;
  std::string name_;
  bool fp64_ = false;
  size_t real_ = sizeof(double);
  cl_context ctx_ = nullptr;
  cl_command_queue queue_ = nullptr;
  cl_program program_ = nullptr;
  cl_kernel init_ = nullptr, eval_ = nullptr, step_ = nullptr, fused_ = nullptr, rows_kernel_ = nullptr;
  bool rows_ = false;  // evorec_search_eval_rows instead of block evaluation
  std::map<std::string, Buffer> buffers_;
};

}  // namespace

bool OpenClAvailable(std::string* why) { return FirstDevice(0, why) != nullptr; }

std::unique_ptr<Engine> CreateOpenClEngine(const EngineOptions& options) {
  std::string why;
  cl_device_id d = FirstDevice(options.device_index, &why);
  if (!d) Fail(ExitCode::kUnavailable, "device loop: OpenCL unavailable: " + why);
  return std::make_unique<OpenClEngine>(options, d);
}

}  // namespace evorec::resident
