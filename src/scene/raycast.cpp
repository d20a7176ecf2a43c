// A binary BVH (median split on the widest centroid axis, <= 4 triangles a leaf), traversed
// near child first with a shrinking t_max; geometry::RayTriangle for the triangles.
#include "scene/raycast.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry/ray_triangle.h"

namespace evorec::scene {
namespace {

constexpr uint32_t kLeafSize = 4;
constexpr double kMinT = 1e-9;

// Slab test; the boxes are float, padded outward by their own rounding.
bool BoxHit(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const Eigen::Vector3d& o,
            const Eigen::Vector3d& inv, double t_max, double* t_enter) {
  double t0 = 0.0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    double a = (double(lo[k]) - o[k]) * inv[k], b = (double(hi[k]) - o[k]) * inv[k];
    if (a > b) std::swap(a, b);
    if (std::isnan(a)) a = -1e300;  // 0 * inf: the ray lies in the slab's plane
    if (std::isnan(b)) b = 1e300;
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  *t_enter = t0;
  return true;
}

}  // namespace

void RayCaster::Add(const std::vector<Eigen::Vector3d>& v,
                    const std::vector<std::array<uint32_t, 3>>& faces, uint32_t owner) {
  for (const auto& f : faces) {
    const Tri t{v[f[0]], v[f[1]] - v[f[0]], v[f[2]] - v[f[0]], owner};
    if (t.e1.cross(t.e2).squaredNorm() > 0.0) tris_.push_back(t);
  }
  owner_count_ = std::max(owner_count_, owner + 1);
}

void RayCaster::Build() {
  std::vector<Eigen::Vector3d> centres(tris_.size());
  for (size_t i = 0; i < tris_.size(); ++i)
    centres[i] = tris_[i].a + (tris_[i].e1 + tris_[i].e2) / 3.0;
  nodes_.clear();
  nodes_.reserve(2 * tris_.size() / kLeafSize + 2);
  nodes_.resize(1);
  BuildNode(0, 0, uint32_t(tris_.size()), centres, 0);
}

void RayCaster::BuildNode(uint32_t id, uint32_t first, uint32_t count,
                          std::vector<Eigen::Vector3d>& centres, int depth) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo, clo = lo, chi = hi;
  for (uint32_t i = first; i < first + count; ++i) {
    const Tri& t = tris_[i];
    for (const Eigen::Vector3d& p : {t.a, Eigen::Vector3d(t.a + t.e1), Eigen::Vector3d(t.a + t.e2)})
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    clo = clo.cwiseMin(centres[i]), chi = chi.cwiseMax(centres[i]);
  }
  const Eigen::Vector3d pad =
      1e-6 * (Eigen::Vector3d::Ones() + hi.cwiseAbs().cwiseMax(lo.cwiseAbs()));
  nodes_[id].lo = (lo - pad).cast<float>();
  nodes_[id].hi = (hi + pad).cast<float>();
  if (count <= kLeafSize || depth > 60) {
    nodes_[id].first = first;
    nodes_[id].count = count;
    return;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  std::vector<uint32_t> order(count);
  std::iota(order.begin(), order.end(), first);
  const uint32_t half = count / 2;
  // Ties broken by index so the tree does not depend on the library's nth_element.
  std::nth_element(order.begin(), order.begin() + half, order.end(), [&](uint32_t a, uint32_t b) {
    return centres[a][axis] < centres[b][axis] || (centres[a][axis] == centres[b][axis] && a < b);
  });
  std::vector<Tri> tris(count);
  std::vector<Eigen::Vector3d> cs(count);
  for (uint32_t k = 0; k < count; ++k) tris[k] = tris_[order[k]], cs[k] = centres[order[k]];
  std::copy(tris.begin(), tris.end(), tris_.begin() + first);
  std::copy(cs.begin(), cs.end(), centres.begin() + first);
  const uint32_t left = uint32_t(nodes_.size());
  nodes_.resize(left + 2);
  nodes_[id].first = left;
  nodes_[id].count = 0;
  BuildNode(left, first, half, centres, depth + 1);
  BuildNode(left + 1, first + half, count - half, centres, depth + 1);
}

template <typename Visit>
void RayCaster::Traverse(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double* t_max,
                         Visit visit) const {
  if (nodes_.empty() || tris_.empty()) return;
  const Eigen::Vector3d inv = dir.cwiseInverse();
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  double enter;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (!BoxHit(n.lo, n.hi, o, inv, *t_max, &enter)) continue;
    if (n.count > 0) {
      for (uint32_t i = n.first; i < n.first + n.count; ++i)
        if (!visit(i)) return;
      continue;
    }
    double ea = 0, eb = 0;
    const bool ha = BoxHit(nodes_[n.first].lo, nodes_[n.first].hi, o, inv, *t_max, &ea);
    const bool hb = BoxHit(nodes_[n.first + 1].lo, nodes_[n.first + 1].hi, o, inv, *t_max, &eb);
    // Push the far child first so the near one is searched first.
    if (ha && hb) {
      stack[top++] = ea <= eb ? n.first + 1 : n.first;
      stack[top++] = ea <= eb ? n.first : n.first + 1;
    } else if (ha) {
      stack[top++] = n.first;
    } else if (hb) {
      stack[top++] = n.first + 1;
    }
  }
}

RayHit RayCaster::HitOn(uint32_t tri, double t, const Eigen::Vector3d& dir) const {
  RayHit h;
  h.t = t;
  h.owner = tris_[tri].owner;
  h.normal = tris_[tri].e1.cross(tris_[tri].e2).normalized();
  if (h.normal.dot(dir) > 0) h.normal = -h.normal;
  return h;
}

RayHit RayCaster::Nearest(const Eigen::Vector3d& o, const Eigen::Vector3d& dir,
                          double t_max) const {
  double limit = t_max;
  uint32_t best = kNoOwner;
  Traverse(o, dir, &limit, [&](uint32_t i) {
    const Tri& t = tris_[i];
    const double d = geometry::RayTriangle(o, dir, t.a, t.e1, t.e2);
    if (d > kMinT && d < limit) limit = d, best = i;
    return true;
  });
  return best == kNoOwner ? RayHit{} : HitOn(best, limit, dir);
}

RayHit RayCaster::NearestAndMet(const Eigen::Vector3d& o, const Eigen::Vector3d& dir,
                                std::vector<uint8_t>* met) const {
  met->assign(owner_count_, 0);
  double limit = std::numeric_limits<double>::infinity(), nearest = limit;
  uint32_t best = kNoOwner;
  Traverse(o, dir, &limit, [&](uint32_t i) {
    const Tri& t = tris_[i];
    const double d = geometry::RayTriangle(o, dir, t.a, t.e1, t.e2);
    if (d <= kMinT) return true;
    (*met)[t.owner] = 1;
    if (d < nearest) nearest = d, best = i;
    return true;
  });
  return best == kNoOwner ? RayHit{} : HitOn(best, nearest, dir);
}

bool RayCaster::Blocked(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double t_max,
                        uint32_t only) const {
  bool blocked = false;
  double limit = t_max;
  Traverse(o, dir, &limit, [&](uint32_t i) {
    const Tri& t = tris_[i];
    if (only != kNoOwner && t.owner != only) return true;
    const double d = geometry::RayTriangle(o, dir, t.a, t.e1, t.e2);
    blocked = d > kMinT && d < t_max;
    return !blocked;
  });
  return blocked;
}

}  // namespace evorec::scene
