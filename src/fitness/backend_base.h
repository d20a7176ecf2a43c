// Shared front half of every backend: clouds go into a Layout, queries become jobs; a backend
// only implements Run (upload what changed, launch, read back).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "fitness/backend.h"
#include "fitness/field_builder.h"
#include "fitness/layout.h"

namespace evorec::fitness {

/// What Run needs besides the jobs.
struct RunParams {
  bool field = false;       ///< field strategy (else exact)
  float tau2 = EVOREC_FAR;  ///< robust truncation, squared
  int visibility = 0;       ///< apply the visibility test
  float viewpoint[3] = {0, 0, 0};
  float empty_value = EVOREC_FAR;  ///< fitness when no point counts
  int max_query = 0;               ///< largest query count over the jobs
};

class BackendBase : public Backend {
 public:
  explicit BackendBase(const BackendOptions& options)
      : layout_(options.field_voxel,
                options.field_samples > 0 ? options.field_samples : kDefaultFieldSamples,
                options.threads),
        field_build_(options.field_build),
        strategy_(options.strategy) {}
  Strategy strategy() const override { return strategy_; }
  int AddReference(const Cloud& reference) override { return layout_.AddReference(reference); }
  void ClearReferences() override {
    layout_.ClearReferences();
    icp_refs_.clear();
    cells_stale_ = true;
  }
  void SetTarget(const Cloud& target) override { layout_.SetTarget(target); }
  /// The clouds a batch of device-loop searches fits (Layout::SetBatchTargets).
  void SetBatchTargets(const std::vector<Cloud>& targets) { layout_.SetBatchTargets(targets); }
  size_t ReferencePoints(int reference) const override {
    return size_t(layout_.ReferencePoints(reference));
  }
  void EvaluateTargetCentric(const std::vector<PoseQuery>& queries,
                             std::vector<float>& fitness) override;
  void EvaluateTargetCentricExact(const std::vector<PoseQuery>& queries,
                                  std::vector<float>& fitness,
                                  const std::vector<float>* inlier_distance = nullptr,
                                  std::vector<uint32_t>* inliers = nullptr) override;
  void EvaluateReferenceCentric(const std::vector<PoseQuery>& queries,
                                const ReferenceCentricOptions& options, std::vector<float>& fitness,
                                std::vector<uint32_t>& inliers) override;
  void SetReferenceGrid(int reference, const std::vector<Point>& points,
                        std::shared_ptr<const geometry::ClosestPointGrid> grid) override;
  /// geometry::Icp per start (the CPU reference); the device backends override it.
  std::vector<geometry::IcpResult> RunGridIcp(const std::vector<Point>& target,
                                              const std::vector<IcpStart>& starts,
                                              const GridIcpOptions& options) override;
  FieldInfo ReferenceField(int reference) const override {
    return strategy_ == Strategy::kField ? layout_.ReferenceField(reference) : FieldInfo{};
  }
  FieldInfo TargetField() const override {
    return strategy_ == Strategy::kField ? layout_.TargetField() : FieldInfo{};
  }
  /// The packed clouds and fields (the device loop reads its jobs' geometry from it).
  const Layout& layout() const { return layout_; }
  /// Makes the fields the next evaluation needs (target-centric: the references'), leaving the
  /// ones this backend's device builds reserved for it.
  /// `tau` > 0: the truncation of a reference-centric evaluation (Layout::EnsureFields).
  void PrepareFields(bool reference_centric, double tau = 0.0) {
    layout_.EnsureFields(reference_centric, &BackendBase::Policy, this, tau);
  }

 protected:
  /// Evaluates `jobs` with the static buffer of layout_; fills one fitness and inlier count each.
  virtual void Run(const std::vector<evorec_job>& jobs, const RunParams& params,
                   std::vector<float>& fitness, std::vector<uint32_t>& inliers) = 0;
  /// Whether the device computes this field (GPU backends override; the CPU never does).
  virtual bool BuildOnDevice(const FieldInfo& info, int points) const { return false; }
  /// For a device's RunGridIcp: the kernel's runs of `starts` (throws for a start without a
  /// grid), their points and cells in IcpPoints() and GridCells().
  std::vector<evorec_icp_run> IcpRuns(const std::vector<IcpStart>& starts);
  /// Every grid's cells and points (float4), in reference order; `changed`: since the
  /// previous GridCells call.
  const std::vector<int32_t>& GridCells(bool* changed);
  const std::vector<float>& IcpPoints() const { return icp_points_; }
  /// Points as the kernels load them (float4 slots).
  static std::vector<float> Float4(const std::vector<Point>& points);
  static geometry::IcpResult FromDevice(const evorec_icp_out& out);
  static std::vector<geometry::IcpResult> FromDevice(const std::vector<evorec_icp_out>& out);
  Layout layout_;
  FieldBuild field_build_;

 private:
  static bool Policy(const FieldInfo& info, int points, const void* self) {
    return static_cast<const BackendBase*>(self)->BuildOnDevice(info, points);
  }
  void Evaluate(const std::vector<PoseQuery>& queries, bool reference_centric, bool exact,
                RunParams params, std::vector<float>& fitness, std::vector<uint32_t>& inliers);
  void PackCells();
  void CheckStart(const IcpStart& start) const;  ///< throws for a reference without a grid
  Strategy strategy_;
  std::vector<evorec_job> jobs_;
  struct IcpReference {
    std::vector<Point> points;
    std::shared_ptr<const geometry::ClosestPointGrid> grid;
  };
  std::vector<IcpReference> icp_refs_;     ///< per reference
  std::vector<int32_t> cells_;             ///< the grids' cells, packed
  std::vector<float> icp_points_;          ///< their points, packed (float4)
  std::vector<evorec_icp_run> grid_runs_;  ///< per reference: the grid's part of a run
  bool cells_stale_ = true, cells_changed_ = true;
};

/// After the scratch buffers for `n` poses could not be allocated: halves `batch` with a warning,
/// or, when even one pose does not fit, fails with 75 naming the API, the bytes and the device.
void ShrinkBatchAfterOom(const std::string& api, const std::string& device, size_t n,
                         size_t bytes_per_pose, size_t& batch);

}  // namespace evorec::fitness
