// Exact field construction on the geometry layer's kd-tree: one radius query per block of
// samples, then a vectorized brute force over the block's candidates.
#include "fitness/field_builder.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <thread>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "core/deadline.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "geometry/neighbours.h"

namespace evorec::fitness {

FieldInfo PlanField(const std::vector<Point>& points, float voxel, int samples) {
  if (points.empty())
    Fail(ExitCode::kDataErr, "field: the cloud is empty; expected at least one point");
  Bounds b = ComputeBounds(points);
  Eigen::Vector3d ext = b.Extent();
  double longest = std::max(ext.maxCoeff(), 1e-3);  // a single point still gets a 1 mm box
  double margin = kFieldMarginFraction * longest;
  double h = voxel > 0 ? voxel : (longest + 2 * margin) / (std::max(2, samples) - 1);
  if (voxel > 0) margin = std::max(margin, 2.0 * h);
  FieldInfo info;
  info.voxel = static_cast<float>(h);
  size_t total = 1;
  for (int i = 0; i < 3; ++i) {
    info.origin[i] = static_cast<float>(b.min[i] - margin);
    double n = std::ceil((ext[i] + 2 * margin) / h - 1e-6) + 1;
    if (n > 1e6) n = 1e6;  // the byte check below refuses such a field anyway
    info.dims[i] = std::max(2, static_cast<int>(n));
    total *= static_cast<size_t>(info.dims[i]);
  }
  info.bytes = total * sizeof(float);
  return info;
}

namespace {

/// The edge of the cubes of samples that share one candidate list (see BuildField's comment),
/// a multiple of 4 (the row kernels' width). On the six Stanford models 8 beat 4 and 16 at 128
/// samples per side (0.77 CPU-s against ~1.0 for 16) and tied with 4 at 64.
constexpr int kBlock = 8;

/// Candidates of one block, nearest to its centre first, as separate coordinate arrays.
struct Candidates {
  std::vector<double> x, y, z, r;  ///< coordinates and distance to the block centre
  void Take(const std::vector<Point>& points, const std::vector<geometry::Neighbour>& found) {
    const size_t n = found.size();
    x.resize(n), y.resize(n), z.resize(n), r.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const Point& p = points[size_t(found[k].index)];
      x[k] = double(p.x()), y[k] = double(p.y()), z[k] = double(p.z());
      r[k] = std::sqrt(found[k].dist2);
    }
  }
};

/// Squared distances of four samples of one row (x coordinates qx, shared qy, qz) to their
/// nearest candidates: `best` lowered lane by lane. Candidates are walked nearest-to-centre
/// first and the walk stops once a candidate's distance to the centre, less `reach_row` (the
/// row's farthest sample from the centre), exceeds every lane's best distance: by the triangle
/// inequality no later candidate is nearer to any lane. d2 = dx dx + dy dy + dz dz in that order
/// (geometry::SquaredDistance, no FMA), so every lane's minimum is the kd-tree's to the bit.
void RowScalar(const Candidates& c, const double* qx, double qy, double qz, double reach_row,
               double* best) {
  const size_t n = c.x.size();
  for (size_t k = 0; k < n; ++k) {
    if ((k & 7) == 0) {
      const double worst = std::max(std::max(best[0], best[1]), std::max(best[2], best[3]));
      if (c.r[k] > (std::sqrt(worst) + reach_row) * (1.0 + 1e-9) + 1e-12) return;
    }
    const double dy = qy - c.y[k], dz = qz - c.z[k];
    const double yy = dy * dy, zz = dz * dz;
    for (int l = 0; l < 4; ++l) {
      const double dx = qx[l] - c.x[k];
      const double d2 = dx * dx + yy + zz;
      if (d2 < best[l]) best[l] = d2;
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
/// RowScalar with the four lanes in one AVX register: the same operations, the same minimum.
__attribute__((target("avx2"))) void RowAvx2(const Candidates& c, const double* qx, double qy,
                                             double qz, double reach_row, double* best) {
  const size_t n = c.x.size();
  const __m256d x = _mm256_loadu_pd(qx);
  __m256d b = _mm256_loadu_pd(best);
  for (size_t k = 0; k < n; ++k) {
    if ((k & 7) == 0) {
      const __m128d h = _mm_max_pd(_mm256_castpd256_pd128(b), _mm256_extractf128_pd(b, 1));
      const double worst = std::max(_mm_cvtsd_f64(h), _mm_cvtsd_f64(_mm_unpackhi_pd(h, h)));
      if (c.r[k] > (std::sqrt(worst) + reach_row) * (1.0 + 1e-9) + 1e-12) break;
    }
    const double dy = qy - c.y[k], dz = qz - c.z[k];
    const __m256d dx = _mm256_sub_pd(x, _mm256_set1_pd(c.x[k]));
    const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_set1_pd(dy * dy)),
                                     _mm256_set1_pd(dz * dz));
    b = _mm256_min_pd(d2, b);  // d2 < b ? d2 : b (no NaN here)
  }
  _mm256_storeu_pd(best, b);
}
#endif

using RowFn = void (*)(const Candidates&, const double*, double, double, double, double*);

RowFn PickRow() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2")) return RowAvx2;
#endif
  return RowScalar;
}

/// The sample coordinate along `axis`, as BuildField has always computed it (in float).
double Sample(const FieldInfo& info, int axis, int i) {
  return double(info.origin[axis] + float(i) * info.voxel);
}

/// Fills the block whose first sample is (x0, y0, z0) (clipped to the field).
void FillBlock(const std::vector<Point>& points, const geometry::KdTree& tree,
               const FieldInfo& info, int x0, int y0, int z0, double reach, RowFn row,
               std::vector<geometry::Neighbour>& found, Candidates& cand, float* field) {
  const int nx = info.dims[0], ny = info.dims[1], nz = info.dims[2];
  const int block = kBlock, last = block - 1;
  const Eigen::Vector3d lo(Sample(info, 0, x0), Sample(info, 1, y0), Sample(info, 2, z0));
  const Eigen::Vector3d hi(Sample(info, 0, x0 + last), Sample(info, 1, y0 + last),
                           Sample(info, 2, z0 + last));
  // Float sample coordinates grow monotonically with the index: the block's samples lie in the
  // box [lo, hi], within `half` of its centre.
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double half = 0.5 * (hi - lo).norm() * (1.0 + 1e-9) + 1e-12;
  const double reach2 = reach * reach;
  double dc2 = 0.0;
  const bool capped = reach > 0;
  const bool any = tree.Nearest(centre, &dc2, capped ? reach + half : 1e300) >= 0;
  // The nearest point p* of a sample q lies within d(q) + half <= d(centre) + 2 half of the
  // centre; with a reach, points farther than reach + half only give values above reach^2.
  double radius = std::sqrt(dc2) + 2.0 * half;
  if (capped) radius = std::min(radius, reach + half);
  found.clear();
  if (any) tree.Radius(centre, radius * (1.0 + 1e-9) + 1e-12, found);
  cand.Take(points, found);
  const double reach_bound = std::nextafter(reach2, INFINITY);  // the kd-tree's bound at reach
  for (int z = z0; z < std::min(z0 + block, nz); ++z) {
    const double qz = Sample(info, 2, z);
    for (int y = y0; y < std::min(y0 + block, ny); ++y) {
      const double qy = Sample(info, 1, y);
      float* out = field + (static_cast<size_t>(z) * ny + y) * nx;
      for (int x4 = x0; x4 < std::min(x0 + block, nx); x4 += 4) {  // four samples at a time
        double qx[4], best[4];
        double reach_row = 0.0;
        for (int l = 0; l < 4; ++l) {
          qx[l] = Sample(info, 0, x4 + l);
          best[l] = INFINITY;
          reach_row = std::max(reach_row, (Eigen::Vector3d(qx[l], qy, qz) - centre).norm());
        }
        if (!cand.x.empty()) row(cand, qx, qy, qz, reach_row, best);
        for (int l = 0; l < 4 && x4 + l < nx; ++l) {
          double d2 = best[l];
          if (capped && !(d2 <= reach_bound)) d2 = reach2;  // nothing within reach
          out[x4 + l] = static_cast<float>(d2);
        }
      }
    }
  }
}

}  // namespace

