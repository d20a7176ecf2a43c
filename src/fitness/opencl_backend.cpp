// OpenCL backend: compiles the embedded kernels_cl/ sources at start (printing the build log on
// failure), keeps the packed clouds and fields in one buffer, and evaluates batches of jobs,
// halving the batch when the device cannot hold its scratch buffers.
#include "fitness/opencl_backend.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "core/fault.h"
#include "fitness/backends.h"
#include "opencl_source.h"

namespace evorec::fitness {
namespace cl = device::cl;

OpenClBackend::OpenClBackend(const BackendOptions& options, const cl::DeviceId& device)
    : BackendBase(options), context_(device), queue_(context_) {
  const size_t need_local =
      std::max(3 * EVOREC_TILE + 3 * EVOREC_BLOCK,           // evorec_exact
               EVOREC_ICP_SUMS * (EVOREC_BLOCK + 2) + 32) *  // evorec_grid_icp
      sizeof(float);
  if (context_.max_work_group() < EVOREC_BLOCK || context_.local_memory() < need_local) {
    std::ostringstream m;
    m << "OpenCL: device " << context_.name() << " allows work-groups of "
      << context_.max_work_group() << " and " << context_.local_memory()
      << " bytes of local memory; the kernels need " << EVOREC_BLOCK << " and " << need_local;
    Fail(ExitCode::kUnavailable, m.str());
  }
  // An injected failure (EVOREC_FAULT=opencl_build) builds a broken program: the real log path.
  program_ = std::make_unique<cl::Program>(context_, std::vector<const char*>{kOpenClSource},
                                           "-cl-std=CL1.2", "the fitness kernels",
                                           FaultHit("opencl_build"));
  exact_ = std::make_unique<cl::Kernel>(*program_, "evorec_exact");
  field_ = std::make_unique<cl::Kernel>(*program_, "evorec_field");
  reduce_ = std::make_unique<cl::Kernel>(*program_, "evorec_reduce");
  build_ = std::make_unique<cl::Kernel>(*program_, "evorec_field_build");
  icp_ = std::make_unique<cl::Kernel>(*program_, "evorec_grid_icp");
  for (const cl::Kernel* k : {exact_.get(), field_.get(), build_.get(), icp_.get()}) {
    const size_t wg = k->MaxWorkGroup();
    if (wg < EVOREC_BLOCK) {
      Fail(ExitCode::kUnavailable, "OpenCL: the fitness kernels need work-groups of " +
                                       std::to_string(EVOREC_BLOCK) + " on " + context_.name() +
                                       ", which allows only " + std::to_string(wg));
    }
  }
}

void OpenClBackend::Run(const std::vector<evorec_job>& jobs, const RunParams& p,
                        std::vector<float>& fitness, std::vector<uint32_t>& inliers) {
  Upload();
  BuildPendingFields();
  const int per_block = p.field ? EVOREC_FIELD_CHUNK : EVOREC_CHUNK;
  const int chunks = (p.max_query + per_block - 1) / per_block;
  size_t done = 0;
  while (done < jobs.size()) {
    const size_t n = std::min(jobs.size() - done, batch_);
    if (!Scratch(n, chunks)) {
      ShrinkBatchAfterOom("OpenCL", context_.name(), n,
                          sizeof(evorec_job) + (chunks * EVOREC_PARTIAL + 2) * sizeof(float),
                          batch_);
      continue;
    }
    jobs_buf_.Write(queue_, jobs.data() + done, n, 0, false);
    cl::Kernel& k = p.field ? *field_ : *exact_;
    int a = k.Args(0, static_buf_.get(), jobs_buf_.get());
    if (p.field) a = k.Args(a, cl_mem{nullptr});  // the texture table: OpenCL samples the buffer
    k.Args(a, partial_buf_.get(), chunks, p.tau2, p.visibility, p.viewpoint[0], p.viewpoint[1],
           p.viewpoint[2]);
    const size_t global[2] = {n * EVOREC_BLOCK, static_cast<size_t>(chunks)},
                 local[2] = {EVOREC_BLOCK, 1};
    queue_.Launch(k, 2, global, local, FaultHit("kernel_launch"));
    reduce_->Args(0, partial_buf_.get(), chunks, static_cast<int>(n), p.empty_value,
                  result_buf_.get());
    const size_t rg[1] = {(n + 63) / 64 * 64}, rl[1] = {64};
    queue_.Launch(*reduce_, 1, rg, rl, FaultHit("kernel_launch"));
    float* out = results_.Reserve(queue_, 2 * n);
    result_buf_.Read(queue_, out, 2 * n);
    for (size_t i = 0; i < n; ++i) {
      fitness[done + i] = out[2 * i];
      inliers[done + i] = static_cast<uint32_t>(out[2 * i + 1]);
    }
    done += n;
  }
}

std::vector<geometry::IcpResult> OpenClBackend::RunGridIcp(const std::vector<Point>& target,
                                                           const std::vector<IcpStart>& starts,
                                                           const GridIcpOptions& o) {
  if (starts.empty()) return {};
  const std::vector<evorec_icp_run> runs = IcpRuns(starts);
  bool changed = false;
  const std::vector<int32_t>& cells = GridCells(&changed);
  const std::string hint = "hint: fewer references or starts";
  const std::vector<float>& ref_points = IcpPoints();
  if (cells_buf_.Grow(context_, cells.size(), "the ICP grids", hint) || changed)
    cells_buf_.Write(queue_, cells.data(), cells.size());
  if (icp_points_buf_.Grow(context_, ref_points.size(), "the ICP references", hint) || changed)
    icp_points_buf_.Write(queue_, ref_points.data(), ref_points.size());
  const std::vector<float> points = Float4(target);
  icp_target_buf_.Grow(context_, std::max<size_t>(points.size(), 4), "the ICP target", hint);
  icp_target_buf_.Write(queue_, points.data(), points.size());
  runs_buf_.Grow(context_, runs.size(), "the ICP runs", hint);
  runs_buf_.Write(queue_, runs.data(), runs.size());
  icp_out_buf_.Grow(context_, runs.size(), "the ICP results", hint);
  icp_->Args(0, icp_points_buf_.get(), cells_buf_.get(), runs_buf_.get(), icp_target_buf_.get(),
             static_cast<int>(target.size()), o.max_iterations,
             static_cast<float>(o.min_improvement), o.min_pairs, icp_out_buf_.get());
  const size_t global[1] = {runs.size() * EVOREC_BLOCK}, local[1] = {EVOREC_BLOCK};
  queue_.Launch(*icp_, 1, global, local, FaultHit("kernel_launch"));
  std::vector<evorec_icp_out> out(runs.size());
  icp_out_buf_.Read(queue_, out.data(), out.size());
  return FromDevice(out);
}

bool OpenClBackend::BuildOnDevice(const FieldInfo& info, int points) const {
  if (field_build_ != FieldBuild::kAuto) return field_build_ == FieldBuild::kDevice;
  // Brute-force pairs up to which a GPU builds a field itself (about 0.1 s on a large GPU).
  return context_.gpu() && static_cast<double>(info.bytes / 4) * points <= 4e11;
}

const cl::Buffer<float>& OpenClBackend::SyncFields(bool reference_centric, bool* moved) {
  PrepareFields(reference_centric);
  const bool m = Upload();
  BuildPendingFields();
  if (moved) *moved = m;
  return static_buf_;
}

void OpenClBackend::BuildPendingFields() {
  for (const Layout::PendingField& f : layout_.TakePendingFields()) {
    build_->Args(0, static_buf_.get(), static_cast<int>(f.points / 4), f.count,
                 static_cast<int>(f.field), f.info.dims[0], f.info.dims[1], f.info.dims[2],
                 f.info.origin[0], f.info.origin[1], f.info.origin[2], f.info.voxel);
    const size_t total = f.info.bytes / 4;
    const size_t global[1] = {(total + EVOREC_CHUNK - 1) / EVOREC_CHUNK * EVOREC_BLOCK},
                 local[1] = {EVOREC_BLOCK};
    queue_.Launch(*build_, 1, global, local, FaultHit("kernel_launch"));
  }
}

/// Copies what changed of the layout; true when the buffer was (re)allocated.
bool OpenClBackend::Upload() {
  const std::vector<float>& data = layout_.data();
  size_t from = layout_.dirty_from();
  if (from >= data.size() && static_buf_) return false;
  bool moved = false;
  if (data.size() > static_buf_.size() || !static_buf_) {
    const size_t want =
        std::min<size_t>(data.size() + data.size() / 2, context_.max_alloc() / sizeof(float));
    const bool ok = (!FaultHit("device_alloc") && static_buf_.TryAllocate(context_, want)) ||
                    (!FaultHit("device_alloc") && static_buf_.TryAllocate(context_, data.size()));
    if (!ok) {
      std::ostringstream m;
      m << "OpenCL: cannot allocate " << data.size() * sizeof(float) << " bytes on "
        << context_.name() << " for the clouds and fields (stage: upload; largest allocation "
        << context_.max_alloc() << " bytes); hint: fewer references or a larger field voxel";
      Fail(ExitCode::kTempFail, m.str());
    }
    from = 0;
    moved = true;
    layout_.MarkDeviceFieldsStale();
  }
  static_buf_.Write(queue_, data.data() + from, data.size() - from, from);
  layout_.MarkUploaded();
  return moved;
}

bool OpenClBackend::Scratch(size_t n, int chunks) {
  const size_t pn = n * chunks * EVOREC_PARTIAL;
  if (jobs_buf_.size() >= n && partial_buf_.size() >= pn && result_buf_.size() >= 2 * n &&
      jobs_buf_ && partial_buf_ && result_buf_) {
    return true;
  }
  // One fault site per allocation, in this order: jobs, partial sums, results.
  return !FaultHit("device_alloc") && jobs_buf_.TryAllocate(context_, n) &&
         !FaultHit("device_alloc") && partial_buf_.TryAllocate(context_, pn) &&
         !FaultHit("device_alloc") && result_buf_.TryAllocate(context_, 2 * n);
}

std::vector<DeviceInfo> ListOpenClDevices(std::string* why) {
  std::vector<DeviceInfo> out;
  for (const cl::DeviceId& d : cl::Enumerate(why)) {
    cl_device_type type = 0;
    const bool known =
        clGetDeviceInfo(d.id, CL_DEVICE_TYPE, sizeof type, &type, nullptr) == CL_SUCCESS;
    out.push_back({"opencl", cl::DeviceString(d.id, CL_DEVICE_NAME), cl::Describe(d),
                   known && (type & CL_DEVICE_TYPE_CPU) != 0});
  }
  return out;
}

std::unique_ptr<Backend> CreateOpenClBackend(const BackendOptions& options) {
  std::string why;
  const std::vector<cl::DeviceId> devices = cl::Enumerate(&why);
  if (devices.empty()) Fail(ExitCode::kUnavailable, "OpenCL backend unavailable: " + why);
  if (options.device_index < 0 || options.device_index >= static_cast<int>(devices.size())) {
    Fail(ExitCode::kUnavailable, "OpenCL: device index " + std::to_string(options.device_index) +
                                     " asked for, but " + std::to_string(devices.size()) +
                                     " device(s) found; see `evorec devices`");
  }
  return std::make_unique<OpenClBackend>(options, devices[options.device_index]);
}

}  // namespace evorec::fitness
