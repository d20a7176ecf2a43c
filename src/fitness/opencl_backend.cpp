// OpenCL backend: compiles the embedded kernels_cl/ sources at start (printing the build log on
// failure), keeps the packed clouds and fields in one buffer, and evaluates batches of jobs,
// halving the batch when the device cannot hold its scratch buffers.
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "core/fault.h"
#include "core/log.h"
#include "fitness/backend_base.h"
#include "fitness/backends.h"
#include "opencl_source.h"

namespace evorec::fitness {
namespace {

std::string Status(cl_int s) {
  switch (s) {
    case CL_DEVICE_NOT_FOUND: return "CL_DEVICE_NOT_FOUND";
    case CL_MEM_OBJECT_ALLOCATION_FAILURE: return "CL_MEM_OBJECT_ALLOCATION_FAILURE";
    case CL_OUT_OF_RESOURCES: return "CL_OUT_OF_RESOURCES";
    case CL_OUT_OF_HOST_MEMORY: return "CL_OUT_OF_HOST_MEMORY";
    case CL_BUILD_PROGRAM_FAILURE: return "CL_BUILD_PROGRAM_FAILURE";
    case CL_INVALID_VALUE: return "CL_INVALID_VALUE";
    case CL_INVALID_BUFFER_SIZE: return "CL_INVALID_BUFFER_SIZE";
    case CL_INVALID_WORK_GROUP_SIZE: return "CL_INVALID_WORK_GROUP_SIZE";
    case CL_INVALID_KERNEL_ARGS: return "CL_INVALID_KERNEL_ARGS";
    case -1001: return "CL_PLATFORM_NOT_FOUND_KHR (no ICD found)";
    default: return "status " + std::to_string(s);
  }
}

void Check(cl_int s, const char* function) {
  if (s != CL_SUCCESS) Fail(ExitCode::kSoftware, std::string("OpenCL: ") + function + " failed: " + Status(s));
}

bool IsOutOfMemory(cl_int s) {
  return s == CL_MEM_OBJECT_ALLOCATION_FAILURE || s == CL_OUT_OF_RESOURCES || s == CL_OUT_OF_HOST_MEMORY ||
         s == CL_INVALID_BUFFER_SIZE;
}

std::string DeviceString(cl_device_id d, cl_device_info what) {
  size_t n = 0;
  Check(clGetDeviceInfo(d, what, 0, nullptr, &n), "clGetDeviceInfo");
  std::string s(n, '\0');
  Check(clGetDeviceInfo(d, what, n, s.data(), nullptr), "clGetDeviceInfo");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

template <typename T>
T DeviceValue(cl_device_id d, cl_device_info what) {
  T v{};
  Check(clGetDeviceInfo(d, what, sizeof(T), &v, nullptr), "clGetDeviceInfo");
  return v;
}

struct ClDevice {
  cl_platform_id platform;
  cl_device_id device;
  std::string platform_name;
};

/// Every device of every platform, in platform order.
std::vector<ClDevice> Enumerate(std::string* why) {
  cl_uint np = 0;
  cl_int s = clGetPlatformIDs(0, nullptr, &np);
  if (s != CL_SUCCESS || np == 0) {
    if (why) *why = s == CL_SUCCESS ? "no OpenCL platform" : "clGetPlatformIDs failed: " + Status(s);
    return {};
  }
  std::vector<cl_platform_id> platforms(np);
  Check(clGetPlatformIDs(np, platforms.data(), nullptr), "clGetPlatformIDs");
  std::vector<ClDevice> out;
  for (cl_platform_id p : platforms) {
    cl_uint nd = 0;
    if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &nd) != CL_SUCCESS || nd == 0) continue;
    std::vector<cl_device_id> devices(nd);
    Check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, nd, devices.data(), nullptr), "clGetDeviceIDs");
    size_t n = 0;
    Check(clGetPlatformInfo(p, CL_PLATFORM_NAME, 0, nullptr, &n), "clGetPlatformInfo");
    std::string name(n, '\0');
    Check(clGetPlatformInfo(p, CL_PLATFORM_NAME, n, name.data(), nullptr), "clGetPlatformInfo");
    while (!name.empty() && name.back() == '\0') name.pop_back();
    for (cl_device_id d : devices) out.push_back({p, d, name});
  }
  if (out.empty() && why) *why = "OpenCL platforms found but no device";
  return out;
}

