#include "cli/cloud_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace evorec::cli {
namespace {

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g m", v);
  return buf;
}

// Finite points with the same coordinates as another one.
size_t Duplicates(std::vector<Eigen::Vector3d> p) {
  const auto less = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(p.begin(), p.end(), less);
  size_t d = 0;
  for (size_t i = 1; i < p.size(); ++i) d += p[i] == p[i - 1];
  return d;
}

}  // namespace

std::vector<std::string> CheckCloudGeometry(const Cloud& cloud, const std::string& what) {
  std::vector<std::string> warnings;
  std::vector<Eigen::Vector3d> in_range;
  size_t finite = 0;
  double largest = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = Absolute(cloud, i);
    if (!p.allFinite()) continue;
    ++finite;
    const double m = p.cwiseAbs().maxCoeff();
    largest = std::max(largest, m);
    if (m <= kMaxCoordinate) in_range.push_back(p);
  }
  const size_t beyond = finite - in_range.size();
  if (beyond > 0 && in_range.empty())
    Fail(ExitCode::kDataErr, what + ": all " + std::to_string(finite) +
                                 " finite points have coordinates beyond the supported range (|x| <= " +
                                 Metres(kMaxCoordinate) + "; the largest is " + Metres(largest) +
                                 "); hint: check the units, or subtract the scan's origin");
  if (beyond > 0)
    warnings.push_back(what + ": " + std::to_string(beyond) + " of " + std::to_string(finite) +
                       " points lie beyond the supported range (|x| <= " + Metres(kMaxCoordinate) +
                       ", up to " + Metres(largest) + "); they are dropped as out of range");
  if (in_range.size() < 2) return warnings;
  Eigen::Vector3d lo = in_range[0], hi = in_range[0];
  for (const Eigen::Vector3d& p : in_range) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).maxCoeff();
  const size_t dup = Duplicates(in_range);
  if (extent == 0) {
    warnings.push_back(what + ": all " + std::to_string(in_range.size()) +
                       " points are identical: no shape, so no pose can be told");
  } else if (extent < 1e-6) {
    warnings.push_back(what + ": spans only " + Metres(extent) +
                       " (below 1 micrometre): the pose is undetermined at this scale; check the "
                       "units (metres expected)");
  }
  if (extent > 0 && dup * 10 >= in_range.size())
    warnings.push_back(what + ": " + std::to_string(dup) + " of " + std::to_string(in_range.size()) +
                       " points are duplicates (same coordinates as another point)");
  return warnings;
}

}  // namespace evorec::cli
