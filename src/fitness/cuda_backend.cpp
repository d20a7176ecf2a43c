// CUDA backend: the packed clouds and fields in one device buffer, jobs and results through
// pinned host memory on one stream; every runtime call is checked and named in the error.
#include <cuda_runtime.h>

#include <algorithm>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/fault.h"
#include "core/log.h"
#include "fitness/backend_base.h"
#include "fitness/backends.h"
#include "field_texture.h"
#include "launch.h"

namespace evorec::fitness {
namespace {

void Check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) {
    Fail(ExitCode::kSoftware, std::string("CUDA: ") + what + " failed: " + cudaGetErrorName(e) + " (" +
                                  cudaGetErrorString(e) + ")");
  }
}

/// An owned device allocation.
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  ~DeviceBuffer() { Reset(); }
  void Reset() {
    if (ptr_) cudaFree(ptr_);
    ptr_ = nullptr;
    bytes_ = 0;
  }
  /// False when the device is out of memory (or the fault site fires); other errors throw.
  bool Allocate(size_t bytes) {
    Reset();
    if (FaultHit("device_alloc")) return false;
    cudaError_t e = cudaMalloc(&ptr_, std::max<size_t>(bytes, 4));
    if (e == cudaErrorMemoryAllocation) {
      cudaGetLastError();  // clear the sticky-free error so later calls do not report it
      ptr_ = nullptr;
      return false;
    }
    Check(e, "cudaMalloc");
    bytes_ = bytes;
    return true;
  }
  template <typename T>
  T* as() const { return static_cast<T*>(ptr_); }
  size_t bytes() const { return bytes_; }

 private:
  void* ptr_ = nullptr;
  size_t bytes_ = 0;
};

/// Pinned host memory, grown on demand.
class PinnedBuffer {
 public:
  ~PinnedBuffer() {
    if (ptr_) cudaFreeHost(ptr_);
  }
  void* Reserve(size_t bytes) {
    if (bytes > bytes_) {
      if (ptr_) cudaFreeHost(ptr_);
      ptr_ = nullptr;
      Check(cudaMallocHost(&ptr_, bytes), "cudaMallocHost");
      bytes_ = bytes;
    }
    return ptr_;
  }

 private:
  void* ptr_ = nullptr;
  size_t bytes_ = 0;
};

