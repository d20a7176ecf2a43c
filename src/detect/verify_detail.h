// Verification's internals shared by verify.cpp and continuation.cpp (not a public API).
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "detect/verify.h"

namespace evorec::detect::detail {

// Membership marks over scene indices, one set per thread and reused across calls (an epoch
// stamp instead of clearing): the explained and clutter sets are unions of tens of thousands
// of overlapping radius queries, which sorting and deduplicating cost far more than marking.
struct Marks {
  std::vector<uint32_t> stamp;
  uint32_t epoch = 0;
  void Begin(size_t n) {
    if (stamp.size() < n) stamp.assign(n, 0);
    if (++epoch == 0) std::fill(stamp.begin(), stamp.end(), 0), epoch = 1;
  }
  bool Insert(int i) {
    uint32_t& s = stamp[size_t(i)];
    if (s == epoch) return false;
    s = epoch;
    return true;
  }
  bool Has(int i) const { return stamp[size_t(i)] == epoch; }
};

/// The model point nearest each explained scene point (valid where the explained marks have it).
struct Owner {
  std::vector<int> index;
  std::vector<double> d2;
  void Resize(size_t n) {
    if (index.size() < n) index.resize(n), d2.resize(n);
  }
};

/// The removed support points within clutter_radius of q, each counted once per hypothesis (in
/// `seen`), where the posed model's surface at q (normal nq) lies in the support plane
/// (VerifyContext::support).
double SupportClutter(const Eigen::Vector3d& q, const Eigen::Vector3d& nq, const VerifyContext& ctx,
                      Marks& seen);

/// The components (VerifyContext::labels) of the explained points, sorted; empty without labels.
std::vector<int> ExplainedComponents(const VerifyContext& ctx, const Evidence& e);

/// The clutter term with the continuation rule (VerifyContext::normals and
/// continuation_radius set): see VerifyContext. `owner` holds the nearest point of `model`
/// to each explained scene point.
double ContinuationClutter(const Cloud& model, const Pose& pose, const VerifyContext& ctx,
                           const Cloud& shell_model, const Marks& explained, const Owner& owner,
                           const Evidence& e);

}  // namespace evorec::detect::detail
