// CUDA backend: the packed clouds and fields in one device buffer, jobs and results through
// pinned host memory on one stream; every runtime call is checked and named in the error.
#include "fitness/cuda_backend.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "core/fault.h"
#include "fitness/backends.h"
#include "launch.h"

namespace evorec::fitness {
namespace cu = device::cuda;

namespace {
// Fields larger than this (a texture would double their memory) keep the buffer lookups.
constexpr size_t kMaxTextureBytes = size_t(256) << 20;
}  // namespace

CudaBackend::CudaBackend(const BackendOptions& options)
    : BackendBase(options),
      context_(options.device_index),
      stream_(context_),
      texture_(options.texture) {}

CudaBackend::~CudaBackend() { DropTextures(); }

void CudaBackend::Run(const std::vector<evorec_job>& jobs, const RunParams& p,
                      std::vector<float>& fitness, std::vector<uint32_t>& inliers) {
  context_.MakeCurrent();
  if (Upload()) DropTextures();
  BuildPendingFields();
  const int per_block = p.field ? EVOREC_FIELD_CHUNK : EVOREC_CHUNK;
  const int chunks = (p.max_query + per_block - 1) / per_block;
  size_t done = 0;
  while (done < jobs.size()) {
    const size_t n = std::min(jobs.size() - done, batch_);
    if (!Scratch(n, chunks)) {
      ShrinkBatchAfterOom("CUDA", context_.name(), n,
                          sizeof(evorec_job) + (chunks * EVOREC_PARTIAL + 2) * sizeof(float),
                          batch_);
      continue;
    }
    evorec_job* host_jobs = pinned_jobs_.Reserve(n);
    std::copy(jobs.begin() + done, jobs.begin() + done + n, host_jobs);
    if (texture_ && p.field) {
      for (size_t i = 0; i < n; ++i) host_jobs[i].texture = TextureFor(host_jobs[i]);
    }
    stream_.CopyAsync(jobs_buf_.get(), host_jobs, n * sizeof(evorec_job), cudaMemcpyHostToDevice,
                      "cudaMemcpyAsync (jobs)");
    const char* kernel = p.field ? "evorec_field" : "evorec_exact";
    stream_.CheckLaunch(
        FaultHit("kernel_launch")
            ? cudaErrorLaunchFailure
            : EvorecLaunchFitness(p.field, static_cast<int>(n), chunks, static_buf_.get(),
                                  jobs_buf_.get(), tex_handles_.get(), partial_buf_.get(), p.tau2,
                                  p.visibility, p.viewpoint, stream_.get()),
        kernel);
    stream_.CheckLaunch(EvorecLaunchReduce(partial_buf_.get(), chunks, static_cast<int>(n),
                                           p.empty_value, result_buf_.get(), stream_.get()),
                        "evorec_reduce");
    float* out = pinned_out_.Reserve(2 * n);
    stream_.CopyAsync(out, result_buf_.get(), 2 * n * sizeof(float), cudaMemcpyDeviceToHost,
                      "cudaMemcpyAsync (results)");
    stream_.Synchronize(kernel);
    for (size_t i = 0; i < n; ++i) {
      fitness[done + i] = out[2 * i];
      inliers[done + i] = static_cast<uint32_t>(out[2 * i + 1]);
    }
    done += n;
  }
}

std::vector<geometry::IcpResult> CudaBackend::RunGridIcp(const std::vector<Point>& target,
                                                         const std::vector<IcpStart>& starts,
                                                         const GridIcpOptions& o) {
  if (starts.empty()) return {};
  context_.MakeCurrent();
  const std::vector<evorec_icp_run> runs = IcpRuns(starts);
  bool changed = false;
  const std::vector<int32_t>& cells = GridCells(&changed);
  const std::string hint = "hint: fewer references or starts";
  auto copy_in = [&](void* dst, const void* src, size_t bytes, const char* what) {
    stream_.CopyAsync(dst, src, bytes, cudaMemcpyHostToDevice, what);
  };
  const std::vector<float>& ref_points = IcpPoints();
  if (cells_buf_.Grow(context_, cells.size(), "the ICP grids", hint) || changed)
    copy_in(cells_buf_.get(), cells.data(), cells.size() * sizeof(int32_t),
            "cudaMemcpyAsync (ICP grids)");
  if (icp_points_buf_.Grow(context_, ref_points.size(), "the ICP references", hint) || changed)
    copy_in(icp_points_buf_.get(), ref_points.data(), ref_points.size() * sizeof(float),
            "cudaMemcpyAsync (ICP references)");
  const std::vector<float> points = Float4(target);
  icp_target_buf_.Grow(context_, std::max<size_t>(points.size(), 4), "the ICP target", hint);
  copy_in(icp_target_buf_.get(), points.data(), points.size() * sizeof(float),
          "cudaMemcpyAsync (ICP target)");
  runs_buf_.Grow(context_, runs.size(), "the ICP runs", hint);
  copy_in(runs_buf_.get(), runs.data(), runs.size() * sizeof(evorec_icp_run),
          "cudaMemcpyAsync (ICP runs)");
  icp_out_buf_.Grow(context_, runs.size(), "the ICP results", hint);
  stream_.CheckLaunch(
      FaultHit("kernel_launch")
          ? cudaErrorLaunchFailure
          : EvorecLaunchGridIcp(static_cast<int>(runs.size()), icp_points_buf_.get(),
                                cells_buf_.get(), runs_buf_.get(), icp_target_buf_.get(),
                                static_cast<int>(target.size()), o.max_iterations,
                                static_cast<float>(o.min_improvement), o.min_pairs,
                                icp_out_buf_.get(), stream_.get()),
      "evorec_grid_icp");
  std::vector<evorec_icp_out> out(runs.size());
  stream_.CopyAsync(out.data(), icp_out_buf_.get(), out.size() * sizeof(evorec_icp_out),
                    cudaMemcpyDeviceToHost, "cudaMemcpyAsync (ICP results)");
  stream_.Synchronize("evorec_grid_icp");
  return FromDevice(out);
}

bool CudaBackend::BuildOnDevice(const FieldInfo& info, int points) const {
  if (field_build_ != FieldBuild::kAuto) return field_build_ == FieldBuild::kDevice;
  return static_cast<double>(info.bytes / 4) * points <= 4e11;  // about 0.1 s of brute force
}

const cu::Buffer<float>& CudaBackend::SyncFields(bool reference_centric, bool* moved) {
  context_.MakeCurrent();
  PrepareFields(reference_centric);
  const bool m = Upload();
  if (m) DropTextures();
  BuildPendingFields();
  if (moved) *moved = m;
  return static_buf_;
}

void CudaBackend::BuildPendingFields() {
  const std::vector<Layout::PendingField> pending = layout_.TakePendingFields();
  if (!pending.empty()) DropTextures();
  for (const Layout::PendingField& f : pending) {
    stream_.CheckLaunch(
        FaultHit("kernel_launch")
            ? cudaErrorLaunchFailure
            : EvorecLaunchFieldBuild(static_buf_.get(), static_cast<int>(f.points / 4), f.count,
                                     static_cast<int>(f.field), f.info.dims, f.info.origin,
                                     f.info.voxel, stream_.get()),
        "evorec_field_build");
  }
}

/// True when anything was copied (textures made from the buffer are then stale).
bool CudaBackend::Upload() {
  const std::vector<float>& data = layout_.data();
  size_t from = layout_.dirty_from();
  if (from >= data.size() && static_buf_.size() > 0) return false;
  if (data.size() > static_buf_.size()) {
    const bool ok =
        (!FaultHit("device_alloc") && static_buf_.TryAllocate(data.size() + data.size() / 2)) ||
        (!FaultHit("device_alloc") && static_buf_.TryAllocate(data.size()));
    if (!ok) {
      std::ostringstream m;
      m << "CUDA: cannot allocate " << data.size() * sizeof(float) << " bytes on "
        << context_.name() << " for the clouds and fields (stage: upload; " << context_.FreeMemory()
        << "); hint: fewer references or a larger field voxel";
      Fail(ExitCode::kTempFail, m.str());
    }
    from = 0;
    layout_.MarkDeviceFieldsStale();
  }
  // Ordered on the stream before the kernels that read it (the host copy stays as it is).
  stream_.CopyAsync(static_buf_.get() + from, data.data() + from,
                    (data.size() - from) * sizeof(float), cudaMemcpyHostToDevice,
                    "cudaMemcpyAsync (clouds and fields)");
  stream_.Synchronize("cudaMemcpyAsync (clouds and fields)");
  layout_.MarkUploaded();
  return true;
}

/// The texture index of a job's field (made from the device buffer on first use), or -1.
int CudaBackend::TextureFor(const evorec_job& job) {
  if (job.field_offset < 0) return -1;
  auto it = tex_index_.find(job.field_offset);
  if (it != tex_index_.end()) return it->second;
  const size_t n = size_t(job.dims[0]) * job.dims[1] * job.dims[2];
  int index = -1;
  cu::Texture3D tex;
  // No room for a texture copy, or an extent the device's textures cannot hold: this field
  // keeps the buffer lookups.
  if (n * sizeof(float) <= kMaxTextureBytes &&
      tex.TryAllocate(cudaCreateChannelDesc<float>(), job.dims[0], job.dims[1], job.dims[2])) {
    tex.Fill(static_buf_.get() + job.field_offset, sizeof(float), cudaMemcpyDeviceToDevice,
             stream_);
    index = static_cast<int>(textures_.size());
    handles_.push_back(tex.get());
    tex_bytes_ += tex.bytes();
    textures_.push_back(std::move(tex));
    if (!tex_handles_.TryAllocate(handles_.size())) {
      Fail(ExitCode::kTempFail,
           "CUDA: out of device memory for the field texture handles on " + context_.name());
    }
    stream_.CopyAsync(tex_handles_.get(), handles_.data(),
                      handles_.size() * sizeof(cudaTextureObject_t), cudaMemcpyHostToDevice,
                      "cudaMemcpyAsync (texture handles)");
    stream_.Synchronize("cudaStreamSynchronize (field texture)");
  }
  tex_index_[job.field_offset] = index;
  return index;
}

void CudaBackend::DropTextures() {
  if (!tex_index_.empty()) cudaStreamSynchronize(stream_.get());
  textures_.clear();
  handles_.clear();
  tex_index_.clear();
  tex_bytes_ = 0;
}

bool CudaBackend::Scratch(size_t n, int chunks) {
  const size_t pn = n * chunks * EVOREC_PARTIAL;
  if (jobs_buf_.size() >= n && partial_buf_.size() >= pn && result_buf_.size() >= 2 * n)
    return true;
  // One fault site per allocation, in this order: jobs, partial sums, results.
  return !FaultHit("device_alloc") && jobs_buf_.TryAllocate(n) && !FaultHit("device_alloc") &&
         partial_buf_.TryAllocate(pn) && !FaultHit("device_alloc") &&
         result_buf_.TryAllocate(2 * n);
}

std::vector<DeviceInfo> ListCudaDevices(std::string* why) {
  std::vector<DeviceInfo> out;
  for (const cu::DeviceId& d : cu::Enumerate(why)) out.push_back({"cuda", d.name, d.detail});
  return out;
}

std::unique_ptr<Backend> CreateCudaBackend(const BackendOptions& options) {
  const int count = cu::CountOrFail("backend cuda unavailable");
  if (options.device_index < 0 || options.device_index >= count) {
    Fail(ExitCode::kUnavailable, "backend cuda unavailable: device " +
                                     std::to_string(options.device_index) + " asked for, " +
                                     std::to_string(count) + " found");
  }
  return std::make_unique<CudaBackend>(options);
}

}  // namespace evorec::fitness
