// Exact field construction: one nearest-neighbour query per sample in the geometry layer's
// kd-tree; walking a row, the previous sample's neighbour gives a tight starting bound (its
// distance to this sample), so most queries touch a leaf or two.
#include "fitness/field_builder.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <thread>

#include "core/deadline.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "geometry/neighbours.h"

namespace evorec::fitness {

FieldInfo PlanField(const std::vector<Point>& points, float voxel) {
  if (points.empty()) Fail(ExitCode::kDataErr, "field: the cloud is empty; expected at least one point");
  Bounds b = ComputeBounds(points);
  Eigen::Vector3d ext = b.Extent();
  double longest = std::max(ext.maxCoeff(), 1e-3);  // a single point still gets a 1 mm box
  double margin = kFieldMarginFraction * longest;
  double h = voxel > 0 ? voxel : (longest + 2 * margin) / (kDefaultFieldSamples - 1);
  if (voxel > 0) margin = std::max(margin, 2.0 * h);
  FieldInfo info;
  info.voxel = static_cast<float>(h);
  size_t samples = 1;
  for (int i = 0; i < 3; ++i) {
    info.origin[i] = static_cast<float>(b.min[i] - margin);
    double n = std::ceil((ext[i] + 2 * margin) / h - 1e-6) + 1;
    if (n > 1e6) n = 1e6;  // the byte check below refuses such a field anyway
    info.dims[i] = std::max(2, static_cast<int>(n));
    samples *= static_cast<size_t>(info.dims[i]);
  }
  info.bytes = samples * sizeof(float);
  return info;
}

std::vector<float> BuildField(const std::vector<Point>& points, const FieldInfo& info, int threads,
                              double reach) {
  if (info.bytes > kMaxFieldBytes) {
    std::ostringstream m;
    m << "field: " << info.dims[0] << "x" << info.dims[1] << "x" << info.dims[2] << " samples at voxel "
      << info.voxel << " m need " << info.bytes << " bytes, over the limit of " << kMaxFieldBytes
      << "; hint: pass a larger field voxel or use the exact strategy";
    Fail(ExitCode::kTempFail, m.str());
  }
  const geometry::KdTree tree(points);
  const int nx = info.dims[0], ny = info.dims[1], nz = info.dims[2];
  std::vector<float> field(static_cast<size_t>(nx) * ny * nz);
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, nz);
  auto work = [&](int t) {
    int seed = -1;  // the previous sample's nearest point
    // SIGINT/SIGTERM or the run's time budget: per slice
    for (int z = t; z < nz && !Interrupted() && !RunDeadlinePassed(); z += threads) {
      for (int y = 0; y < ny; ++y) {
        float* row = field.data() + (static_cast<size_t>(z) * ny + y) * nx;
        for (int x = 0; x < nx; ++x) {
          const Eigen::Vector3d q(info.origin[0] + x * info.voxel, info.origin[1] + y * info.voxel,
                                  info.origin[2] + z * info.voxel);
          // The previous neighbour lies within this bound (a hair wider than its distance, so
          // the square root's rounding cannot exclude it).
          double bound =
              seed < 0
                  ? geometry::NeighbourSearch::kUnbounded
                  : std::sqrt(geometry::SquaredDistance(q, points[size_t(seed)].cast<double>())) *
                        (1.0 + 1e-9);
          const bool capped = reach > 0 && reach < bound;
          if (capped) bound = reach;
          double d2 = 0.0;
          const int found = tree.Nearest(q, &d2, bound);
          if (found >= 0) {
            seed = found;
          } else if (capped) {
            d2 = reach * reach;  // nothing within reach (the seed stays a valid bound)
          } else {
            seed = tree.Nearest(q, &d2);
          }
          row[x] = static_cast<float>(d2);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  // A field cut short must never be used: stop the run here (exit 130, nothing written).
  if (Interrupted()) Fail(ExitCode::kInterrupted, "interrupted while building a distance field");
  if (RunDeadlinePassed()) throw DeadlinePassed();
  return field;
}

}  // namespace evorec::fitness
