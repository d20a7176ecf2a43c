// The OpenCL wrappers: every status checked and named, build logs kept, out-of-memory reported
// as such so callers can retry smaller (bad-inputs.md F1, F3-F6).
#include "device/opencl.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"

namespace evorec::device::cl {

std::string StatusName(cl_int s) {
  switch (s) {
    case CL_DEVICE_NOT_FOUND:
      return "CL_DEVICE_NOT_FOUND";
    case CL_MEM_OBJECT_ALLOCATION_FAILURE:
      return "CL_MEM_OBJECT_ALLOCATION_FAILURE";
    case CL_OUT_OF_RESOURCES:
      return "CL_OUT_OF_RESOURCES";
    case CL_OUT_OF_HOST_MEMORY:
      return "CL_OUT_OF_HOST_MEMORY";
    case CL_BUILD_PROGRAM_FAILURE:
      return "CL_BUILD_PROGRAM_FAILURE";
    case CL_INVALID_VALUE:
      return "CL_INVALID_VALUE";
    case CL_INVALID_BUFFER_SIZE:
      return "CL_INVALID_BUFFER_SIZE";
    case CL_INVALID_WORK_GROUP_SIZE:
      return "CL_INVALID_WORK_GROUP_SIZE";
    case CL_INVALID_KERNEL_ARGS:
      return "CL_INVALID_KERNEL_ARGS";
    case CL_INVALID_KERNEL_NAME:
      return "CL_INVALID_KERNEL_NAME";
    case CL_INVALID_MEM_OBJECT:
      return "CL_INVALID_MEM_OBJECT";
    case -1001:
      return "CL_PLATFORM_NOT_FOUND_KHR (no ICD found)";
    default:
      return "status " + std::to_string(s);
  }
}

void Check(cl_int s, const char* call) {
  if (s != CL_SUCCESS)
    Fail(ExitCode::kSoftware, std::string("OpenCL: ") + call + " failed: " + StatusName(s));
}

bool IsOutOfMemory(cl_int s) {
  return s == CL_MEM_OBJECT_ALLOCATION_FAILURE || s == CL_OUT_OF_RESOURCES ||
         s == CL_OUT_OF_HOST_MEMORY || s == CL_INVALID_BUFFER_SIZE;
}

std::string DeviceString(cl_device_id d, cl_device_info what) {
  size_t n = 0;
  Check(clGetDeviceInfo(d, what, 0, nullptr, &n), "clGetDeviceInfo");
  std::string s(n, '\0');
  Check(clGetDeviceInfo(d, what, n, s.data(), nullptr), "clGetDeviceInfo");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

namespace {
std::string PlatformName(cl_platform_id p) {
  size_t n = 0;
  Check(clGetPlatformInfo(p, CL_PLATFORM_NAME, 0, nullptr, &n), "clGetPlatformInfo");
  std::string name(n, '\0');
  Check(clGetPlatformInfo(p, CL_PLATFORM_NAME, n, name.data(), nullptr), "clGetPlatformInfo");
  while (!name.empty() && name.back() == '\0') name.pop_back();
  return name;
}
}  // namespace

std::vector<DeviceId> Enumerate(std::string* why) {
  cl_uint np = 0;
  cl_int s = clGetPlatformIDs(0, nullptr, &np);
  if (s != CL_SUCCESS || np == 0) {
    if (why)
      *why = s == CL_SUCCESS ? "no OpenCL platform" : "clGetPlatformIDs failed: " + StatusName(s);
    return {};
  }
  std::vector<cl_platform_id> platforms(np);
  Check(clGetPlatformIDs(np, platforms.data(), nullptr), "clGetPlatformIDs");
  std::vector<DeviceId> out;
  for (cl_platform_id p : platforms) {
    cl_uint nd = 0;
    // A platform without devices answers CL_DEVICE_NOT_FOUND: skipped, not an error.
    if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &nd) != CL_SUCCESS || nd == 0) continue;
    std::vector<cl_device_id> devices(nd);
    Check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, nd, devices.data(), nullptr), "clGetDeviceIDs");
    const std::string name = PlatformName(p);
    for (cl_device_id d : devices) out.push_back({p, d, name});
  }
  if (out.empty() && why) *why = "OpenCL platforms found but no device";
  return out;
}

std::string Describe(const DeviceId& d) {
  std::ostringstream detail;
  detail << d.platform_name << ", " << DeviceValue<cl_uint>(d.id, CL_DEVICE_MAX_COMPUTE_UNITS)
         << " compute units, " << (DeviceValue<cl_ulong>(d.id, CL_DEVICE_GLOBAL_MEM_SIZE) >> 20)
         << " MiB, max work-group " << DeviceValue<size_t>(d.id, CL_DEVICE_MAX_WORK_GROUP_SIZE)
         << ", " << DeviceString(d.id, CL_DRIVER_VERSION);
  return detail.str();
}

Context::Context(const DeviceId& device) : device_(device) {
  name_ = DeviceString(device.id, CL_DEVICE_NAME);
  const cl_device_type type = DeviceValue<cl_device_type>(device.id, CL_DEVICE_TYPE);
  gpu_ = (type & CL_DEVICE_TYPE_GPU) != 0;
  cpu_ = (type & CL_DEVICE_TYPE_CPU) != 0;
  fp64_ = DeviceString(device.id, CL_DEVICE_EXTENSIONS).find("cl_khr_fp64") != std::string::npos;
  max_alloc_ = DeviceValue<cl_ulong>(device.id, CL_DEVICE_MAX_MEM_ALLOC_SIZE);
  max_work_group_ = DeviceValue<size_t>(device.id, CL_DEVICE_MAX_WORK_GROUP_SIZE);
  local_memory_ = DeviceValue<cl_ulong>(device.id, CL_DEVICE_LOCAL_MEM_SIZE);
  cl_int s = CL_SUCCESS;
  ctx_ = clCreateContext(nullptr, 1, &device_.id, nullptr, nullptr, &s);
  Check(s, "clCreateContext");
}

