// A picture of a scan with posed models overlaid in their own colours and labelled: the scan
// seen from its sensor (or a view fitted to it), shaded by normal or depth, a legend in a corner.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "render/raster.h"

namespace evorec::render {

/// One posed model to draw over the scan.
struct Overlay {
  std::string label;  ///< drawn beside the model and in the legend
  Rgb colour;
  Mesh mesh;  ///< model frame; faces are drawn when present, else the vertices as splats
  Pose pose;  ///< model -> scene (the scene's caller frame)
};

/// The i-th of a palette of distinct colours (cycling, a little darker each round).
Rgb PaletteColour(size_t i);

enum class Shading {
  kNormal,  ///< light grey lit from the camera by the points' normals (estimated when absent)
  kDepth,   ///< a colour ramp from near (yellow) to far (blue)
};

struct PictureOptions {
  int width = 960, height = 720;
  /// Where the camera stands (scene caller frame); default: the cloud's sensor origin, else the
  /// frame's origin when it lies outside the scan's bounds (a scanner's own frame), else an
  /// oblique view from above one corner of the bounds.
  std::optional<Eigen::Vector3d> viewpoint;
  Shading shading = Shading::kNormal;
  int font_px = 0;     ///< label size; 0 = height / 40, at least 12
  bool labels = true;  ///< names beside the models and in the legend (when a font is found)
};

struct Picture {
  Frame frame{1, 1, Rgb{}};
  Camera camera;  ///< world frame: the scene's caller frame minus `origin`
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();     ///< the viewpoint used (caller frame)
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< where it looks (local frame)
  std::string view;                                  ///< how the viewpoint was chosen, for logs
  std::vector<Point> scan;            ///< the scan points drawn (local frame, finite)
  std::vector<Rgb> scan_colours;      ///< their colours
  double splat_m = 0.0;               ///< their splat half-width (m)
  std::vector<std::string> warnings;  ///< e.g. no font found: no labels
};

/// Renders the picture. Error kDataErr when there is nothing to draw (no finite scene point and
/// no overlay), kUsage for an image size out of range.
Picture RenderPicture(const Cloud& scene, const std::vector<Overlay>& overlays,
                      const PictureOptions& options);

}  // namespace evorec::render
