// Internal: the CUDA backend, declared here so the device loop (src/resident) can run on its
// device and stream over the clouds and fields uploaded there instead of holding a second copy.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "device/cuda.h"
#include "fitness/backend_base.h"

namespace evorec::fitness {

class CudaBackend final : public BackendBase {
 public:
  explicit CudaBackend(const BackendOptions& options);
  ~CudaBackend() override;
  BackendKind kind() const override { return BackendKind::kCuda; }
  bool on_gpu() const override { return true; }
  std::string device() const override { return context_.name(); }
  size_t DeviceBytes() const override { return static_buf_.bytes() + tex_bytes_; }

  device::cuda::Context& context() { return context_; }
  device::cuda::Stream& stream() { return stream_; }
  /// For the device loop: the fields of one direction made (target-centric: the references';
  /// reference-centric: the target's), everything uploaded and the fields the device builds
  /// built (queued on stream()); the buffer then holds layout(). `moved`: it was reallocated.
  const device::cuda::Buffer<float>& SyncFields(bool reference_centric, bool* moved = nullptr);
  std::vector<geometry::IcpResult> RunGridIcp(const std::vector<Point>& target,
                                              const std::vector<IcpStart>& starts,
                                              const GridIcpOptions& options) override;

 protected:
  void Run(const std::vector<evorec_job>& jobs, const RunParams& p, std::vector<float>& fitness,
           std::vector<uint32_t>& inliers) override;
  bool BuildOnDevice(const FieldInfo& info, int points) const override;

 private:
  bool Upload();
  void BuildPendingFields();
  bool Scratch(size_t n, int chunks);
  int TextureFor(const evorec_job& job);
  void DropTextures();

  device::cuda::Context context_;
  device::cuda::Stream stream_;
  bool texture_ = false;
  size_t batch_ = size_t(1) << 20;
  device::cuda::Buffer<float> static_buf_, partial_buf_, result_buf_;
  device::cuda::Buffer<evorec_job> jobs_buf_;
  device::cuda::Buffer<cudaTextureObject_t> tex_handles_;
  device::cuda::HostBuffer<evorec_job> pinned_jobs_;
  device::cuda::HostBuffer<float> pinned_out_;
  std::map<int, int> tex_index_;  ///< field offset -> index into textures_ (-1: too large)
  std::vector<device::cuda::Texture3D> textures_;
  std::vector<cudaTextureObject_t> handles_;
  size_t tex_bytes_ = 0;
  // The batched grid ICP's grids, runs, target and results.
  device::cuda::Buffer<int32_t> cells_buf_;
  device::cuda::Buffer<evorec_icp_run> runs_buf_;
  device::cuda::Buffer<float> icp_points_buf_, icp_target_buf_;
  device::cuda::Buffer<evorec_icp_out> icp_out_buf_;
};

}  // namespace evorec::fitness