/// An owned cl_mem with its size.
class Buffer {
 public:
  Buffer() = default;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer() { Reset(); }
  void Reset() {
    if (mem_) clReleaseMemObject(mem_);
    mem_ = nullptr;
    bytes_ = 0;
  }
  /// Allocates `bytes`; false when the device is out of memory (or the fault site fires).
  bool Allocate(cl_context ctx, size_t bytes, size_t max_alloc) {
    Reset();
    if (FaultHit("device_alloc") || bytes > max_alloc) return false;
    cl_int s = CL_SUCCESS;
    mem_ = clCreateBuffer(ctx, CL_MEM_READ_WRITE, std::max<size_t>(bytes, 4), nullptr, &s);
    if (IsOutOfMemory(s)) {
      mem_ = nullptr;
      return false;
    }
    Check(s, "clCreateBuffer");
    bytes_ = bytes;
    return true;
  }
  cl_mem get() const { return mem_; }
  size_t bytes() const { return bytes_; }

 private:
  cl_mem mem_ = nullptr;
  size_t bytes_ = 0;
};

class OpenClBackend final : public BackendBase {
 public:
  OpenClBackend(const BackendOptions& options, const ClDevice& dev) : BackendBase(options), dev_(dev) {
    name_ = DeviceString(dev.device, CL_DEVICE_NAME);
    max_alloc_ = DeviceValue<cl_ulong>(dev.device, CL_DEVICE_MAX_MEM_ALLOC_SIZE);
    gpu_ = (DeviceValue<cl_device_type>(dev.device, CL_DEVICE_TYPE) & CL_DEVICE_TYPE_GPU) != 0;
    size_t max_wg = DeviceValue<size_t>(dev.device, CL_DEVICE_MAX_WORK_GROUP_SIZE);
    cl_ulong local = DeviceValue<cl_ulong>(dev.device, CL_DEVICE_LOCAL_MEM_SIZE);
    const size_t need_local = (3 * EVOREC_TILE + 3 * EVOREC_BLOCK) * sizeof(float);
    if (max_wg < EVOREC_BLOCK || local < need_local) {
      std::ostringstream m;
      m << "OpenCL: device " << name_ << " allows work-groups of " << max_wg << " and " << local
        << " bytes of local memory; the kernels need " << EVOREC_BLOCK << " and " << need_local;
      Fail(ExitCode::kUnavailable, m.str());
    }
    cl_int s = CL_SUCCESS;
    ctx_ = clCreateContext(nullptr, 1, &dev.device, nullptr, nullptr, &s);
    Check(s, "clCreateContext");
    queue_ = clCreateCommandQueue(ctx_, dev.device, 0, &s);
    Check(s, "clCreateCommandQueue");
    Build();
  }
  ~OpenClBackend() override {
    static_buf_.Reset();
    jobs_buf_.Reset();
    partial_buf_.Reset();
    result_buf_.Reset();
    for (cl_kernel k : {exact_, field_, reduce_, build_}) {
      if (k) clReleaseKernel(k);
    }
    if (program_) clReleaseProgram(program_);
    if (queue_) clReleaseCommandQueue(queue_);
    if (ctx_) clReleaseContext(ctx_);
  }
  std::string name() const override { return "opencl"; }
  bool on_gpu() const override { return gpu_; }
  std::string device() const override { return name_ + " (" + dev_.platform_name + ")"; }
  size_t DeviceBytes() const override { return static_buf_.bytes(); }

 protected:
  void Run(const std::vector<evorec_job>& jobs, const RunParams& p, std::vector<float>& fitness,
           std::vector<uint32_t>& inliers) override {
    Upload();
    BuildPendingFields();
    const int per_block = p.field ? EVOREC_FIELD_CHUNK : EVOREC_CHUNK;
    const int chunks = (p.max_query + per_block - 1) / per_block;
    size_t done = 0;
    while (done < jobs.size()) {
      size_t n = std::min(jobs.size() - done, batch_);
      if (!Scratch(n, chunks)) {
        ShrinkBatchAfterOom("OpenCL", name_, n, sizeof(evorec_job) + (chunks * EVOREC_PARTIAL + 2) * sizeof(float),
                            batch_);
        continue;
      }
      Check(clEnqueueWriteBuffer(queue_, jobs_buf_.get(), CL_FALSE, 0, n * sizeof(evorec_job), jobs.data() + done,
                                 0, nullptr, nullptr),
            "clEnqueueWriteBuffer");
      cl_kernel k = p.field ? field_ : exact_;
      cl_mem sb = static_buf_.get(), jb = jobs_buf_.get(), pb = partial_buf_.get(), rb = result_buf_.get();
      int a = 0;
      Arg(k, a++, sb);
      Arg(k, a++, jb);
      Arg(k, a++, pb);
      Arg(k, a++, chunks);
      Arg(k, a++, p.tau2);
      Arg(k, a++, p.visibility);
      for (int i = 0; i < 3; ++i) Arg(k, a++, p.viewpoint[i]);
      size_t global[2] = {n * EVOREC_BLOCK, static_cast<size_t>(chunks)}, local[2] = {EVOREC_BLOCK, 1};
      Launch(k, p.field ? "evorec_field" : "evorec_exact", 2, global, local);
      int njobs = static_cast<int>(n);
      a = 0;
      Arg(reduce_, a++, pb);
      Arg(reduce_, a++, chunks);
      Arg(reduce_, a++, njobs);
      Arg(reduce_, a++, p.empty_value);
      Arg(reduce_, a++, rb);
      size_t rg[1] = {(n + 63) / 64 * 64}, rl[1] = {64};
      Launch(reduce_, "evorec_reduce", 1, rg, rl);
      std::vector<float> out(2 * n);
      Check(clEnqueueReadBuffer(queue_, rb, CL_TRUE, 0, out.size() * sizeof(float), out.data(), 0, nullptr, nullptr),
            "clEnqueueReadBuffer");
      for (size_t i = 0; i < n; ++i) {
        fitness[done + i] = out[2 * i];
        inliers[done + i] = static_cast<uint32_t>(out[2 * i + 1]);
      }
      done += n;
    }
  }