class CudaBackend final : public BackendBase {
 public:
  explicit CudaBackend(const BackendOptions& options)
      : BackendBase(options), device_(options.device_index), texture_(options.texture) {
    Check(cudaSetDevice(device_), "cudaSetDevice");
    cudaDeviceProp prop{};
    Check(cudaGetDeviceProperties(&prop, device_), "cudaGetDeviceProperties");
    name_ = prop.name;
    Check(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking), "cudaStreamCreateWithFlags");
  }
  ~CudaBackend() override {
    DropTextures();
    if (stream_) cudaStreamDestroy(stream_);
  }
  std::string name() const override { return "cuda"; }
  bool on_gpu() const override { return true; }
  std::string device() const override { return name_; }
  size_t DeviceBytes() const override { return static_buf_.bytes() + tex_bytes_; }

 protected:
  void Run(const std::vector<evorec_job>& jobs, const RunParams& p, std::vector<float>& fitness,
           std::vector<uint32_t>& inliers) override {
    Check(cudaSetDevice(device_), "cudaSetDevice");
    if (Upload()) DropTextures();
    const std::vector<Layout::PendingField> pending = layout_.TakePendingFields();
    if (!pending.empty()) DropTextures();
    for (const Layout::PendingField& f : pending) {
      LaunchCheck(FaultHit("kernel_launch") ? cudaErrorLaunchFailure
                                            : EvorecLaunchFieldBuild(static_buf_.as<float>(), static_cast<int>(f.points / 4),
                                                                     f.count, static_cast<int>(f.field), f.info.dims,
                                                                     f.info.origin, f.info.voxel, stream_),
                  "evorec_field_build");
    }
    const int per_block = p.field ? EVOREC_FIELD_CHUNK : EVOREC_CHUNK;
    const int chunks = (p.max_query + per_block - 1) / per_block;
    size_t done = 0;
    while (done < jobs.size()) {
      size_t n = std::min(jobs.size() - done, batch_);
      if (!Scratch(n, chunks)) {
        ShrinkBatchAfterOom("CUDA", name_, n, sizeof(evorec_job) + (chunks * EVOREC_PARTIAL + 2) * sizeof(float),
                            batch_);
        continue;
      }
      auto* host_jobs = static_cast<evorec_job*>(pinned_jobs_.Reserve(n * sizeof(evorec_job)));
      std::copy(jobs.begin() + done, jobs.begin() + done + n, host_jobs);
      const bool tex = texture_ && p.field;
      if (tex) {
        for (size_t i = 0; i < n; ++i) host_jobs[i].pad[0] = TextureFor(host_jobs[i]);
      }
      Check(cudaMemcpyAsync(jobs_buf_.as<void>(), host_jobs, n * sizeof(evorec_job), cudaMemcpyHostToDevice, stream_),
            "cudaMemcpyAsync (jobs)");
      const char* kernel = tex ? "evorec_field_tex" : p.field ? "evorec_field" : "evorec_exact";
      cudaError_t e = FaultHit("kernel_launch") ? cudaErrorLaunchFailure
                      : tex ? EvorecLaunchFieldTex(static_cast<int>(n), chunks, static_buf_.as<float>(),
                                                   jobs_buf_.as<evorec_job>(), tex_handles_.as<unsigned long long>(),
                                                   partial_buf_.as<float>(), p.tau2, p.visibility, p.viewpoint,
                                                   stream_)
                            : EvorecLaunchFitness(p.field, static_cast<int>(n), chunks, static_buf_.as<float>(),
                                                  jobs_buf_.as<evorec_job>(), partial_buf_.as<float>(), p.tau2,
                                                  p.visibility, p.viewpoint, stream_);
      LaunchCheck(e, kernel);
      LaunchCheck(EvorecLaunchReduce(partial_buf_.as<float>(), chunks, static_cast<int>(n), p.empty_value,
                                     result_buf_.as<float>(), stream_),
                  "evorec_reduce");
      auto* out = static_cast<float*>(pinned_out_.Reserve(2 * n * sizeof(float)));
      Check(cudaMemcpyAsync(out, result_buf_.as<void>(), 2 * n * sizeof(float), cudaMemcpyDeviceToHost, stream_),
            "cudaMemcpyAsync (results)");
      cudaError_t s = cudaStreamSynchronize(stream_);
      if (s != cudaSuccess) LaunchCheck(s, kernel);
      for (size_t i = 0; i < n; ++i) {
        fitness[done + i] = out[2 * i];
        inliers[done + i] = static_cast<uint32_t>(out[2 * i + 1]);
      }
      done += n;
    }
  }

  bool BuildOnDevice(const FieldInfo& info, int points) const override {
    if (field_build_ != FieldBuild::kAuto) return field_build_ == FieldBuild::kDevice;
    return static_cast<double>(info.bytes / 4) * points <= 4e11;  // about 0.1 s of brute force
  }

 private:
  void LaunchCheck(cudaError_t e, const char* kernel) {
    if (e != cudaSuccess) {
      Fail(ExitCode::kSoftware, std::string("CUDA: kernel ") + kernel + " failed on " + name_ + ": " +
                                    cudaGetErrorName(e) + " (" + cudaGetErrorString(e) + ")");
    }
  }
  /// True when anything was copied (textures made from the buffer are then stale).
  bool Upload() {
    const std::vector<float>& data = layout_.data();
    size_t from = layout_.dirty_from();
    if (from >= data.size() && static_buf_.bytes() > 0) return false;
    size_t bytes = data.size() * sizeof(float);
    if (bytes > static_buf_.bytes()) {
      if (!static_buf_.Allocate(bytes + bytes / 2) && !static_buf_.Allocate(bytes)) {
        size_t free_b = 0, total_b = 0;
        cudaMemGetInfo(&free_b, &total_b);
        std::ostringstream m;
        m << "CUDA: cannot allocate " << bytes << " bytes on " << name_ << " for the clouds and fields (stage: upload; "
          << free_b << " of " << total_b << " bytes free); hint: fewer references or a larger field voxel";
        Fail(ExitCode::kTempFail, m.str());
      }
      from = 0;
      layout_.MarkDeviceFieldsStale();
    }
    Check(cudaMemcpy(static_buf_.as<float>() + from, data.data() + from, (data.size() - from) * sizeof(float),
                     cudaMemcpyHostToDevice),
          "cudaMemcpy (clouds and fields)");
    layout_.MarkUploaded();
    return true;
  }

  // Fields larger than this (a texture would double their memory) keep the buffer lookups.
  static constexpr size_t kMaxTextureBytes = size_t(256) << 20;

  /// The texture index of a job's field (made from the device buffer on first use), or -1.
  int TextureFor(const evorec_job& job) {
    if (job.field_offset < 0) return -1;
    auto it = tex_index_.find(job.field_offset);
    if (it != tex_index_.end()) return it->second;
    const size_t n = size_t(job.dims[0]) * job.dims[1] * job.dims[2];
    int index = -1;
    const cudaExtent ext = make_cudaExtent(job.dims[0], job.dims[1], job.dims[2]);
    const cudaChannelFormatDesc fmt = cudaCreateChannelDesc<float>();
    cudaArray_t array = nullptr;
    cudaError_t alloc = n * sizeof(float) <= kMaxTextureBytes ? cudaMalloc3DArray(&array, &fmt, ext)
                                                              : cudaErrorMemoryAllocation;
    if (alloc != cudaSuccess) {
      // No room for a texture copy, or an extent the device's textures cannot hold: this field
      // keeps the buffer lookups (a broken context would fail the next call anyway).
      cudaGetLastError();
    } else {
      arrays_.push_back(array);
      cudaTextureObject_t t = 0;
      Check(EvorecFillFieldTexture(array, static_buf_.as<float>() + job.field_offset, sizeof(float), job.dims[0],
                                   job.dims[1], job.dims[2], cudaMemcpyDeviceToDevice, stream_, &t),
            "field texture (cudaMemcpy3DAsync, cudaCreateTextureObject)");
      index = static_cast<int>(texs_.size());
      texs_.push_back(t);
      tex_bytes_ += n * sizeof(float);
      if (!tex_handles_.Allocate(texs_.size() * sizeof(cudaTextureObject_t))) {
        Fail(ExitCode::kTempFail, "CUDA: out of device memory for the field texture handles on " + name_);
      }
      Check(cudaMemcpyAsync(tex_handles_.as<void>(), texs_.data(), texs_.size() * sizeof(cudaTextureObject_t),
                            cudaMemcpyHostToDevice, stream_),
            "cudaMemcpyAsync (texture handles)");
      Check(cudaStreamSynchronize(stream_), "cudaStreamSynchronize (field texture)");
    }
    tex_index_[job.field_offset] = index;
    return index;
  }
  void DropTextures() {
    if (!tex_index_.empty()) cudaStreamSynchronize(stream_);
    for (cudaTextureObject_t t : texs_) cudaDestroyTextureObject(t);
    for (cudaArray_t a : arrays_) cudaFreeArray(a);
    texs_.clear();
    arrays_.clear();
    tex_index_.clear();
    tex_bytes_ = 0;
  }
  bool Scratch(size_t n, int chunks) {
    size_t jb = n * sizeof(evorec_job), pb = n * chunks * EVOREC_PARTIAL * sizeof(float), rb = 2 * n * sizeof(float);
    if (jobs_buf_.bytes() >= jb && partial_buf_.bytes() >= pb && result_buf_.bytes() >= rb) return true;
    return jobs_buf_.Allocate(jb) && partial_buf_.Allocate(pb) && result_buf_.Allocate(rb);
  }

  int device_;
  std::string name_;
  cudaStream_t stream_ = nullptr;
  size_t batch_ = size_t(1) << 20;
  DeviceBuffer static_buf_, jobs_buf_, partial_buf_, result_buf_, tex_handles_;
  bool texture_ = false;
  std::map<int, int> tex_index_;  ///< field offset -> index into texs_ (-1: too large)
  std::vector<cudaTextureObject_t> texs_;
  std::vector<cudaArray_t> arrays_;
  size_t tex_bytes_ = 0;
  PinnedBuffer pinned_jobs_, pinned_out_;
};

}  // namespace

