// The board of RayCutKeep: points are ordered by the image-plane coordinate along the board's
// inward normal (their ray's tangent, x / z and y / z, projected on it); the first ones are hidden
// and the board's edge sits halfway between the last hidden and the first kept.
#include "scene/ray_cut.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace evorec::scene {

RayCut RayCutKeep(const Points& points, const Eigen::Vector3d& origin,
                  const Eigen::Vector3d& look_at, const Eigen::Vector3d& up, double fraction,
                  double angle_rad) {
  const Eigen::Vector3d z = (look_at - origin).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) x = z.cross(Eigen::Vector3d::UnitX());
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  const Eigen::Vector2d normal(std::cos(angle_rad), std::sin(angle_rad));
  const Eigen::Vector2d along(-normal.y(), normal.x());

  const double lowest = -std::numeric_limits<double>::infinity();
  std::vector<double> key(points.size(), lowest);
  double nearest = std::numeric_limits<double>::infinity(), extent = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d d = points[i] - origin;
    const double depth = d.dot(z);
    if (!(depth > 0)) continue;  // behind the sensor: no board in front of it can hide it
    const Eigen::Vector2d tan(d.dot(x) / depth, d.dot(y) / depth);
    key[i] = normal.dot(tan);
    nearest = std::min(nearest, depth);
    extent = std::max(extent, tan.lpNorm<Eigen::Infinity>());
  }
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] > key[b]; });
  size_t hide = size_t(std::llround(std::clamp(fraction, 0.0, 1.0) * double(points.size())));
  while (hide > 0 && key[order[hide - 1]] == lowest) --hide;  // those cannot be hidden
  // Equal keys straddling the edge cannot be split by a straight edge: hide none of them.
  while (hide > 0 && hide < order.size() && key[order[hide - 1]] == key[order[hide]]) --hide;

  RayCut cut;
  cut.keep.assign(order.begin() + long(hide), order.end());
  std::sort(cut.keep.begin(), cut.keep.end());
  if (hide == 0) return cut;
  const double edge = hide < order.size() && key[order[hide]] != lowest
                          ? 0.5 * (key[order[hide - 1]] + key[order[hide]])
                          : key[order[hide - 1]] - 1.0;
  // Beyond every point's tangent on the far side and along the edge: the board covers them all.
  const double reach = 2.0 * extent + std::abs(edge) + 1.0;
  const double board_depth = 0.5 * nearest;
  auto corner = [&](double n, double a) {
    const Eigen::Vector2d t = n * normal + a * along;
    return Eigen::Vector3d(origin + board_depth * (z + t.x() * x + t.y() * y));
  };
  cut.board = {corner(edge, -reach), corner(edge, reach), corner(edge + reach, reach),
               corner(edge + reach, -reach)};
  return cut;
}

}  // namespace evorec::scene
