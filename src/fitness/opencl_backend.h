// Internal: the OpenCL backend, declared here so the device loop (src/resident) can run on its
// context, queue and uploaded clouds and fields instead of holding a second copy.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "device/opencl.h"
#include "fitness/backend_base.h"

namespace evorec::fitness {

class OpenClBackend final : public BackendBase {
 public:
  OpenClBackend(const BackendOptions& options, const device::cl::DeviceId& device);
  BackendKind kind() const override { return BackendKind::kOpenCL; }
  bool on_gpu() const override { return context_.gpu(); }
  std::string device() const override { return context_.name() + " (" + context_.platform() + ")"; }
  size_t DeviceBytes() const override { return static_buf_.bytes(); }

  device::cl::Context& context() { return context_; }
  device::cl::Queue& queue() { return queue_; }
  /// For the device loop: the fields of one direction made (target-centric: the references';
  /// reference-centric: the target's), everything uploaded and the fields the device builds
  /// built; the buffer then holds layout(). `moved`: it was reallocated.
  const device::cl::Buffer<float>& SyncFields(bool reference_centric, bool* moved = nullptr);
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

  device::cl::Context context_;
  device::cl::Queue queue_;
  std::unique_ptr<device::cl::Program> program_;
  std::unique_ptr<device::cl::Kernel> exact_, field_, reduce_, build_, icp_;
  device::cl::Buffer<float> static_buf_, partial_buf_, result_buf_;
  device::cl::Buffer<evorec_job> jobs_buf_;
  device::cl::HostBuffer<float> results_;
  // The batched grid ICP's grids, runs, target and results.
  device::cl::Buffer<int32_t> cells_buf_;
  device::cl::Buffer<evorec_icp_run> runs_buf_;
  device::cl::Buffer<float> icp_points_buf_, icp_target_buf_;
  device::cl::Buffer<evorec_icp_out> icp_out_buf_;
  size_t batch_ = size_t(1) << 20;
};

}  // namespace evorec::fitness
