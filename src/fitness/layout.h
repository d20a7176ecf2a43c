// What every backend uploads: all clouds (float4 points, normals) and their fields packed into
// one float buffer, plus the per-pose jobs (abi.h) that tell the kernels where to look.
#pragma once
#include <cstdint>
#include <vector>

#include "fitness/backend.h"
#include "fitness/compat_host.h"

namespace evorec::fitness {

/// The packed static buffer and the clouds' places in it; appends in place, compacts on demand.
class Layout {
 public:
  Layout(float field_voxel, int field_samples, int threads)
      : voxel_(field_voxel), samples_(field_samples), threads_(threads) {}

  int AddReference(const Cloud& reference);
  /// Drops every reference (the target stays); the buffer is compacted and marked for a full
  /// re-upload.
  void ClearReferences();
  void SetTarget(const Cloud& target);
  /// The targets of a batch of target-centric searches (the device loop's RunBatch), replacing
  /// the previous batch's; MakeJobs' `batch_target` picks one. SetTarget's target stays.
  void SetBatchTargets(const std::vector<Cloud>& targets);
  size_t batch_targets() const { return batch_.size(); }
  size_t references() const { return refs_.size(); }
  /// Points of reference `r` (0 for an index not uploaded).
  int ReferencePoints(int r) const {
    return r >= 0 && r < int(refs_.size()) ? refs_[size_t(r)].count : 0;
  }
  bool has_target() const { return target_.count > 0; }

  /// A field whose space is reserved (zeros) in the buffer, for the device to compute.
  struct PendingField {
    size_t field = 0;   // float index of the field
    size_t points = 0;  // float index of the cloud's float4 points
    int count = 0;
    FieldInfo info;
  };
  /// Decides per field whether the device computes it (true) or the host does.
  using DeviceBuildPolicy = bool (*)(const FieldInfo& info, int points, const void* self);

  /// Makes the fields the next evaluation needs: every reference's (target-centric) or the
  /// target's (reference-centric); with a policy, some only get reserved for the device.
  /// `tau` > 0: the reference-centric evaluation truncates at tau, so a host-built target field
  /// needs exact samples only out to tau + 2 sqrt(3) voxel (BuildField's reach; the same
  /// answers); a field built for a smaller tau is rebuilt. 0: exact fields.
  void EnsureFields(bool reference_centric, DeviceBuildPolicy policy = nullptr,
                    const void* self = nullptr, double tau = 0.0);
  /// The reserved fields the device must compute now (after uploading the buffer); clears them.
  std::vector<PendingField> TakePendingFields();
  /// After a full re-upload (the device buffer was reallocated), the device's fields are gone.
  void MarkDeviceFieldsStale();
  /// One job per query; `max_query` receives the largest query count (it sizes the grid).
  /// `batch_target` >= 0: target-centric jobs over that batch target instead of the target.
  void MakeJobs(const std::vector<PoseQuery>& queries, bool reference_centric, bool visibility,
                std::vector<evorec_job>& jobs, int& max_query, int batch_target = -1) const;

  const std::vector<float>& data() const { return data_; }
  /// Floats from this index on changed since MarkUploaded (data().size() when none did).
  size_t dirty_from() const { return dirty_from_; }
  void MarkUploaded() { dirty_from_ = data_.size(); }

  FieldInfo ReferenceField(int reference) const;
  FieldInfo TargetField() const;

 private:
  struct Entry {
    size_t points = 0;   // float index of the float4 points
    size_t normals = 0;  // float index of the float4 normals (zeros when the cloud has none)
    int count = 0;
    bool has_normals = false;
    long field = -1;  // float index of the field, -1 until built
    FieldInfo info;
    bool on_device = false;  // field computed by the device (the host copy holds zeros)
    bool pending = false;    // reserved but not computed yet
    double reach = 0.0;      // host field exact only out to this distance (0: everywhere)
  };
  Entry Append(const Cloud& cloud, const char* what);
  size_t AppendFloats(const float* values, size_t n);
  void BuildField(Entry& e, DeviceBuildPolicy policy, const void* self, double reach = 0.0);
  void Compact();

  float voxel_;
  int samples_;  ///< PlanField's samples along the longest side when voxel_ is 0
  int threads_;
  std::vector<float> data_;
  std::vector<Entry> refs_;
  Entry target_;
  std::vector<Entry> batch_;  // SetBatchTargets' clouds (points only; no fields)
  size_t garbage_ = 0;
  size_t dirty_from_ = 0;
};

}  // namespace evorec::fitness
