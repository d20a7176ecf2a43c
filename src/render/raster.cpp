#include "render/raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace evorec::render {
namespace {

constexpr float kEmpty = std::numeric_limits<float>::infinity();

// The near-plane clip of one camera-frame triangle (Sutherland-Hodgman against z >= near): 0, 3
// or 4 corners.
int ClipNear(const std::array<Eigen::Vector3d, 3>& tri, double near, Eigen::Vector3d* out) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& a = tri[i];
    const Eigen::Vector3d& b = tri[(i + 1) % 3];
    const bool ina = a.z() >= near, inb = b.z() >= near;
    if (ina) out[n++] = a;
    if (ina != inb) out[n++] = a + (b - a) * ((near - a.z()) / (b.z() - a.z()));
  }
  return n;
}

Rgb Mix(Rgb under, Rgb over, double alpha) {
  if (alpha >= 1.0) return over;
  auto m = [alpha](uint8_t u, uint8_t o) { return uint8_t(std::lround(u + (o - u) * alpha)); };
  return {m(under.r, over.r), m(under.g, over.g), m(under.b, over.b)};
}

double Edge(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double u, double v) {
  return (b.x() - a.x()) * (v - a.y()) - (b.y() - a.y()) * (u - a.x());
}

// Fills one projected triangle; `rgb` is its (already shaded) colour.
void FillTriangle(const Camera& camera, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                  const Eigen::Vector3d& p2, Rgb rgb, const DrawStyle& style, Frame* f) {
  const double area = Edge(p0, p1, p2.x(), p2.y());
  if (!std::isfinite(area) || std::abs(area) < 1e-12) return;
  const double lo_u = std::min({p0.x(), p1.x(), p2.x()}), hi_u = std::max({p0.x(), p1.x(), p2.x()});
  const double lo_v = std::min({p0.y(), p1.y(), p2.y()}), hi_v = std::max({p0.y(), p1.y(), p2.y()});
  // Clamped in double before any integer conversion: a corner near the near plane projects far.
  const int c0 = int(std::max(0.0, std::ceil(lo_u))),
            c1 = int(std::min(f->width - 1.0, std::floor(hi_u)));
  const int r0 = int(std::max(0.0, std::ceil(lo_v))),
            r1 = int(std::min(f->height - 1.0, std::floor(hi_v)));
  const bool pinhole = camera.projection == Projection::kPinhole;
  const double inv_area = 1.0 / area;
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      const double w0 = Edge(p1, p2, col, row) * inv_area;
      const double w1 = Edge(p2, p0, col, row) * inv_area;
      const double w2 = Edge(p0, p1, col, row) * inv_area;
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      // Pinhole depth is linear in screen space only as 1/z.
      const double z = pinhole ? 1.0 / (w0 / p0.z() + w1 / p1.z() + w2 / p2.z())
                               : w0 * p0.z() + w1 * p1.z() + w2 * p2.z();
      const size_t i = size_t(row) * size_t(f->width) + size_t(col);
      if (!(z - style.depth_bias < f->depth[i])) continue;
      f->depth[i] = float(z);
      f->colour[i] =
          f->id[i] >= 0 && f->id[i] != style.id ? Mix(f->colour[i], rgb, style.alpha) : rgb;
      f->id[i] = style.id;
    }
  }
}

Rgb Shaded(Rgb c, double intensity) {
  auto s = [&](uint8_t v) { return uint8_t(std::clamp(std::lround(v * intensity), 0L, 255L)); };
  return {s(c.r), s(c.g), s(c.b)};
}

// The buffer's size is checked first: a typo in an image size must not allocate gigabytes.
int CheckedSide(int side, const char* what) {
  if (side < 1 || side > kMaxImageSide)
    Fail(ExitCode::kUsage, std::string("image ") + what + " " + std::to_string(side) +
                               " is out of range: expected 1 to " + std::to_string(kMaxImageSide));
  return side;
}

}  // namespace

Frame::Frame(int w, int h, Rgb background)
    : width(CheckedSide(w, "width")),
      height(CheckedSide(h, "height")),
      depth(size_t(w) * size_t(h), kEmpty),
      colour(size_t(w) * size_t(h), background),
      id(size_t(w) * size_t(h), -1) {}

