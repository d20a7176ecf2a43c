// A z-buffer rasterizer on the CPU: triangle meshes and point splats into a depth + colour +
// object-id buffer, and the depth image of a posed mesh that BOP's VSD metric compares against.
#pragma once
#include <cstdint>
#include <vector>

#include "core/cloud.h"
#include "render/camera.h"

namespace evorec::render {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

/// The largest image side accepted (pixels): Frame's constructor refuses more (Error kUsage).
inline constexpr int kMaxImageSide = 16384;

/// What the camera saw, pixel (col, row) at index row * width + col.
struct Frame {
  Frame(int width, int height, Rgb background);
  int width = 0, height = 0;
  std::vector<float> depth;  ///< z along the optical axis (m); +inf where nothing was drawn
  std::vector<Rgb> colour;
  std::vector<int> id;  ///< the id of the surface drawn there; -1 where nothing was
};

/// How a surface is drawn.
struct DrawStyle {
  Rgb colour{200, 200, 200};
  int id = 0;
  /// A fragment is kept when its z - depth_bias lies in front of what the buffer holds: an
  /// overlay lying on a scanned surface (a detected model on its points) wins within this (m).
  double depth_bias = 0.0;
  /// Lambert shading with a light at the camera: colour * (ambient + (1 - ambient) |n . view|).
  bool shade = true;
  double ambient = 0.25;
  /// Below 1, a translucent surface: where another surface (another id) is already drawn beneath
  /// it, the two colours mix by alpha; over the background it stays opaque.
  double alpha = 1.0;
};

/// Point splats: a square of half-width radius_m projected (fx radius_m / z pixels), held
/// within [min_px, max_px] (0 = one pixel).
struct SplatStyle {
  double radius_m = 0.0;
  int min_px = 0, max_px = 6;
};

/// Draws the mesh's faces posed by `model_to_world` (vertices are relative to mesh.origin).
/// Triangles are clipped at the near plane; pixels whose centre lies inside a triangle (edges
/// included) are covered; depth is interpolated perspective-correctly.
void DrawMesh(const Camera& camera, const Mesh& mesh, const Pose& model_to_world,
              const DrawStyle& style, Frame* frame);

/// Draws points (world frame, relative to `origin`), colours[i] each or colours[0] for all
/// (style.colour when empty; no shading: points carry no orientation). Non-finite points and
/// points behind the near plane are skipped.
void DrawPoints(const Camera& camera, const std::vector<Point>& points,
                const Eigen::Vector3d& origin, const std::vector<Rgb>& colours,
                const SplatStyle& splat, const DrawStyle& style, Frame* frame);

/// A depth image: metres along the optical axis, 0 where no surface was hit (BOP's convention).
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth;  ///< row-major, row * width + col
  float at(int col, int row) const { return depth[size_t(row) * size_t(width) + size_t(col)]; }
};

/// The depth BOP's renderer would give for `mesh` (model frame, metres) posed by
/// `model_to_camera` in a pinhole camera of `K`: the nearest surface at each pixel centre.
DepthImage RenderDepth(const Mesh& mesh, const Pose& model_to_camera, const Intrinsics& K);

}  // namespace evorec::render
