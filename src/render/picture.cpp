#include "render/picture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "geometry/neighbours.h"
#include "geometry/normals.h"
#include "render/text.h"

namespace evorec::render {
namespace {

constexpr Rgb kBackground{24, 26, 31};
// Normals are estimated on at most this many scan points; more are drawn by stride.
constexpr size_t kMaxScanPoints = 1'000'000;

// The viewpoint (caller frame) and how it was chosen.
Eigen::Vector3d ChooseEye(const Cloud& scene, const std::vector<Eigen::Vector3d>& local,
                          const PictureOptions& o, const Eigen::Vector3d& origin,
                          std::string* how) {
  if (o.viewpoint) {
    *how = "the given viewpoint";
    return *o.viewpoint;
  }
  if (scene.sensor_origin) {
    *how = "the scan's sensor origin";
    return *scene.sensor_origin;
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : local)
    if (p.allFinite()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d zero = -origin;  // the caller frame's origin, in the local frame
  const Eigen::Vector3d pad = 0.02 * (hi - lo);
  if (((zero.array() < (lo - pad).array()) || (zero.array() > (hi + pad).array())).any()) {
    *how = "the frame's origin (a scanner's own frame)";
    return Eigen::Vector3d::Zero();
  }
  *how = "an oblique view of the scan's bounds (no viewpoint known)";
  const Eigen::Vector3d centre = MedianPoint(local);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-3);
  return origin + centre + 2.5 * radius * Eigen::Vector3d(0.55, -0.65, 0.52).normalized();
}

// Median distance from a sample of points to their nearest neighbour: the splat size that
// closes the gaps of a scan.
double Spacing(const std::vector<Point>& points) {
  if (points.size() < 2) return 0.0;
  const geometry::KdTree tree(points);
  std::vector<double> d;
  std::vector<geometry::Neighbour> nn;
  const size_t step = std::max<size_t>(1, points.size() / 2000);
  for (size_t i = 0; i < points.size(); i += step) {
    if (!points[i].allFinite()) continue;
    tree.KNearest(points[i].cast<double>(), 2, nn);
    if (nn.size() == 2) d.push_back(std::sqrt(nn[1].dist2));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return d[d.size() / 2];
}

Rgb Ramp(double t) {  // near (t = 0) yellow -> far (t = 1) blue
  static const std::array<Eigen::Vector3d, 4> stops = {
      Eigen::Vector3d(253, 231, 37), Eigen::Vector3d(53, 183, 121), Eigen::Vector3d(49, 104, 142),
      Eigen::Vector3d(68, 1, 84)};
  t = std::clamp(t, 0.0, 1.0) * 3.0;
  const int k = std::min(2, int(t));
  const Eigen::Vector3d c = stops[size_t(k)] + (stops[size_t(k) + 1] - stops[size_t(k)]) * (t - k);
  return {uint8_t(c.x()), uint8_t(c.y()), uint8_t(c.z())};
}

// Scan colours: Lambert by normal with a gentle fade with depth, or a depth ramp.
std::vector<Rgb> ScanColours(Cloud& scan, const Camera& camera, const Eigen::Vector3d& eye_local,
                             Shading shading) {
  std::vector<double> z;
  for (const Point& p : scan.points)
    if (p.allFinite()) z.push_back((camera.world_to_camera * p.cast<double>()).z());
  std::vector<double> sorted = z;
  std::sort(sorted.begin(), sorted.end());
  const double z0 = sorted.empty() ? 0 : sorted[sorted.size() / 50];
  const double z1 = sorted.empty() ? 1 : sorted[sorted.size() - 1 - sorted.size() / 50];
  const double range = std::max(z1 - z0, 1e-6);
  if (shading == Shading::kNormal && !scan.has_normals()) {
    geometry::NormalOptions no;
    no.k = 10;
    no.viewpoint = eye_local;
    geometry::EstimateNormals(scan, no);
  }
  std::vector<Rgb> colours(scan.size());
  for (size_t i = 0, k = 0; i < scan.size(); ++i) {
    if (!scan.points[i].allFinite()) continue;
    const double t = (z[k++] - z0) / range;
    if (shading == Shading::kDepth) {
      colours[i] = Ramp(t);
      continue;
    }
    const Eigen::Vector3d view = (eye_local - scan.points[i].cast<double>()).normalized();
    const double lambert = std::abs(view.dot(scan.normals[i].cast<double>().normalized()));
    const double v = (0.28 + 0.72 * lambert) * (1.0 - 0.35 * std::clamp(t, 0.0, 1.0));
    colours[i] = {uint8_t(200 * v), uint8_t(204 * v), uint8_t(212 * v)};
  }
  return colours;
}

void FillBox(Frame* f, int x0, int y0, int x1, int y1, Rgb c, double alpha) {
  for (int r = std::max(0, y0); r < std::min(f->height, y1); ++r)
    for (int col = std::max(0, x0); col < std::min(f->width, x1); ++col) {
      Rgb& p = f->colour[size_t(r) * size_t(f->width) + size_t(col)];
      auto mix = [alpha](uint8_t u, uint8_t o) {
        return uint8_t(std::lround(u * (1 - alpha) + o * alpha));
      };
      p = {mix(p.r, c.r), mix(p.g, c.g), mix(p.b, c.b)};
    }
}

struct Box {
  int x0, y0, x1, y1;
  bool Overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// A name beside each model (at its projected centroid, moved down past labels already placed),
// and a legend of swatches and names in the top-left corner.
void DrawLabels(const std::vector<Overlay>& overlays, const std::vector<Eigen::Vector3d>& anchors,
                const Font& font, Frame* f) {
  const int pad = std::max(2, font.ascent() / 4), h = font.ascent() + font.descent() + 2 * pad;
  std::vector<Box> placed;
  int legend_w = 0;
  for (const auto& o : overlays) legend_w = std::max(legend_w, font.Width(o.label));
  const int legend_rows = std::min<int>(int(overlays.size()), std::max(1, f->height / h - 1));
  placed.push_back({0, 0, legend_w + h + 4 * pad, legend_rows * h + 2 * pad});
  FillBox(f, 0, 0, placed[0].x1, placed[0].y1, Rgb{0, 0, 0}, 0.6);
  for (int i = 0; i < legend_rows; ++i) {
    const int y = pad + i * h;
    FillBox(f, 2 * pad, y + pad, 2 * pad + h - 2 * pad, y + h - pad, overlays[size_t(i)].colour,
            1.0);
    font.Draw(overlays[size_t(i)].label, 2 * pad + h, y + pad + font.ascent(), Rgb{235, 235, 235},
              f);
  }
  for (size_t i = 0; i < overlays.size(); ++i) {
    if (!anchors[i].allFinite()) continue;
    const int w = font.Width(overlays[i].label) + 2 * pad;
    Box b{int(anchors[i].x()) + 6, int(anchors[i].y()) - h - 6, 0, 0};
    b.x0 = std::clamp(b.x0, 0, std::max(0, f->width - w));
    b.y0 = std::clamp(b.y0, 0, std::max(0, f->height - h));
    for (int tries = 0; tries < 40; ++tries) {
      b.x1 = b.x0 + w, b.y1 = b.y0 + h;
      if (std::none_of(placed.begin(), placed.end(), [&](const Box& p) { return p.Overlaps(b); }))
        break;
      b.y0 = b.y0 + h + 2 > f->height - h ? 0 : b.y0 + h / 2;
      if (b.y0 == 0) b.x0 = std::min(b.x0 + w / 2, std::max(0, f->width - w));
    }
    b.x1 = b.x0 + w, b.y1 = b.y0 + h;
    placed.push_back(b);
    FillBox(f, b.x0, b.y0, b.x1, b.y1, Rgb{0, 0, 0}, 0.7);
    FillBox(f, b.x0, b.y1 - 2, b.x1, b.y1, overlays[i].colour, 1.0);
    font.Draw(overlays[i].label, b.x0 + pad, b.y0 + pad + font.ascent(), overlays[i].colour, f);
  }
}

}  // namespace

Rgb PaletteColour(size_t i) {
  static const std::array<Rgb, 9> base = {Rgb{255, 127, 14}, Rgb{31, 160, 255},  Rgb{44, 200, 44},
                                          Rgb{230, 45, 45},  Rgb{170, 110, 230}, Rgb{240, 120, 200},
                                          Rgb{200, 200, 30}, Rgb{23, 210, 220},  Rgb{180, 110, 80}};
  const Rgb c = base[i % base.size()];
  const double k = std::pow(0.8, double(i / base.size()));
  return {uint8_t(c.r * k), uint8_t(c.g * k), uint8_t(c.b * k)};
}

Picture RenderPicture(const Cloud& scene, const std::vector<Overlay>& overlays,
                      const PictureOptions& o) {
  Picture pic;
  pic.frame = Frame(o.width, o.height, kBackground);
  pic.origin = scene.origin;
  // The scan by stride (the picture has ~1e6 pixels), and the posed overlays, in the local frame.
  Cloud scan;
  const size_t step = (scene.size() + kMaxScanPoints - 1) / kMaxScanPoints;
  for (size_t i = 0; i < scene.size(); i += std::max<size_t>(step, 1)) {
    if (!scene.points[i].allFinite()) continue;
    scan.points.push_back(scene.points[i]);
    if (scene.has_normals()) scan.normals.push_back(scene.normals[i]);
  }
  Pose to_local;
  to_local.t = -pic.origin;
  std::vector<Pose> poses;
  std::vector<Eigen::Vector3d> fit;
  for (const Point& p : scan.points) fit.push_back(p.cast<double>());
  for (const auto& ov : overlays) {
    poses.push_back(to_local * ov.pose);
    for (const Point& v : ov.mesh.vertices)
      fit.push_back(poses.back() * (ov.mesh.origin + v.cast<double>()));
  }
  if (fit.empty())
    Fail(ExitCode::kDataErr,
         "nothing to draw: the scene has no finite point and there is no detection");
  pic.eye = ChooseEye(scene, fit, o, pic.origin, &pic.view);
  const Eigen::Vector3d eye_local = pic.eye - pic.origin;
  pic.camera = FitCamera(eye_local, fit, o.width, o.height);

  pic.target = MedianPoint(fit);
  pic.splat_m = 0.7 * Spacing(scan.points);
  const SplatStyle splat{pic.splat_m, 0, 4};
  if (!scan.empty()) {
    pic.scan_colours = ScanColours(scan, pic.camera, eye_local, o.shading);
    DrawStyle style;
    style.id = 0;
    DrawPoints(pic.camera, scan.points, Eigen::Vector3d::Zero(), pic.scan_colours, splat, style,
               &pic.frame);
  }
  pic.scan = std::move(scan.points);
  // A model lies on the scan's points, within their noise: it is drawn over them within 1 % of
  // the viewing distance (at least 5 mm), and stays hidden behind anything nearer.
  const double distance = (pic.target - eye_local).norm();
  std::vector<Eigen::Vector3d> anchors;
  for (size_t i = 0; i < overlays.size(); ++i) {
    const Overlay& ov = overlays[i];
    DrawStyle style;
    style.colour = ov.colour;
    style.id = int(i) + 1;
    style.depth_bias = std::max(0.005, 0.01 * distance);
    style.alpha = 0.75;  // the scan's shading shows through: how well the model fits it
    if (!ov.mesh.faces.empty()) {
      DrawMesh(pic.camera, ov.mesh, poses[i], style, &pic.frame);
    } else {
      std::vector<Point> posed;
      for (const Point& v : ov.mesh.vertices)
        posed.push_back((poses[i] * (ov.mesh.origin + v.cast<double>())).cast<float>());
      DrawPoints(pic.camera, posed, Eigen::Vector3d::Zero(), {}, SplatStyle{splat.radius_m, 1, 4},
                 style, &pic.frame);
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Point& v : ov.mesh.vertices) c += poses[i] * (ov.mesh.origin + v.cast<double>());
    c /= double(std::max<size_t>(1, ov.mesh.vertices.size()));
    const Eigen::Vector3d cam = pic.camera.world_to_camera * c;
    anchors.push_back(cam.z() > pic.camera.near ? ProjectCamera(pic.camera, cam)
                                                : Eigen::Vector3d::Constant(NAN));
  }
  if (!o.labels || overlays.empty()) return pic;
  std::string why;
  const int px = o.font_px > 0 ? o.font_px : std::max(12, o.height / 40);
  if (const auto font = Font::Open(px, &why)) {
    DrawLabels(overlays, anchors, *font, &pic.frame);
  } else {
    std::string names;
    for (const auto& ov : overlays) {
      char hex[16];
      std::snprintf(hex, sizeof hex, "#%02x%02x%02x", ov.colour.r, ov.colour.g, ov.colour.b);
      names += (names.empty() ? "" : ", ") + ov.label + " " + hex;
    }
    pic.warnings.push_back("no labels drawn: " + why + "; colours: " + names);
  }
  return pic;
}

}  // namespace evorec::render
