// CUDA runtime wrappers shared by the fitness backend and the device loop, the same shape as
// opencl.h: device enumeration, a context (the current device), a stream, typed device buffers,
// pinned host memory, 3-D field textures and captured graphs. Kernels are compiled ahead by nvcc
// (kernels_cuda/); each launcher returns its cudaError_t and Stream::CheckLaunch names the kernel.
// Every call's status is checked; a failure throws Error naming the call.
#pragma once
#include <cuda_runtime.h>

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace evorec::device::cuda {

/// "cudaErrorName (description)".
std::string ErrorText(cudaError_t e);
/// Throws Error(kSoftware) "CUDA: <call> failed: <error>" unless e is cudaSuccess.
void Check(cudaError_t e, const char* call);

/// One CUDA device: its ordinal and a line for `evorec devices`.
struct DeviceId {
  int index = 0;
  std::string name;
  std::string detail;  ///< sm_XY, SMs, memory, L2
};
/// Every device (the order `device_index` counts in); none, with `why`, when there is no device
/// or no usable driver (the error is cleared, so later calls do not see it).
std::vector<DeviceId> Enumerate(std::string* why);
/// The device count, or Error(kUnavailable) quoting the CUDA error (F2); `what` starts the line.
int CountOrFail(const std::string& what);

/// The device `index`, made current by MakeCurrent before each use from another thread.
class Context {
 public:
  explicit Context(int index);
  void MakeCurrent() const;
  int index() const { return index_; }
  const std::string& name() const { return name_; }
  /// Blocks of `threads` threads the device holds at once.
  int WaveBlocks(int threads) const { return multiprocessors_ * (threads_per_sm_ / threads); }
  /// "F of T bytes free" for out-of-memory messages.
  std::string FreeMemory() const;

 private:
  int index_ = 0;
  std::string name_;
  int multiprocessors_ = 0, threads_per_sm_ = 0;
};

/// A non-blocking stream on the context's device.
class Stream {
 public:
  explicit Stream(const Context& context);
  ~Stream();
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  cudaStream_t get() const { return stream_; }
  const Context& context() const { return context_; }
  void CopyAsync(void* dst, const void* src, size_t bytes, cudaMemcpyKind kind, const char* what);
  void MemsetAsync(void* dst, int value, size_t bytes);
  /// Waits for the stream; a failure is reported as `what` failing (a kernel's sticky error).
  void Synchronize(const char* what);
  /// Throws Error(kSoftware) "CUDA: kernel <kernel> failed on <device>: <error>" unless e is
  /// cudaSuccess (F3).
  void CheckLaunch(cudaError_t e, const char* kernel) const;

 private:
  const Context& context_;
  cudaStream_t stream_ = nullptr;
};

/// Raw device memory; false when out of memory (the error is cleared), other failures throw.
bool TryMalloc(void** ptr, size_t bytes);
[[noreturn]] void FailAllocation(const Context& context, size_t bytes, const std::string& what,
                                 const std::string& hint);

/// An owned device allocation of `size()` elements of T.
template <typename T>
class Buffer {
 public:
  Buffer() = default;
  ~Buffer() { Reset(); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  void Reset() {
    if (ptr_) cudaFree(ptr_);
    ptr_ = nullptr;
    size_ = 0;
  }
  /// Allocates `count` elements (contents undefined); false when the device is out of memory.
  bool TryAllocate(size_t count) {
    Reset();
    void* p = nullptr;
    if (!TryMalloc(&p, count * sizeof(T))) return false;
    ptr_ = static_cast<T*>(p);
    size_ = count;
    return true;
  }
  /// TryAllocate, or Error(kTempFail) "cannot allocate N bytes for <what> on <device>" + hint.
  void Allocate(const Context& c, size_t count, const std::string& what, const std::string& hint) {
    if (!TryAllocate(count)) FailAllocation(c, count * sizeof(T), what, hint);
  }
  /// Ensures room for `count` elements (reallocating, contents lost); true when it moved.
  bool Grow(const Context& c, size_t count, const std::string& what, const std::string& hint) {
    if (ptr_ && size_ >= count) return false;
    Allocate(c, count, what, hint);
    return true;
  }
  T* get() const { return ptr_; }
  size_t size() const { return size_; }
  size_t bytes() const { return size_ * sizeof(T); }

 private:
  T* ptr_ = nullptr;
  size_t size_ = 0;
};

/// Pinned host memory, grown on demand (contents lost when it grows).
template <typename T>
class HostBuffer {
 public:
  HostBuffer() = default;
  ~HostBuffer() {
    if (ptr_) cudaFreeHost(ptr_);
  }
  HostBuffer(const HostBuffer&) = delete;
  HostBuffer& operator=(const HostBuffer&) = delete;
  /// At least `count` elements; true in `moved` when the pointer changed.
  T* Reserve(size_t count, bool* moved = nullptr) {
    if (moved) *moved = false;
    if (ptr_ && size_ >= count) return ptr_;
    if (ptr_) cudaFreeHost(ptr_);
    ptr_ = nullptr;
    size_ = 0;
    void* p = nullptr;
    Check(cudaMallocHost(&p, count * sizeof(T) < 256 ? 256 : count * sizeof(T)), "cudaMallocHost");
    ptr_ = static_cast<T*>(p);
    size_ = count;
    if (moved) *moved = true;
    return ptr_;
  }
  T* data() const { return ptr_; }

 private:
  T* ptr_ = nullptr;
  size_t size_ = 0;
};

/// A 3-D texture over a cudaArray, as every texture lookup of evorec expects
/// (kernels_cuda/tex_sample.cuh): clamped addressing, hardware trilinear filtering, element-type
/// reads, unnormalized coordinates.
class Texture3D {
 public:
  Texture3D() = default;
  ~Texture3D() { Reset(); }
  Texture3D(Texture3D&& o) noexcept { *this = std::move(o); }
  Texture3D& operator=(Texture3D&& o) noexcept;
  void Reset();
  /// Allocates nx x ny x nz texels of `format`; false when out of memory or an extent the
  /// device's textures cannot hold (the error is cleared).
  bool TryAllocate(const cudaChannelFormatDesc& format, int nx, int ny, int nz);
  /// Copies the texels (x fastest, `texel` bytes each) from `src`, host or device memory as
  /// `kind` says, on `stream`, and makes the texture object.
  void Fill(const void* src, size_t texel, cudaMemcpyKind kind, Stream& stream);
  cudaTextureObject_t get() const { return tex_; }
  size_t bytes() const { return bytes_; }

 private:
  cudaArray_t array_ = nullptr;
  cudaTextureObject_t tex_ = 0;
  int dims_[3] = {0, 0, 0};
  size_t bytes_ = 0;
};

/// A stream's work captured once and replayed.
class Graph {
 public:
  Graph() = default;
  ~Graph() { Reset(); }
  Graph(const Graph&) = delete;
  Graph& operator=(const Graph&) = delete;
  void Reset();
  bool ready() const { return exec_ != nullptr; }
  /// Captures what `enqueue` puts on `stream` (an exception ends the capture and propagates).
  void Capture(Stream& stream, const std::function<void()>& enqueue);
  void Launch(Stream& stream);

 private:
  cudaGraphExec_t exec_ = nullptr;
};

}  // namespace evorec::device::cuda
