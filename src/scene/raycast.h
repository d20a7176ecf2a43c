// Ray casting against triangle meshes: a bounding-volume hierarchy over every triangle of a
// scene, each triangle tagged with its owner (object instance, distractor, support plane).
#pragma once
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace evorec::scene {

inline constexpr uint32_t kNoOwner = 0xFFFFFFFFu;

/// The nearest surface a ray meets.
struct RayHit {
  double t = std::numeric_limits<double>::infinity();  ///< distance along the unit direction
  uint32_t owner = kNoOwner;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit face normal, facing the ray
  bool Hit() const { return owner != kNoOwner; }
};

class RayCaster {
 public:
  /// Adds triangles given in the scene frame; call Build() before casting.
  void Add(const std::vector<Eigen::Vector3d>& vertices,
           const std::vector<std::array<uint32_t, 3>>& faces, uint32_t owner);
  void Build();
  /// Nearest hit of o + t dir (dir unit) with t in (1e-9, t_max).
  RayHit Nearest(const Eigen::Vector3d& o, const Eigen::Vector3d& dir,
                 double t_max = std::numeric_limits<double>::infinity()) const;
  /// The nearest hit, and every owner the whole ray meets (met[owner] = 1; met has one entry per
  /// owner id up to the largest added): what each owner would show with no one in front.
  RayHit NearestAndMet(const Eigen::Vector3d& o, const Eigen::Vector3d& dir,
                       std::vector<uint8_t>* met) const;
  /// True when something (of owner `only`, when given) lies on the ray within (1e-9, t_max).
  bool Blocked(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double t_max,
               uint32_t only = kNoOwner) const;
  uint32_t owner_count() const { return owner_count_; }
  size_t triangles() const { return tris_.size(); }

 private:
  struct Tri {
    Eigen::Vector3d a, e1, e2;
    uint32_t owner;
  };
  struct Node {
    Eigen::Vector3f lo, hi;
    uint32_t first, count;  ///< leaf: tris_[first, first+count); inner: children first, first+1
  };
  void BuildNode(uint32_t id, uint32_t first, uint32_t count, std::vector<Eigen::Vector3d>& centres,
                 int depth);
  /// The hit on triangle `tri` at distance t, its normal facing the ray.
  RayHit HitOn(uint32_t tri, double t, const Eigen::Vector3d& dir) const;
  template <typename Visit>
  void Traverse(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double* t_max,
                Visit visit) const;

  std::vector<Tri> tris_;
  std::vector<Node> nodes_;
  uint32_t owner_count_ = 0;
};

}  // namespace evorec::scene