std::vector<DeviceInfo> ListCudaDevices(std::string* why) {
  int count = 0;
  cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0) {
    if (why) *why = e != cudaSuccess ? std::string("cudaGetDeviceCount: ") + cudaGetErrorString(e) : "no CUDA device";
    cudaGetLastError();
    return {};
  }
  std::vector<DeviceInfo> out;
  for (int i = 0; i < count; ++i) {
    cudaDeviceProp p{};
    Check(cudaGetDeviceProperties(&p, i), "cudaGetDeviceProperties");
    std::ostringstream d;
    d << "sm_" << p.major << p.minor << ", " << p.multiProcessorCount << " SMs, " << (p.totalGlobalMem >> 20)
      << " MiB, L2 " << (p.l2CacheSize >> 20) << " MiB";
    out.push_back({"cuda", p.name, d.str()});
  }
  return out;
}

std::unique_ptr<Backend> CreateCudaBackend(const BackendOptions& options) {
  int count = 0;
  cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess) {
    cudaGetLastError();
    Fail(ExitCode::kUnavailable, std::string("backend cuda unavailable: cudaGetDeviceCount failed: ") +
                                     cudaGetErrorName(e) + " (" + cudaGetErrorString(e) + ")");
  }
  if (options.device_index < 0 || options.device_index >= count) {
    Fail(ExitCode::kUnavailable, "backend cuda unavailable: device " + std::to_string(options.device_index) +
                                     " asked for, " + std::to_string(count) + " found");
  }
  return std::make_unique<CudaBackend>(options);
}

}  // namespace evorec::fitness
