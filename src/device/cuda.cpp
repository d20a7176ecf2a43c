// The CUDA runtime wrappers: every call checked and named; out-of-memory reported as such (the
// sticky-free error cleared) so callers can retry smaller (bad-inputs.md F1-F3).
#include "device/cuda.h"

#include <sstream>
#include <utility>

#include "core/error.h"

namespace evorec::device::cuda {

std::string ErrorText(cudaError_t e) {
  return std::string(cudaGetErrorName(e)) + " (" + cudaGetErrorString(e) + ")";
}

void Check(cudaError_t e, const char* call) {
  if (e != cudaSuccess)
    Fail(ExitCode::kSoftware, std::string("CUDA: ") + call + " failed: " + ErrorText(e));
}

std::vector<DeviceId> Enumerate(std::string* why) {
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0) {
    if (why)
      *why = e != cudaSuccess ? std::string("cudaGetDeviceCount: ") + cudaGetErrorString(e)
                              : "no CUDA device";
    cudaGetLastError();
    return {};
  }
  std::vector<DeviceId> out;
  for (int i = 0; i < count; ++i) {
    cudaDeviceProp p{};
    Check(cudaGetDeviceProperties(&p, i), "cudaGetDeviceProperties");
    std::ostringstream d;
    d << "sm_" << p.major << p.minor << ", " << p.multiProcessorCount << " SMs, "
      << (p.totalGlobalMem >> 20) << " MiB, L2 " << (p.l2CacheSize >> 20) << " MiB";
    out.push_back({i, p.name, d.str()});
  }
  return out;
}

int CountOrFail(const std::string& what) {
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess) {
    cudaGetLastError();
    Fail(ExitCode::kUnavailable, what + ": cudaGetDeviceCount failed: " + ErrorText(e));
  }
  return count;
}

Context::Context(int index) : index_(index) {
  MakeCurrent();
  cudaDeviceProp prop{};
  Check(cudaGetDeviceProperties(&prop, index), "cudaGetDeviceProperties");
  name_ = prop.name;
  multiprocessors_ = prop.multiProcessorCount;
  threads_per_sm_ = prop.maxThreadsPerMultiProcessor;
}

void Context::MakeCurrent() const { Check(cudaSetDevice(index_), "cudaSetDevice"); }

std::string Context::FreeMemory() const {
  size_t free_b = 0, total_b = 0;
  if (cudaMemGetInfo(&free_b, &total_b) != cudaSuccess) {
    cudaGetLastError();
    return "free memory unknown";
  }
  return std::to_string(free_b) + " of " + std::to_string(total_b) + " bytes free";
}

Stream::Stream(const Context& context) : context_(context) {
  context.MakeCurrent();
  Check(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking), "cudaStreamCreateWithFlags");
}

Stream::~Stream() {
  if (stream_) cudaStreamDestroy(stream_);
}

void Stream::CopyAsync(void* dst, const void* src, size_t bytes, cudaMemcpyKind kind,
                       const char* what) {
  if (bytes) Check(cudaMemcpyAsync(dst, src, bytes, kind, stream_), what);
}

void Stream::MemsetAsync(void* dst, int value, size_t bytes) {
  if (bytes) Check(cudaMemsetAsync(dst, value, bytes, stream_), "cudaMemsetAsync");
}

void Stream::Synchronize(const char* what) {
  const cudaError_t e = cudaStreamSynchronize(stream_);
  if (e != cudaSuccess) CheckLaunch(e, what);
}

void Stream::CheckLaunch(cudaError_t e, const char* kernel) const {
  if (e != cudaSuccess) {
    Fail(ExitCode::kSoftware, std::string("CUDA: kernel ") + kernel + " failed on " +
                                  context_.name() + ": " + ErrorText(e));
  }
}

bool TryMalloc(void** ptr, size_t bytes) {
  *ptr = nullptr;
  const cudaError_t e = cudaMalloc(ptr, bytes < 256 ? 256 : bytes);
  if (e == cudaErrorMemoryAllocation) {
    cudaGetLastError();  // not sticky: clear it so the next call does not report it
    *ptr = nullptr;
    return false;
  }
  Check(e, "cudaMalloc");
  return true;
}