// Blocks of 8^3 samples: the kd-tree finds the block centre's nearest distance d_c and then
// every point within d_c + 2 h of the centre (h the block's half diagonal), which holds each
// sample's nearest point; the samples are then brute-forced over that list four at a time, in
// double, so every value is the exact nearest squared distance rounded once to float, as the
// per-sample kd-tree query gave it before (0.35x its CPU on the six Stanford models at 128
// samples per side: evorec-bench recognize-cpu).
std::vector<float> BuildField(const std::vector<Point>& points, const FieldInfo& info, int threads,
                              double reach, bool simd) {
  if (info.bytes > kMaxFieldBytes) {
    std::ostringstream m;
    m << "field: " << info.dims[0] << "x" << info.dims[1] << "x" << info.dims[2]
      << " samples at voxel " << info.voxel << " m need " << info.bytes
      << " bytes, over the limit of " << kMaxFieldBytes
      << "; hint: pass a larger field voxel or use the exact strategy";
    Fail(ExitCode::kTempFail, m.str());
  }
  const geometry::KdTree tree(points);
  const int nx = info.dims[0], ny = info.dims[1], nz = info.dims[2];
  std::vector<float> field(static_cast<size_t>(nx) * ny * nz);
  const int block = kBlock;
  const int slabs = (nz + block - 1) / block;
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, slabs);
  const RowFn row = simd ? PickRow() : RowScalar;
  auto work = [&](int t) {
    std::vector<geometry::Neighbour> found;
    Candidates cand;
    // SIGINT/SIGTERM or the run's time budget: per slab of blocks
    for (int s = t; s < slabs && !Interrupted() && !RunDeadlinePassed(); s += threads)
      for (int y = 0; y < ny; y += block)
        for (int x = 0; x < nx; x += block)
          FillBlock(points, tree, info, x, y, s * block, reach, row, found, cand, field.data());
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