void DrawMesh(const Camera& camera, const Mesh& mesh, const Pose& model_to_world,
              const DrawStyle& style, Frame* frame) {
  const Pose to_camera = camera.world_to_camera * model_to_world;
  std::vector<Eigen::Vector3d> v(mesh.vertices.size());
  for (size_t i = 0; i < v.size(); ++i)
    v[i] = to_camera * (mesh.origin + mesh.vertices[i].cast<double>());
  const bool pinhole = camera.projection == Projection::kPinhole;
  for (const auto& face : mesh.faces) {
    if (face[0] >= v.size() || face[1] >= v.size() || face[2] >= v.size()) continue;
    const std::array<Eigen::Vector3d, 3> tri = {v[face[0]], v[face[1]], v[face[2]]};
    if (!tri[0].allFinite() || !tri[1].allFinite() || !tri[2].allFinite()) continue;
    Rgb rgb = style.colour;
    if (style.shade) {
      const Eigen::Vector3d n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
      const Eigen::Vector3d centre = (tri[0] + tri[1] + tri[2]) / 3.0;
      const Eigen::Vector3d view = pinhole ? centre : Eigen::Vector3d::UnitZ();
      const double cosine =
          n.norm() > 0 && view.norm() > 0 ? std::abs(n.normalized().dot(view.normalized())) : 1.0;
      rgb = Shaded(rgb, style.ambient + (1.0 - style.ambient) * cosine);
    }
    Eigen::Vector3d poly[4];
    const int corners = ClipNear(tri, camera.near, poly);
    if (corners < 3) continue;
    Eigen::Vector3d proj[4];
    for (int i = 0; i < corners; ++i) proj[i] = ProjectCamera(camera, poly[i]);
    for (int i = 1; i + 1 < corners; ++i)
      FillTriangle(camera, proj[0], proj[i], proj[i + 1], rgb, style, frame);
  }
}

void DrawPoints(const Camera& camera, const std::vector<Point>& points,
                const Eigen::Vector3d& origin, const std::vector<Rgb>& colours,
                const SplatStyle& splat, const DrawStyle& style, Frame* f) {
  const bool pinhole = camera.projection == Projection::kPinhole;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    const Eigen::Vector3d p = camera.world_to_camera * (origin + points[i].cast<double>());
    if (!(p.z() >= camera.near)) continue;
    const Eigen::Vector3d uvz = ProjectCamera(camera, p);
    double r = splat.radius_m * camera.K.fx / (pinhole ? p.z() : 1.0);
    r = std::clamp(r, double(splat.min_px), double(splat.max_px));
    const int half = int(std::lround(r));
    if (!(uvz.x() > -1.0 - half && uvz.x() < f->width + half && uvz.y() > -1.0 - half &&
          uvz.y() < f->height + half))
      continue;
    const int uc = int(std::lround(uvz.x())), vc = int(std::lround(uvz.y()));
    const Rgb rgb = colours.empty() ? style.colour : colours[colours.size() == 1 ? 0 : i];
    for (int row = std::max(0, vc - half); row <= std::min(f->height - 1, vc + half); ++row) {
      for (int col = std::max(0, uc - half); col <= std::min(f->width - 1, uc + half); ++col) {
        const size_t k = size_t(row) * size_t(f->width) + size_t(col);
        if (!(p.z() - style.depth_bias < f->depth[k])) continue;
        f->depth[k] = float(p.z());
        f->colour[k] =
            f->id[k] >= 0 && f->id[k] != style.id ? Mix(f->colour[k], rgb, style.alpha) : rgb;
        f->id[k] = style.id;
      }
    }
  }
}

DepthImage RenderDepth(const Mesh& mesh, const Pose& model_to_camera, const Intrinsics& K) {
  Camera camera;
  camera.K = K;
  camera.world_to_camera = Pose::Identity();
  DrawStyle style;
  style.shade = false;
  Frame frame(K.width, K.height, Rgb{});
  DrawMesh(camera, mesh, model_to_camera, style, &frame);
  DepthImage out;
  out.width = K.width;
  out.height = K.height;
  out.depth.resize(frame.depth.size());
  for (size_t i = 0; i < out.depth.size(); ++i)
    out.depth[i] = std::isfinite(frame.depth[i]) ? frame.depth[i] : 0.0f;
  return out;
}

}  // namespace evorec::render
