// Packing of clouds and fields into the one static buffer, and the pose -> job resolution that is
// identical for every backend (target-centric jobs map target points by M^-1 into the reference).
#include "fitness/layout.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "fitness/field_builder.h"

namespace evorec::fitness {
namespace {
// Kernels index the buffer with 32-bit ints and count points exactly in floats.
constexpr size_t kMaxFloats = size_t(1) << 31;
constexpr int kMaxPoints = 1 << 24;

uint32_t Spread10(uint32_t v) {  // 10 bits -> every third bit of 30
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

/// Point order along a Morton curve. The fitness is a sum over points, so the order is free;
/// neighbouring query points then hit neighbouring voxels and cache lines (a rigid map keeps
/// neighbours together), which is what makes field lookups cheap.
std::vector<size_t> MortonOrder(const std::vector<Point>& points) {
  Bounds b = ComputeBounds(points);
  Eigen::Vector3d ext = b.Extent().cwiseMax(1e-9);
  std::vector<std::pair<uint32_t, size_t>> keyed(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector3d u = (points[i].cast<double>() - b.min).cwiseQuotient(ext) * 1023.0;
    keyed[i] = {Spread10(uint32_t(u.x())) | (Spread10(uint32_t(u.y())) << 1) | (Spread10(uint32_t(u.z())) << 2), i};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = keyed[i].second;
  return order;
}
}  // namespace

size_t Layout::AppendFloats(const float* values, size_t n) {
  size_t at = data_.size();
  size_t padded = (n + 3) / 4 * 4;
  if (at + padded >= kMaxFloats) {
    std::ostringstream m;
    m << "fitness: clouds and fields need " << (at + padded) * 4 << " bytes, over the "
      << kMaxFloats * 4 << "-byte limit of one device buffer; hint: use fewer or smaller clouds or a larger field voxel";
    Fail(ExitCode::kTempFail, m.str());
  }
  data_.insert(data_.end(), values, values + n);
  data_.resize(at + padded, 0.0f);
  dirty_from_ = std::min(dirty_from_, at);
  return at;
}

Layout::Entry Layout::Append(const Cloud& cloud, const char* what) {
  if (cloud.empty()) Fail(ExitCode::kDataErr, std::string("fitness: the ") + what + " cloud is empty; expected at least one point");
  if (cloud.size() >= static_cast<size_t>(kMaxPoints)) {
    Fail(ExitCode::kDataErr, std::string("fitness: the ") + what + " cloud has " +
                                 std::to_string(cloud.size()) + " points, more than the kernels' limit of " +
                                 std::to_string(kMaxPoints) + "; hint: downsample it");
  }
  Entry e;
  e.count = static_cast<int>(cloud.size());
  e.has_normals = cloud.has_normals();
  std::vector<size_t> order = MortonOrder(cloud.points);
  std::vector<float> packed(4 * cloud.size(), 0.0f);
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) packed[4 * i + k] = cloud.points[order[i]][k];
  }
  e.points = AppendFloats(packed.data(), packed.size());
  std::fill(packed.begin(), packed.end(), 0.0f);
  if (e.has_normals) {
    for (size_t i = 0; i < cloud.size(); ++i) {
      for (int k = 0; k < 3; ++k) packed[4 * i + k] = cloud.normals[order[i]][k];
    }
  }
  e.normals = AppendFloats(packed.data(), packed.size());
  e.info = PlanField(cloud.points, voxel_, samples_);
  return e;
}

int Layout::AddReference(const Cloud& reference) {
  refs_.push_back(Append(reference, "reference"));
  return static_cast<int>(refs_.size()) - 1;
}

void Layout::ClearReferences() {
  refs_.clear();
  Compact();  // keeps only the target; dirty from 0, so devices refill (and re-make fields)
}

void Layout::SetTarget(const Cloud& target) {
  if (target_.count > 0) {
    garbage_ += 8 * static_cast<size_t>(target_.count) + (target_.field >= 0 ? target_.info.bytes / 4 : 0);
  }
  target_ = Append(target, "target");
  if (garbage_ > data_.size() / 2) Compact();
}

void Layout::SetBatchTargets(const std::vector<Cloud>& targets) {
  for (const Entry& e : batch_) garbage_ += 8 * static_cast<size_t>(e.count);
  batch_.clear();
  for (const Cloud& t : targets) batch_.push_back(Append(t, "batch target"));
  if (garbage_ > data_.size() / 2) Compact();
}

void Layout::Compact() {
  std::vector<float> old;
  old.swap(data_);
  auto move = [&](Entry& e) {
    e.points = AppendFloats(old.data() + e.points, 4 * static_cast<size_t>(e.count));
    e.normals = AppendFloats(old.data() + e.normals, 4 * static_cast<size_t>(e.count));
    if (e.field >= 0) e.field = static_cast<long>(AppendFloats(old.data() + e.field, e.info.bytes / 4));
    e.pending = e.on_device && e.field >= 0;  // the whole buffer is re-uploaded: compute it again
  };
  for (Entry& e : refs_) move(e);
  if (target_.count > 0) move(target_);
  for (Entry& e : batch_) move(e);
  garbage_ = 0;
  dirty_from_ = 0;
}

void Layout::BuildField(Entry& e, DeviceBuildPolicy policy, const void* self, double reach) {
  if (policy && policy(e.info, e.count, self)) {
    if (e.info.bytes > kMaxFieldBytes) fitness::BuildField({}, e.info, 1);  // the same refusal (75)
    std::vector<float> zeros(e.info.bytes / 4, 0.0f);
    e.field = static_cast<long>(AppendFloats(zeros.data(), zeros.size()));
    e.on_device = true;
    e.pending = true;
    return;
  }
  std::vector<Point> pts(e.count);
  for (int i = 0; i < e.count; ++i) {
    const float* p = data_.data() + e.points + 4 * static_cast<size_t>(i);
    pts[i] = Point(p[0], p[1], p[2]);
  }
  std::vector<float> field = fitness::BuildField(pts, e.info, threads_, reach);
  e.field = static_cast<long>(AppendFloats(field.data(), field.size()));
  e.reach = reach;
}

void Layout::EnsureFields(bool reference_centric, DeviceBuildPolicy policy, const void* self,
                          double tau) {
  if (reference_centric) {
    // A margin of two voxel diagonals (see BuildField) and a hair for the float voxel.
    const double diagonals = 2.0 * std::sqrt(3.0) * double(target_.info.voxel);
    const double reach = tau > 0 ? (tau + diagonals) * (1.0 + 1e-6) : 0.0;
    if (target_.count > 0 && target_.field >= 0 && target_.reach > 0 &&
        (reach == 0 || reach > target_.reach)) {  // built for a smaller tau: build it again
      garbage_ += target_.info.bytes / 4;
      target_.field = -1;
    }
    if (target_.count > 0 && target_.field < 0) BuildField(target_, policy, self, reach);
  } else {
    for (Entry& e : refs_) {
      if (e.field < 0) BuildField(e, policy, self);
    }
  }
}

void Layout::MarkDeviceFieldsStale() {
  for (Entry& e : refs_) e.pending = e.on_device && e.field >= 0;
  target_.pending = target_.on_device && target_.field >= 0;
}

std::vector<Layout::PendingField> Layout::TakePendingFields() {
  std::vector<PendingField> out;
  auto take = [&](Entry& e) {
    if (!e.pending) return;
    out.push_back({static_cast<size_t>(e.field), e.points, e.count, e.info});
    e.pending = false;
  };
  for (Entry& e : refs_) take(e);
  if (target_.count > 0) take(target_);
  return out;
}

void Layout::MakeJobs(const std::vector<PoseQuery>& queries, bool reference_centric,
                      bool visibility, std::vector<evorec_job>& jobs, int& max_query,
                      int batch_target) const {
  if (batch_target >= 0 && reference_centric)
    Fail(ExitCode::kSoftware,
         "fitness: batch targets have no field; reference-centric jobs run over the target");
  if (batch_target >= static_cast<int>(batch_.size())) {
    Fail(ExitCode::kSoftware, "fitness: jobs over batch target " + std::to_string(batch_target) +
                                  " asked for, but " + std::to_string(batch_.size()) +
                                  " are uploaded");
  }
  const Entry& target = batch_target >= 0 ? batch_[size_t(batch_target)] : target_;
  if (target.count == 0) Fail(ExitCode::kSoftware, "fitness: evaluate called before SetTarget");
  jobs.assign(queries.size(), evorec_job{});
  max_query = 0;
  for (size_t j = 0; j < queries.size(); ++j) {
    const PoseQuery& q = queries[j];
    if (q.reference < 0 || q.reference >= static_cast<int>(refs_.size())) {
      Fail(ExitCode::kSoftware, "fitness: query " + std::to_string(j) + " names reference " +
                                    std::to_string(q.reference) + ", but " +
                                    std::to_string(refs_.size()) + " are uploaded");
    }
    const Entry& ref = refs_[q.reference];
    const Entry& query = reference_centric ? ref : target;
    const Entry& data = reference_centric ? target : ref;
    evorec_job& job = jobs[j];
    if (reference_centric) {
      for (int i = 0; i < 9; ++i) job.r[i] = q.R[i];
      for (int i = 0; i < 3; ++i) job.t[i] = q.t[i];
      if (visibility && !ref.has_normals) {
        Fail(ExitCode::kDataErr, "fitness: reference " + std::to_string(q.reference) +
                                     " has no normals, which the visibility test needs; hint: estimate normals or turn visibility off");
      }
    } else {
      // M^-1: p_ref = R^T (p - t), computed in double from the float pose.
      for (int r = 0; r < 3; ++r) {
        double s = 0;
        for (int c = 0; c < 3; ++c) {
          job.r[3 * r + c] = q.R[3 * c + r];
          s += static_cast<double>(q.R[3 * c + r]) * q.t[c];
        }
        job.t[r] = static_cast<float>(-s);
      }
    }
    job.query_offset = static_cast<int>(query.points / 4);
    job.query_count = query.count;
    job.normal_offset = reference_centric ? static_cast<int>(query.normals / 4) : -1;
    job.data_offset = static_cast<int>(data.points / 4);
    job.data_count = data.count;
    job.field_offset = static_cast<int>(data.field);
    for (int i = 0; i < 3; ++i) {
      job.dims[i] = data.info.dims[i];
      job.origin[i] = data.info.origin[i];
    }
    job.voxel = data.info.voxel;
    job.inv_voxel = 1.0f / data.info.voxel;
    job.texture = -1;
    job.texture_scale = 1.0f;
    max_query = std::max(max_query, query.count);
  }
}

FieldInfo Layout::ReferenceField(int reference) const {
  if (reference < 0 || reference >= static_cast<int>(refs_.size())) return {};
  return refs_[reference].info;
}

FieldInfo Layout::TargetField() const { return target_.count > 0 ? target_.info : FieldInfo{}; }

}  // namespace evorec::fitness
