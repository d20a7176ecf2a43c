// The batched grid ICP's common half: grids per reference, the kernel's runs, and the CPU
// reference (geometry::Icp itself, in double precision).
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "fitness/backend_base.h"

namespace evorec::fitness {

void BackendBase::SetReferenceGrid(int reference, const std::vector<Point>& points,
                                   std::shared_ptr<const geometry::ClosestPointGrid> grid) {
  if (reference < 0) throw std::invalid_argument("SetReferenceGrid: reference index < 0");
  if (icp_refs_.size() <= size_t(reference)) icp_refs_.resize(size_t(reference) + 1);
  icp_refs_[size_t(reference)] = {points, std::move(grid)};
  cells_stale_ = true;
}

std::vector<geometry::IcpResult> BackendBase::RunGridIcp(const std::vector<Point>& target,
                                                         const std::vector<IcpStart>& starts,
                                                         const GridIcpOptions& options) {
  geometry::IcpOptions o;
  o.pairing = geometry::Pairing::kTargetToModel;
  o.max_iterations = options.max_iterations;
  o.min_improvement = options.min_improvement;
  o.min_pairs = size_t(std::max(0, options.min_pairs));
  for (const IcpStart& s : starts) CheckStart(s);
  std::vector<geometry::IcpResult> out;
  out.reserve(starts.size());
  for (const IcpStart& s : starts) {
    const IcpReference& ref = icp_refs_[size_t(s.reference)];
    o.grid = ref.grid.get();
    out.push_back(geometry::Icp({ref.points, target, nullptr}, s.pose, o));
  }
  return out;
}

void BackendBase::PackCells() {
  cells_.clear();
  icp_points_.clear();
  grid_runs_.assign(icp_refs_.size(), evorec_icp_run{});
  for (size_t r = 0; r < icp_refs_.size(); ++r) {
    const IcpReference& ref = icp_refs_[r];
    if (!ref.grid || ref.grid->empty()) continue;
    evorec_icp_run& g = grid_runs_[r];
    g.grid_offset = int(cells_.size());
    ref.grid->Export(g.origin, g.inv_cell, g.dims, cells_);
    g.ref_offset = int(icp_points_.size() / 4);
    g.ref_count = int(ref.points.size());
    const std::vector<float> packed = Float4(ref.points);
    icp_points_.insert(icp_points_.end(), packed.begin(), packed.end());
  }
  cells_stale_ = false;
  cells_changed_ = true;
}

const std::vector<int32_t>& BackendBase::GridCells(bool* changed) {
  if (cells_stale_) PackCells();
  if (changed) *changed = cells_changed_;
  cells_changed_ = false;
  return cells_;
}

void BackendBase::CheckStart(const IcpStart& s) const {
  const int r = s.reference;
  if (r < 0 || size_t(r) >= icp_refs_.size() || !icp_refs_[size_t(r)].grid ||
      icp_refs_[size_t(r)].grid->empty())
    throw std::invalid_argument("RunGridIcp: reference " + std::to_string(r) + " has no grid");
}

std::vector<evorec_icp_run> BackendBase::IcpRuns(const std::vector<IcpStart>& starts) {
  for (const IcpStart& s : starts) CheckStart(s);
  if (cells_stale_) PackCells();
  std::vector<evorec_icp_run> runs;
  runs.reserve(starts.size());
  for (const IcpStart& s : starts) {
    const int r = s.reference;
    evorec_icp_run run = grid_runs_[size_t(r)];
    const PoseQuery q = QueryFor(r, s.pose);
    std::copy(q.R, q.R + 9, run.r);
    std::copy(q.t, q.t + 3, run.t);
    runs.push_back(run);
  }
  return runs;
}

std::vector<float> BackendBase::Float4(const std::vector<Point>& points) {
  std::vector<float> out(4 * points.size(), 0.0f);
  for (size_t i = 0; i < points.size(); ++i)
    for (int a = 0; a < 3; ++a) out[4 * i + size_t(a)] = points[i][a];
  return out;
}

std::vector<geometry::IcpResult> BackendBase::FromDevice(const std::vector<evorec_icp_out>& out) {
  std::vector<geometry::IcpResult> results;
  results.reserve(out.size());
  for (const evorec_icp_out& o : out) results.push_back(FromDevice(o));
  return results;
}

geometry::IcpResult BackendBase::FromDevice(const evorec_icp_out& o) {
  geometry::IcpResult r;
  Eigen::Matrix3d R;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) R(a, b) = o.r[3 * a + b];
    r.pose.t[a] = o.t[a];
  }
  r.pose.R = Eigen::Quaterniond(R).normalized().toRotationMatrix();  // orthonormal in double
  r.fitness = o.fitness >= EVOREC_FAR ? std::numeric_limits<double>::infinity() : o.fitness;
  r.iterations = o.iterations;
  r.pairs = size_t(o.pairs);
  return r;
}

}  // namespace evorec::fitness
