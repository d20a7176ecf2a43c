// A mug-like test shape for the recognize tests: a closed cylinder (radius 4 cm, axis z) and a
// box-shaped handle at +x, roughly centred at the origin. Nearly a body of revolution: only the
// handle tells the turns about the axis apart; with the handle centred (the default) a half
// turn about x maps the shape onto itself.
#pragma once
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"

namespace evorec::recognize::test {

struct MugShape {
  double height = 0.10;         ///< of the cylinder (m)
  double wall = 0.65;           ///< fraction of the samples on the wall ...
  double caps = 0.15;           ///< ... on the two caps, and the rest on the handle
  double handle_depth = 0.02;   ///< along x, from the wall outwards (m); 1.2 cm wide in y
  double handle_height = 0.05;  ///< along z (m)
  double handle_z = 0.0;        ///< the handle's centre along z (m): off 0, no 180° symmetry
};

inline std::vector<Point> MugLike(int n, uint64_t seed, const MugShape& s = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Point> pts;
  const double r = 0.04, h = s.height, d = s.handle_depth, hz = s.handle_height;
  for (int i = 0; i < n; ++i) {
    const double pick = u(rng), phi = 2 * M_PI * u(rng);
    if (pick < s.wall) {
      pts.emplace_back(float(r * std::cos(phi)), float(r * std::sin(phi)),
                       float(h * (u(rng) - 0.5)));
    } else if (pick < s.wall + s.caps) {
      const double rho = r * std::sqrt(u(rng));
      pts.emplace_back(float(rho * std::cos(phi)), float(rho * std::sin(phi)),
                       float(u(rng) < 0.5 ? -h / 2 : h / 2));
    } else {  // handle: a box surface from x = r to r + d
      Eigen::Vector3d p(r + d * u(rng), 0.012 * (u(rng) - 0.5), hz * (u(rng) - 0.5));
      const int face = int(u(rng) * 3);
      if (face == 0) p.x() = u(rng) < 0.5 ? r : r + d;
      if (face == 1) p.y() = u(rng) < 0.5 ? -0.006 : 0.006;
      if (face == 2) p.z() = u(rng) < 0.5 ? -hz / 2 : hz / 2;
      p.z() += s.handle_z;
      pts.push_back(p.cast<float>());
    }
  }
  return pts;
}

inline std::vector<Point> Transformed(const std::vector<Point>& pts, const Pose& pose) {
  std::vector<Point> out;
  for (const Point& p : pts) out.push_back((pose * p.cast<double>()).cast<float>());
  return out;
}

}  // namespace evorec::recognize::test
