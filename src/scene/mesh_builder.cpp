// Mesh primitives; triangle winding is chosen so (b - a) x (c - a) points out of the solid.
#include "scene/mesh_builder.h"

#include <cmath>

namespace evorec::scene {
namespace {

using Face = std::array<uint32_t, 3>;

uint32_t AddVertex(Mesh& m, const Eigen::Vector3d& p) {
  m.vertices.push_back(p.cast<float>());
  return uint32_t(m.vertices.size() - 1);
}

// Any unit vector perpendicular to `t`.
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& t) {
  const Eigen::Vector3d helper =
      std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return t.cross(helper).normalized();
}

}  // namespace

void Append(Mesh& dst, const Mesh& src) {
  const uint32_t base = uint32_t(dst.vertices.size());
  dst.vertices.insert(dst.vertices.end(), src.vertices.begin(), src.vertices.end());
  for (const Face& f : src.faces) dst.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
}

Mesh Revolution(const std::vector<ProfilePoint>& profile, int segments) {
  Mesh m;
  std::vector<std::vector<uint32_t>> rings;
  for (const ProfilePoint& p : profile) {
    std::vector<uint32_t> ring;
    if (p.r <= 0.0) {
      ring.assign(size_t(segments), AddVertex(m, {0, 0, p.z}));  // pole shared by the ring
    } else {
      for (int j = 0; j < segments; ++j) {
        const double a = 2.0 * M_PI * j / segments;
        ring.push_back(AddVertex(m, {p.r * std::cos(a), p.r * std::sin(a), p.z}));
      }
    }
    rings.push_back(ring);
  }
  for (size_t i = 0; i + 1 < rings.size(); ++i) {
    const bool pole_a = profile[i].r <= 0.0, pole_b = profile[i + 1].r <= 0.0;
    for (int j = 0; j < segments; ++j) {
      const int k = (j + 1) % segments;
      const uint32_t a = rings[i][j], b = rings[i][k], c = rings[i + 1][k], d = rings[i + 1][j];
      // (a, b, c): tangential x along-profile, which points out of the solid.
      if (!pole_a) m.faces.push_back({a, b, c});
      if (!pole_b) m.faces.push_back({a, c, d});
    }
  }
  return m;
}

Mesh Tube(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& radius, int segments,
          bool cap_start, bool cap_end) {
  Mesh m;
  const size_t n = path.size();
  // Parallel-transported frames keep the tube from twisting along curved paths.
  std::vector<Eigen::Vector3d> tangents(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = path[std::min(i + 1, n - 1)] - path[i == 0 ? 0 : i - 1];
    tangents[i] = d.normalized();
  }
  Eigen::Vector3d n1 = Perpendicular(tangents[0]);
  std::vector<std::vector<uint32_t>> rings;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& t = tangents[i];
    n1 = (n1 - n1.dot(t) * t).normalized();
    const Eigen::Vector3d n2 = t.cross(n1);
    std::vector<uint32_t> ring;
    for (int j = 0; j < segments; ++j) {
      const double a = 2.0 * M_PI * j / segments;
      ring.push_back(AddVertex(m, path[i] + radius[i] * (std::cos(a) * n1 + std::sin(a) * n2)));
    }
    rings.push_back(ring);
  }
  for (size_t i = 0; i + 1 < n; ++i)
    for (int j = 0; j < segments; ++j) {
      const int k = (j + 1) % segments;
      const uint32_t a = rings[i][j], b = rings[i][k], c = rings[i + 1][k], d = rings[i + 1][j];
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  if (cap_start) {
    const uint32_t c = AddVertex(m, path.front());
    for (int j = 0; j < segments; ++j) m.faces.push_back({c, rings[0][(j + 1) % segments], rings[0][j]});
  }
  if (cap_end) {
    const uint32_t c = AddVertex(m, path.back());
    for (int j = 0; j < segments; ++j)
      m.faces.push_back({c, rings[n - 1][j], rings[n - 1][(j + 1) % segments]});
  }
  return m;
}

Mesh Cylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int segments,
              bool cap_a, bool cap_b) {
  return Tube({a, b}, {radius, radius}, segments, cap_a, cap_b);
}

Mesh Box(const Eigen::Vector3d& extent, const Eigen::Vector3d& center) {
  Mesh m;
  const Eigen::Vector3d h = extent / 2.0;
  for (int i = 0; i < 8; ++i)
    AddVertex(m, center + Eigen::Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                          (i & 4) ? h.z() : -h.z()));
  // Each face as a quad (counter-clockwise seen from outside), split into two triangles.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({uint32_t(q[0]), uint32_t(q[1]), uint32_t(q[2])});
    m.faces.push_back({uint32_t(q[0]), uint32_t(q[2]), uint32_t(q[3])});
  }
  return m;
}

Mesh Ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, int segments) {
  std::vector<ProfilePoint> profile;
  const int rings = segments / 2;
  for (int i = 0; i <= rings; ++i) {
    const double phi = M_PI * i / rings;  // 0 at the bottom pole
    profile.push_back({i == 0 || i == rings ? 0.0 : std::sin(phi), -std::cos(phi)});
  }
  Mesh m = Revolution(profile, segments);
  for (Point& v : m.vertices)
    v = (center + radii.cwiseProduct(v.cast<double>())).cast<float>();
  return m;
}

std::vector<Eigen::Vector3d> Bezier(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                    const Eigen::Vector3d& p2, const Eigen::Vector3d& p3, int count) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < count; ++i) {
    const double s = double(i) / (count - 1), u = 1.0 - s;
    out.push_back(u * u * u * p0 + 3 * u * u * s * p1 + 3 * u * s * s * p2 + s * s * s * p3);
  }
  return out;
}

double SurfaceArea(const Mesh& mesh) {
  double area = 0.0;
  for (const Face& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double SignedVolume(const Mesh& mesh) {
  double volume = 0.0;
  for (const Face& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

}  // namespace evorec::scene