void FailAllocation(const Context& context, size_t bytes, const std::string& what,
                    const std::string& hint) {
  std::ostringstream m;
  m << "CUDA: cannot allocate " << bytes << " bytes for " << what << " on " << context.name()
    << " (" << context.FreeMemory() << ")";
  if (!hint.empty()) m << "; hint: " << hint;
  Fail(ExitCode::kTempFail, m.str());
}

Texture3D& Texture3D::operator=(Texture3D&& o) noexcept {
  if (this != &o) {
    Reset();
    std::swap(array_, o.array_);
    std::swap(tex_, o.tex_);
    std::swap(dims_, o.dims_);
    std::swap(bytes_, o.bytes_);
  }
  return *this;
}

void Texture3D::Reset() {
  if (tex_) cudaDestroyTextureObject(tex_);
  if (array_) cudaFreeArray(array_);
  tex_ = 0;
  array_ = nullptr;
  bytes_ = 0;
}

bool Texture3D::TryAllocate(const cudaChannelFormatDesc& format, int nx, int ny, int nz) {
  Reset();
  const cudaError_t e = cudaMalloc3DArray(&array_, &format, make_cudaExtent(nx, ny, nz));
  if (e != cudaSuccess) {
    cudaGetLastError();  // out of memory, or an extent too large for 3-D textures
    array_ = nullptr;
    return false;
  }
  dims_[0] = nx;
  dims_[1] = ny;
  dims_[2] = nz;
  bytes_ = size_t(nx) * ny * nz * ((format.x + format.y + format.z + format.w) / 8);
  return true;
}

void Texture3D::Fill(const void* src, size_t texel, cudaMemcpyKind kind, Stream& stream) {
  cudaMemcpy3DParms copy{};
  copy.srcPtr = make_cudaPitchedPtr(const_cast<void*>(src), dims_[0] * texel, dims_[0], dims_[1]);
  copy.dstArray = array_;
  copy.extent = make_cudaExtent(dims_[0], dims_[1], dims_[2]);
  copy.kind = kind;
  Check(cudaMemcpy3DAsync(&copy, stream.get()), "cudaMemcpy3DAsync (field texture)");
  cudaResourceDesc res{};
  res.resType = cudaResourceTypeArray;
  res.res.array.array = array_;
  cudaTextureDesc td{};
  td.addressMode[0] = td.addressMode[1] = td.addressMode[2] = cudaAddressModeClamp;
  td.filterMode = cudaFilterModeLinear;
  td.readMode = cudaReadModeElementType;
  if (tex_) cudaDestroyTextureObject(tex_);
  tex_ = 0;
  Check(cudaCreateTextureObject(&tex_, &res, &td, nullptr), "cudaCreateTextureObject");
}

void Graph::Reset() {
  if (exec_) cudaGraphExecDestroy(exec_);
  exec_ = nullptr;
}

void Graph::Capture(Stream& stream, const std::function<void()>& enqueue) {
  Reset();
  cudaGraph_t graph = nullptr;
  Check(cudaStreamBeginCapture(stream.get(), cudaStreamCaptureModeThreadLocal),
        "cudaStreamBeginCapture");
  try {
    enqueue();
  } catch (...) {
    cudaStreamEndCapture(stream.get(), &graph);
    if (graph) cudaGraphDestroy(graph);
    throw;
  }
  Check(cudaStreamEndCapture(stream.get(), &graph), "cudaStreamEndCapture");
  const cudaError_t e = cudaGraphInstantiate(&exec_, graph, 0);
  cudaGraphDestroy(graph);
  if (e != cudaSuccess) exec_ = nullptr;
  Check(e, "cudaGraphInstantiate");
}

void Graph::Launch(Stream& stream) {
  Check(cudaGraphLaunch(exec_, stream.get()), "cudaGraphLaunch");
}

}  // namespace evorec::device::cuda
