// Duplicates are folded before the search so that piles of identical points neither slow the
// search down nor produce zero covariances.
#include "geometry/normals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdint>

namespace evorec::geometry {
namespace {

// The direction a normal at p must face (not normalised; zero when undefined).
Eigen::Vector3d Facing(const Eigen::Vector3d& p, const NormalOptions& o) {
  return o.viewpoint ? Eigen::Vector3d(*o.viewpoint - p) : Eigen::Vector3d(p - o.away_from);
}

// PCA normal of the neighbours of p (relative to p for precision); false when degenerate.
bool PcaNormal(const Eigen::Vector3d& p, const std::vector<Point>& pts,
               const std::vector<Neighbour>& nn, Eigen::Vector3d* normal) {
  if (nn.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Neighbour& n : nn) mean += pts[size_t(n.index)].cast<double>() - p;
  mean /= double(nn.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Neighbour& n : nn) {
    const Eigen::Vector3d d = pts[size_t(n.index)].cast<double>() - p - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  // A neighbourhood on a line (middle eigenvalue ~0) has no defined normal.
  if (eig.info() != Eigen::Success || !(ev[1] > 1e-12 * ev[2]) || !(ev[2] > 0)) return false;
  *normal = eig.eigenvectors().col(0).normalized();
  return normal->allFinite();
}

}  // namespace

NormalStats EstimateNormals(Cloud& cloud, const NormalOptions& options) {
  NormalStats stats;
  const size_t n = cloud.size();
  cloud.normals.assign(n, Point(0, 0, 1));
  // Fold exact duplicates: unique[u] is a representative, of[i] the unique index of point i.
  std::vector<uint32_t> idx;
  idx.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (cloud.points[i].allFinite()) idx.push_back(uint32_t(i));
  std::sort(idx.begin(), idx.end(), [&](uint32_t a, uint32_t b) {
    const Point &p = cloud.points[a], &q = cloud.points[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  });
  std::vector<Point> unique;
  std::vector<uint32_t> of(n);
  for (size_t i = 0; i < idx.size(); ++i) {
    if (i > 0 && cloud.points[idx[i]] == cloud.points[idx[i - 1]])
      ++stats.duplicates;
    else
      unique.push_back(cloud.points[idx[i]]);
    of[idx[i]] = uint32_t(unique.size() - 1);
  }
  const std::unique_ptr<NeighbourSearch> search = MakeNeighbourSearch(options.search, unique);
  std::vector<Point> normal_of(unique.size());
  std::vector<Neighbour> nn;
  for (size_t u = 0; u < unique.size(); ++u) {
    const Eigen::Vector3d p = unique[u].cast<double>();
    const Eigen::Vector3d facing = Facing(p, options);
    search->KNearest(p, options.k, nn);
    Eigen::Vector3d normal;
    if (!PcaNormal(p, unique, nn, &normal)) {
      ++stats.degenerate;
      normal = facing.norm() > 0 ? Eigen::Vector3d(facing.normalized()) : Eigen::Vector3d::UnitZ();
    }
    if (normal.dot(facing) < 0) normal = -normal;
    normal_of[u] = normal.cast<float>();
  }
  for (uint32_t i : idx) cloud.normals[i] = normal_of[of[i]];
  return stats;
}

}  // namespace evorec::geometry
