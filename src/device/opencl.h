// OpenCL wrappers shared by the fitness backend and the device loop: device enumeration, a
// context on one device, an in-order queue, typed and pinned buffers, programs and kernels. Every
// call's status is checked; a failure throws Error naming the call (cuda.h has the same shape).
#pragma once
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <cstddef>
#include <string>
#include <vector>

namespace evorec::device::cl {

/// CL_OUT_OF_RESOURCES etc.; "status N" for codes without a name here.
std::string StatusName(cl_int status);
/// Throws Error(kSoftware) "OpenCL: <call> failed: <status>" unless status is CL_SUCCESS.
void Check(cl_int status, const char* call);
/// The statuses a failed allocation reports.
bool IsOutOfMemory(cl_int status);

/// One device of one platform.
struct DeviceId {
  cl_platform_id platform = nullptr;
  cl_device_id id = nullptr;
  std::string platform_name;
};
/// Every device of every platform, in platform order (the order `device_index` counts in); `why`
/// receives the reason when there is none.
std::vector<DeviceId> Enumerate(std::string* why);
std::string DeviceString(cl_device_id device, cl_device_info what);
template <typename T>
T DeviceValue(cl_device_id device, cl_device_info what) {
  T v{};
  Check(clGetDeviceInfo(device, what, sizeof(T), &v, nullptr), "clGetDeviceInfo");
  return v;
}
/// Platform, compute units, memory, work-group limit and driver: one line for `evorec devices`.
std::string Describe(const DeviceId& device);

/// A context on one device, with the limits the kernels check up front (F6).
class Context {
 public:
  explicit Context(const DeviceId& device);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  cl_context get() const { return ctx_; }
  cl_device_id device() const { return device_.id; }
  const std::string& name() const { return name_; }  ///< CL_DEVICE_NAME
  const std::string& platform() const { return device_.platform_name; }
  bool gpu() const { return gpu_; }
  bool cpu() const { return cpu_; }
  bool fp64() const { return fp64_; }              ///< cl_khr_fp64
  size_t max_alloc() const { return max_alloc_; }  ///< CL_DEVICE_MAX_MEM_ALLOC_SIZE
  size_t max_work_group() const { return max_work_group_; }
  size_t local_memory() const { return local_memory_; }

 private:
  DeviceId device_;
  cl_context ctx_ = nullptr;
  std::string name_;
  bool gpu_ = false, cpu_ = false, fp64_ = false;
  size_t max_alloc_ = 0, max_work_group_ = 0, local_memory_ = 0;
};

class Kernel;

/// An in-order command queue; transfers of `bytes` at byte `offset`, blocking unless said.
class Queue {
 public:
  explicit Queue(const Context& context);
  ~Queue();
  Queue(const Queue&) = delete;
  Queue& operator=(const Queue&) = delete;
  cl_command_queue get() const { return queue_; }
  const Context& context() const { return context_; }
  void Write(cl_mem dst, size_t offset, size_t bytes, const void* src, bool blocking = true);
  void Read(cl_mem src, size_t offset, size_t bytes, void* dst);
  void Fill(cl_mem dst, int value, size_t bytes);
  /// Enqueues `kernel` over `global` work-items in groups of `local` (dims 1 or 2); a failure
  /// (or `injected`, a test fault) throws Error(kSoftware) naming the kernel and the device.
  void Launch(const Kernel& kernel, cl_uint dims, const size_t* global, const size_t* local,
              bool injected = false);
  void Launch(const Kernel& kernel, size_t global, size_t local) {
    Launch(kernel, 1, &global, &local);
  }
  void Finish();

 private:
  const Context& context_;
  cl_command_queue queue_ = nullptr;
};

/// An owned device buffer of `size()` elements of T.
template <typename T>
class Buffer {
 public:
  Buffer() = default;
  ~Buffer() { Reset(); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  void Reset();
  /// Allocates `count` elements (contents undefined); false when the device is out of memory or
  /// the request exceeds its largest allocation. Other failures throw.
  bool TryAllocate(const Context& context, size_t count);
  /// TryAllocate, or Error(kTempFail) "cannot allocate N bytes for <what> on <device>" + hint.
  void Allocate(const Context& context, size_t count, const std::string& what,
                const std::string& hint);
  /// Ensures room for `count` elements (reallocating, contents lost, when smaller); true when
  /// it reallocated.
  bool Grow(const Context& context, size_t count, const std::string& what, const std::string& hint);
  void Write(Queue& q, const T* src, size_t count, size_t offset = 0, bool blocking = true) {
    if (count) q.Write(mem_, offset * sizeof(T), count * sizeof(T), src, blocking);
  }
  void Read(Queue& q, T* dst, size_t count, size_t offset = 0) const {
    if (count) q.Read(mem_, offset * sizeof(T), count * sizeof(T), dst);
  }
  cl_mem get() const { return mem_; }
  size_t size() const { return size_; }
  size_t bytes() const { return size_ * sizeof(T); }
  explicit operator bool() const { return mem_ != nullptr; }

 private:
  cl_mem mem_ = nullptr;
  size_t size_ = 0;
};

/// Host memory the driver can transfer from without a staging copy (CL_MEM_ALLOC_HOST_PTR,
/// mapped once), grown on demand.
template <typename T>
class HostBuffer {
 public:
  HostBuffer() = default;
  ~HostBuffer() { Reset(); }
  HostBuffer(const HostBuffer&) = delete;
  HostBuffer& operator=(const HostBuffer&) = delete;
  void Reset();
  /// At least `count` elements (contents lost when it grows).
  T* Reserve(Queue& q, size_t count);
  T* data() const { return ptr_; }

