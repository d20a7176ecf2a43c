// Exact field construction: one nearest-neighbour query per sample in a small kd-tree; walking a
// row, the previous sample's neighbour gives a tight starting bound, so most queries touch a leaf
// or two.
#include "fitness/field_builder.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/deadline.h"
#include "core/interrupt.h"

namespace evorec::fitness {
namespace {

constexpr int kLeafSize = 12;

class KdTree {
 public:
  explicit KdTree(const std::vector<Point>& points) : points_(points) {
    index_.resize(points.size());
    std::iota(index_.begin(), index_.end(), 0);
    Build(0, static_cast<int>(index_.size()));
    for (int i : index_) {
      xyz_.push_back(points[i].x());
      xyz_.push_back(points[i].y());
      xyz_.push_back(points[i].z());
    }
  }
  /// Squared distance to the nearest point; `seed` is the index (into xyz_) of a candidate.
  float Nearest(float x, float y, float z, int& seed) const {
    float best = D2(seed, x, y, z);
    Search(0, x, y, z, best, seed);
    return best;
  }

 private:
  struct Node {
    int begin, end, left = -1, right = -1, dim = 0;
    float split = 0;
  };
  float D2(int i, float x, float y, float z) const {
    float dx = xyz_[3 * i] - x, dy = xyz_[3 * i + 1] - y, dz = xyz_[3 * i + 2] - z;
    return dx * dx + dy * dy + dz * dz;
  }
  int Build(int begin, int end) {
    int id = static_cast<int>(nodes_.size());
    nodes_.push_back({begin, end});
    if (end - begin <= kLeafSize) return id;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
    for (int i = begin; i < end; ++i) {
      lo = lo.cwiseMin(points_[index_[i]]);
      hi = hi.cwiseMax(points_[index_[i]]);
    }
    int dim;
    (hi - lo).maxCoeff(&dim);
    int mid = (begin + end) / 2;
    std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                     [&](int a, int b) { return points_[a][dim] < points_[b][dim]; });
    float split = points_[index_[mid]][dim];
    int left = Build(begin, mid);
    int right = Build(mid, end);
    nodes_[id].left = left;
    nodes_[id].right = right;
    nodes_[id].dim = dim;
    nodes_[id].split = split;
    return id;
  }
  void Search(int id, float x, float y, float z, float& best, int& arg) const {
    const Node& n = nodes_[id];
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        float d = D2(i, x, y, z);
        if (d < best) {
          best = d;
          arg = i;
        }
      }
      return;
    }
    float q = n.dim == 0 ? x : (n.dim == 1 ? y : z);
    float diff = q - n.split;
    int near = diff < 0 ? n.left : n.right, far = diff < 0 ? n.right : n.left;
    Search(near, x, y, z, best, arg);
    if (diff * diff < best) Search(far, x, y, z, best, arg);
  }
  const std::vector<Point>& points_;
  std::vector<int> index_;
  std::vector<float> xyz_;
  std::vector<Node> nodes_;
};

}  // namespace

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

std::vector<float> BuildField(const std::vector<Point>& points, const FieldInfo& info, int threads) {
  if (info.bytes > kMaxFieldBytes) {
    std::ostringstream m;
    m << "field: " << info.dims[0] << "x" << info.dims[1] << "x" << info.dims[2] << " samples at voxel "
      << info.voxel << " m need " << info.bytes << " bytes, over the limit of " << kMaxFieldBytes
      << "; hint: pass a larger field voxel or use the exact strategy";
    Fail(ExitCode::kTempFail, m.str());
  }
  KdTree tree(points);
  const int nx = info.dims[0], ny = info.dims[1], nz = info.dims[2];
  std::vector<float> field(static_cast<size_t>(nx) * ny * nz);
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, nz);
  auto work = [&](int t) {
    int seed = 0;
    // SIGINT/SIGTERM or the run's time budget: per slice
    for (int z = t; z < nz && !Interrupted() && !RunDeadlinePassed(); z += threads) {
      for (int y = 0; y < ny; ++y) {
        float* row = field.data() + (static_cast<size_t>(z) * ny + y) * nx;
        for (int x = 0; x < nx; ++x) {
          row[x] = tree.Nearest(info.origin[0] + x * info.voxel, info.origin[1] + y * info.voxel,
                                info.origin[2] + z * info.voxel, seed);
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