Context::~Context() {
  if (ctx_) clReleaseContext(ctx_);
}

Queue::Queue(const Context& context) : context_(context) {
  cl_int s = CL_SUCCESS;
  queue_ = clCreateCommandQueue(context.get(), context.device(), 0, &s);
  Check(s, "clCreateCommandQueue");
}

Queue::~Queue() {
  if (queue_) {
    clFinish(queue_);
    clReleaseCommandQueue(queue_);
  }
}

void Queue::Write(cl_mem dst, size_t offset, size_t bytes, const void* src, bool blocking) {
  Check(clEnqueueWriteBuffer(queue_, dst, blocking ? CL_TRUE : CL_FALSE, offset, bytes, src, 0,
                             nullptr, nullptr),
        "clEnqueueWriteBuffer");
}

void Queue::Read(cl_mem src, size_t offset, size_t bytes, void* dst) {
  Check(clEnqueueReadBuffer(queue_, src, CL_TRUE, offset, bytes, dst, 0, nullptr, nullptr),
        "clEnqueueReadBuffer");
}

void Queue::Fill(cl_mem dst, int value, size_t bytes) {
  Check(clEnqueueFillBuffer(queue_, dst, &value, sizeof(value), 0, bytes, 0, nullptr, nullptr),
        "clEnqueueFillBuffer");
}

void Queue::Launch(const Kernel& kernel, cl_uint dims, const size_t* global, const size_t* local,
                   bool injected) {
  const cl_int s = injected ? CL_OUT_OF_RESOURCES
                            : clEnqueueNDRangeKernel(queue_, kernel.get(), dims, nullptr, global,
                                                     local, 0, nullptr, nullptr);
  if (s != CL_SUCCESS) {
    Fail(ExitCode::kSoftware, "OpenCL: clEnqueueNDRangeKernel of kernel " + kernel.name() +
                                  " failed: " + StatusName(s) + " on " + context_.name() +
                                  (injected ? " [fault injected: kernel_launch]" : ""));
  }
}

void Queue::Finish() { Check(clFinish(queue_), "clFinish"); }

bool AllocateMem(const Context& context, size_t bytes, cl_mem_flags flags, cl_mem* mem) {
  *mem = nullptr;
  if (bytes > context.max_alloc()) return false;
  cl_int s = CL_SUCCESS;
  cl_mem m = clCreateBuffer(context.get(), flags, std::max<size_t>(bytes, 64), nullptr, &s);
  if (IsOutOfMemory(s)) return false;
  Check(s, "clCreateBuffer");
  *mem = m;
  return true;
}

void FailAllocation(const Context& context, size_t bytes, const std::string& what,
                    const std::string& hint) {
  std::ostringstream m;
  m << "OpenCL: cannot allocate " << bytes << " bytes for " << what << " on " << context.name()
    << " (largest allocation " << context.max_alloc() << " bytes)";
  if (!hint.empty()) m << "; hint: " << hint;
  Fail(ExitCode::kTempFail, m.str());
}

Program::Program(const Context& context, const std::vector<const char*>& sources,
                 const char* options, const std::string& what, bool inject)
    : context_(context) {
  static const char* kBroken = "__kernel void evorec_broken(void) { this is not OpenCL C; }";
  std::vector<const char*> parts = inject ? std::vector<const char*>{kBroken} : sources;
  cl_int s = CL_SUCCESS;
  program_ = clCreateProgramWithSource(context.get(), static_cast<cl_uint>(parts.size()),
                                       parts.data(), nullptr, &s);
  Check(s, "clCreateProgramWithSource");
  const cl_device_id device = context.device();
  s = clBuildProgram(program_, 1, &device, options, nullptr, nullptr);
  if (s == CL_SUCCESS) return;
  size_t n = 0;
  std::string log = "(no build log: clGetProgramBuildInfo failed)";
  if (clGetProgramBuildInfo(program_, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n) == CL_SUCCESS) {
    log.assign(n, '\0');
    if (clGetProgramBuildInfo(program_, device, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr) !=
        CL_SUCCESS)
      log = "(no build log: clGetProgramBuildInfo failed)";
  }
  clReleaseProgram(program_);
  program_ = nullptr;
  Fail(ExitCode::kSoftware, "OpenCL: clBuildProgram of " + what + " failed (" + StatusName(s) +
                                ") on " + context.name() +
                                (inject ? " [fault injected: opencl_build]" : "") +
                                "; build log:\n" + log);
}

Program::~Program() {
  if (program_) clReleaseProgram(program_);
}

Kernel::Kernel(const Program& program, const char* name) : program_(program), name_(name) {
  cl_int s = CL_SUCCESS;
  kernel_ = clCreateKernel(program.get(), name, &s);
  if (s != CL_SUCCESS)
    Fail(ExitCode::kSoftware, "OpenCL: clCreateKernel(" + name_ + ") failed: " + StatusName(s));
}

Kernel::~Kernel() {
  if (kernel_) clReleaseKernel(kernel_);
}

size_t Kernel::MaxWorkGroup() const {
  size_t wg = 0;
  Check(clGetKernelWorkGroupInfo(kernel_, program_.context().device(), CL_KERNEL_WORK_GROUP_SIZE,
                                 sizeof(wg), &wg, nullptr),
        "clGetKernelWorkGroupInfo");
  return wg;
}

}  // namespace evorec::device::cl
