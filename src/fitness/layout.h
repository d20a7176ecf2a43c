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
  Layout(float field_voxel, int threads) : voxel_(field_voxel), threads_(threads) {}

  int AddReference(const Cloud& reference);
  void SetTarget(const Cloud& target);
  size_t references() const { return refs_.size(); }
  bool has_target() const { return target_.count > 0; }

  /// Builds the fields the next evaluation needs: every reference's (target-centric) or the
  /// target's (reference-centric).
  void EnsureFields(bool reference_centric);
  /// One job per query; `max_query` receives the largest query count (it sizes the grid).
  void MakeJobs(const std::vector<PoseQuery>& queries, bool reference_centric, bool visibility,
                std::vector<evorec_job>& jobs, int& max_query) const;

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
    long field = -1;     // float index of the field, -1 until built
    FieldInfo info;
  };
  Entry Append(const Cloud& cloud, const char* what);
  size_t AppendFloats(const float* values, size_t n);
  void BuildField(Entry& e);
  void Compact();

  float voxel_;
  int threads_;
  std::vector<float> data_;
  std::vector<Entry> refs_;
  Entry target_;
  size_t garbage_ = 0;
  size_t dirty_from_ = 0;
};

}  // namespace evorec::fitness