  bool BuildOnDevice(const FieldInfo& info, int points) const override {
    if (field_build_ != FieldBuild::kAuto) return field_build_ == FieldBuild::kDevice;
    return gpu_ && static_cast<double>(info.bytes / 4) * points <= kDeviceBuildPairs;
  }

 private:
  // Brute-force pairs up to which a GPU builds a field itself (about 0.1 s on a large GPU).
  static constexpr double kDeviceBuildPairs = 4e11;

  void BuildPendingFields() {
    for (const Layout::PendingField& f : layout_.TakePendingFields()) {
      cl_mem sb = static_buf_.get();
      int a = 0;
      Arg(build_, a++, sb);
      Arg(build_, a++, static_cast<int>(f.points / 4));
      Arg(build_, a++, f.count);
      Arg(build_, a++, static_cast<int>(f.field));
      for (int i = 0; i < 3; ++i) Arg(build_, a++, f.info.dims[i]);
      for (int i = 0; i < 3; ++i) Arg(build_, a++, f.info.origin[i]);
      Arg(build_, a++, f.info.voxel);
      size_t total = f.info.bytes / 4;
      size_t global[1] = {(total + EVOREC_CHUNK - 1) / EVOREC_CHUNK * EVOREC_BLOCK}, local[1] = {EVOREC_BLOCK};
      Launch(build_, "evorec_field_build", 1, global, local);
    }
  }
  void Build() {
    const char* src = kOpenClSource;
    cl_int s = CL_SUCCESS;
    program_ = clCreateProgramWithSource(ctx_, 1, &src, nullptr, &s);
    Check(s, "clCreateProgramWithSource");
    const bool injected = FaultHit("opencl_build");
    // An injected failure builds a deliberately broken program, so the real log path runs.
    if (injected) {
      const char* broken = "__kernel void evorec_broken(void) { this is not OpenCL C; }";
      clReleaseProgram(program_);
      program_ = clCreateProgramWithSource(ctx_, 1, &broken, nullptr, &s);
      Check(s, "clCreateProgramWithSource");
    }
    s = clBuildProgram(program_, 1, &dev_.device, "-cl-std=CL1.2", nullptr, nullptr);
    if (s != CL_SUCCESS) {
      size_t n = 0;
      clGetProgramBuildInfo(program_, dev_.device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
      std::string build_log(n, '\0');
      clGetProgramBuildInfo(program_, dev_.device, CL_PROGRAM_BUILD_LOG, n, build_log.data(), nullptr);
      Fail(ExitCode::kSoftware, std::string("OpenCL: clBuildProgram failed (") + Status(s) + ") on " + name_ +
                                    (injected ? " [fault injected: opencl_build]" : "") + "; build log:\n" + build_log);
    }
    exact_ = MakeKernel("evorec_exact");
    field_ = MakeKernel("evorec_field");
    reduce_ = MakeKernel("evorec_reduce");
    build_ = MakeKernel("evorec_field_build");
    for (cl_kernel k : {exact_, field_, build_}) {
      size_t wg = 0;
      Check(clGetKernelWorkGroupInfo(k, dev_.device, CL_KERNEL_WORK_GROUP_SIZE, sizeof(wg), &wg, nullptr),
            "clGetKernelWorkGroupInfo");
      if (wg < EVOREC_BLOCK) {
        Fail(ExitCode::kUnavailable, "OpenCL: the fitness kernels need work-groups of " + std::to_string(EVOREC_BLOCK) +
                                         " on " + name_ + ", which allows only " + std::to_string(wg));
      }
    }
  }
  cl_kernel MakeKernel(const char* name) {
    cl_int s = CL_SUCCESS;
    cl_kernel k = clCreateKernel(program_, name, &s);
    Check(s, "clCreateKernel");
    return k;
  }
  template <typename T>
  void Arg(cl_kernel k, int i, const T& v) {
    Check(clSetKernelArg(k, static_cast<cl_uint>(i), sizeof(T), &v), "clSetKernelArg");
  }
  void Launch(cl_kernel k, const char* name, cl_uint dims, const size_t* global, const size_t* local) {
    cl_int s = FaultHit("kernel_launch") ? CL_OUT_OF_RESOURCES
                                         : clEnqueueNDRangeKernel(queue_, k, dims, nullptr, global, local, 0, nullptr,
                                                                  nullptr);
    if (s != CL_SUCCESS) {
      Fail(ExitCode::kSoftware, std::string("OpenCL: clEnqueueNDRangeKernel of kernel ") + name + " failed: " +
                                    Status(s) + " on " + name_);
    }
  }
  void Upload() {
    const std::vector<float>& data = layout_.data();
    size_t from = layout_.dirty_from();
    if (from >= data.size() && static_buf_.get()) return;
    size_t bytes = data.size() * sizeof(float);
    if (bytes > static_buf_.bytes() || !static_buf_.get()) {
      size_t want = std::min<size_t>(bytes + bytes / 2, max_alloc_);
      if (!static_buf_.Allocate(ctx_, want, max_alloc_) && !static_buf_.Allocate(ctx_, bytes, max_alloc_)) {
        std::ostringstream m;
        m << "OpenCL: cannot allocate " << bytes << " bytes on " << name_ << " for the clouds and fields (stage: upload; "
          << "largest allocation " << max_alloc_ << " bytes); hint: fewer references or a larger field voxel";
        Fail(ExitCode::kTempFail, m.str());
      }
      from = 0;
      layout_.MarkDeviceFieldsStale();
    }
    Check(clEnqueueWriteBuffer(queue_, static_buf_.get(), CL_TRUE, from * sizeof(float), (data.size() - from) * sizeof(float),
                               data.data() + from, 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
    layout_.MarkUploaded();
  }
  bool Scratch(size_t n, int chunks) {
    size_t jb = n * sizeof(evorec_job), pb = n * chunks * EVOREC_PARTIAL * sizeof(float), rb = 2 * n * sizeof(float);
    if (jobs_buf_.bytes() >= jb && partial_buf_.bytes() >= pb && result_buf_.bytes() >= rb && jobs_buf_.get() &&
        partial_buf_.get() && result_buf_.get()) {
      return true;
    }
    return jobs_buf_.Allocate(ctx_, jb, max_alloc_) && partial_buf_.Allocate(ctx_, pb, max_alloc_) &&
           result_buf_.Allocate(ctx_, rb, max_alloc_);
  }

  ClDevice dev_;
  std::string name_;
  size_t max_alloc_ = 0;
  size_t batch_ = size_t(1) << 20;
  cl_context ctx_ = nullptr;
  cl_command_queue queue_ = nullptr;
  cl_program program_ = nullptr;
  cl_kernel exact_ = nullptr, field_ = nullptr, reduce_ = nullptr, build_ = nullptr;
  bool gpu_ = false;
  Buffer static_buf_, jobs_buf_, partial_buf_, result_buf_;
};

}  // namespace

std::vector<DeviceInfo> ListOpenClDevices(std::string* why) {
  std::vector<DeviceInfo> out;
  for (const ClDevice& d : Enumerate(why)) {
    std::ostringstream detail;
    detail << d.platform_name << ", " << DeviceValue<cl_uint>(d.device, CL_DEVICE_MAX_COMPUTE_UNITS)
           << " compute units, " << (DeviceValue<cl_ulong>(d.device, CL_DEVICE_GLOBAL_MEM_SIZE) >> 20)
           << " MiB, max work-group " << DeviceValue<size_t>(d.device, CL_DEVICE_MAX_WORK_GROUP_SIZE) << ", "
           << DeviceString(d.device, CL_DRIVER_VERSION);
    out.push_back({"opencl", DeviceString(d.device, CL_DEVICE_NAME), detail.str()});
  }
  return out;
}

std::unique_ptr<Backend> CreateOpenClBackend(const BackendOptions& options) {
  std::string why;
  std::vector<ClDevice> devices = Enumerate(&why);
  if (devices.empty()) Fail(ExitCode::kUnavailable, "OpenCL backend unavailable: " + why);
  if (options.device_index < 0 || options.device_index >= static_cast<int>(devices.size())) {
    Fail(ExitCode::kUnavailable, "OpenCL: device index " + std::to_string(options.device_index) + " asked for, but " +
                                     std::to_string(devices.size()) + " device(s) found; see `evorec devices`");
  }
  return std::make_unique<OpenClBackend>(options, devices[options.device_index]);
}

}  // namespace evorec::fitness