 private:
  cl_mem mem_ = nullptr;
  cl_command_queue queue_ = nullptr;
  T* ptr_ = nullptr;
  size_t size_ = 0;
};

/// A program built from `sources` (concatenated in order) for the context's device; a build
/// failure throws Error(kSoftware) with the build log. `what` names it in messages; `inject`
/// (a test fault) builds a deliberately broken source instead, so the real log path runs.
class Program {
 public:
  Program(const Context& context, const std::vector<const char*>& sources, const char* options,
          const std::string& what, bool inject = false);
  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  cl_program get() const { return program_; }
  const Context& context() const { return context_; }

 private:
  const Context& context_;
  cl_program program_ = nullptr;
};

/// One kernel of a program, its arguments set by index.
class Kernel {
 public:
  Kernel(const Program& program, const char* name);
  ~Kernel();
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;
  template <typename T>
  Kernel& Arg(int index, const T& value) {
    Check(clSetKernelArg(kernel_, static_cast<cl_uint>(index), sizeof(T), &value),
          "clSetKernelArg");
    return *this;
  }
  template <typename T>
  Kernel& Arg(int index, const Buffer<T>& buffer) {
    return Arg(index, buffer.get());
  }
  /// Sets arguments from index `first` on, in order; returns the next index.
  template <typename... A>
  int Args(int first, const A&... values) {
    (Arg(first++, values), ...);
    return first;
  }
  /// CL_KERNEL_WORK_GROUP_SIZE on the program's device.
  size_t MaxWorkGroup() const;
  cl_kernel get() const { return kernel_; }
  const std::string& name() const { return name_; }

 private:
  const Program& program_;
  cl_kernel kernel_ = nullptr;
  std::string name_;
};

// ---- templates ----

bool AllocateMem(const Context& context, size_t bytes, cl_mem_flags flags, cl_mem* mem);
[[noreturn]] void FailAllocation(const Context& context, size_t bytes, const std::string& what,
                                 const std::string& hint);

template <typename T>
void Buffer<T>::Reset() {
  if (mem_) clReleaseMemObject(mem_);
  mem_ = nullptr;
  size_ = 0;
}

template <typename T>
bool Buffer<T>::TryAllocate(const Context& context, size_t count) {
  Reset();
  if (!AllocateMem(context, count * sizeof(T), CL_MEM_READ_WRITE, &mem_)) return false;
  size_ = count;
  return true;
}

template <typename T>
void Buffer<T>::Allocate(const Context& context, size_t count, const std::string& what,
                         const std::string& hint) {
  if (!TryAllocate(context, count)) FailAllocation(context, count * sizeof(T), what, hint);
}

template <typename T>
bool Buffer<T>::Grow(const Context& context, size_t count, const std::string& what,
                     const std::string& hint) {
  if (mem_ && size_ >= count) return false;
  Allocate(context, count, what, hint);
  return true;
}

template <typename T>
void HostBuffer<T>::Reset() {
  if (ptr_) clEnqueueUnmapMemObject(queue_, mem_, ptr_, 0, nullptr, nullptr);
  if (queue_) clFinish(queue_);
  if (mem_) clReleaseMemObject(mem_);
  mem_ = nullptr;
  ptr_ = nullptr;
  size_ = 0;
}

template <typename T>
T* HostBuffer<T>::Reserve(Queue& q, size_t count) {
  if (ptr_ && size_ >= count) return ptr_;
  Reset();
  const size_t bytes = count * sizeof(T);
  if (!AllocateMem(q.context(), bytes, CL_MEM_READ_WRITE | CL_MEM_ALLOC_HOST_PTR, &mem_)) {
    FailAllocation(q.context(), bytes, "pinned host memory", "smaller batches");
  }
  cl_int s = CL_SUCCESS;
  void* p = clEnqueueMapBuffer(q.get(), mem_, CL_TRUE, CL_MAP_READ | CL_MAP_WRITE, 0,
                               bytes < 4 ? 4 : bytes, 0, nullptr, nullptr, &s);
  Check(s, "clEnqueueMapBuffer");
  queue_ = q.get();
  ptr_ = static_cast<T*>(p);
  size_ = count;
  return ptr_;
}

}  // namespace evorec::device::cl
