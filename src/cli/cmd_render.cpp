// `evorec render`: a PNG of a scan with every detected model overlaid in its own colour and
// labelled, and optionally a self-contained HTML viewer (three.js) of the same, from a result
// JSON of detect or recognize and the model database it names.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "cli/command.h"
#include "cli/options.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "eval/json_read.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "io/output_plan.h"
#include "io/png_io.h"
#include "render/html_viewer.h"
#include "render/picture.h"

namespace evorec::cli {
namespace {

namespace fs = std::filesystem;

struct RenderArgs {
  std::string scene, result, png, html, models, viewpoint, shade = "normal";
  int width = 960, height = 720;
  bool force = false, no_labels = false;
};

struct ResultObject {
  std::string model;
  double score = 0.0;
  Pose pose;
};

struct ParsedResult {
  std::string models;  ///< the "models" field, "" when absent
  std::vector<ResultObject> detections, candidates;
};

std::vector<ResultObject> Objects(const nlohmann::json& j, const char* key, const std::string& file,
                                  bool required) {
  std::vector<ResultObject> out;
  if (!j.is_object() || !j.contains(key)) {
    if (required) eval::Need(j, key, file, "top level", "an array of detections");
    return out;
  }
  const nlohmann::json& list = j[key];
  if (!list.is_array()) Fail(ExitCode::kDataErr, file + ": " + key + ": expected an array");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = std::string(key) + "[" + std::to_string(i) + "]";
    ResultObject o;
    o.model = eval::NeedString(list[i], "model", file, where);
    if (list[i].contains("score")) o.score = eval::NeedNumber(list[i], "score", file, where);
    o.pose = eval::NeedPose(list[i], file, where);
    out.push_back(o);
  }
  return out;
}

ParsedResult ReadResultFile(const std::string& path) {
  const nlohmann::json j = eval::ReadJsonFile(path);
  ParsedResult r;
  r.detections = Objects(j, "detections", path, true);
  r.candidates = Objects(j, "candidates", path, false);
  if (j.contains("models") && j["models"].is_string()) r.models = j["models"].get<std::string>();
  return r;
}

// --models, else the result's "models" (absolute, or relative to the working folder, else to
// the result's folder).
std::string ModelsFolder(const RenderArgs& a, const ParsedResult& r) {
  if (!a.models.empty()) return a.models;
  if (r.models.empty())
    Fail(ExitCode::kUsage, a.result +
                               " names no model database (no \"models\" field, written by "
                               "evorec 0.1 since render): pass --models DIR");
  std::error_code ec;
  const fs::path m(r.models);
  if (m.is_absolute() || fs::exists(m, ec)) return m.string();
  const fs::path beside = fs::path(a.result).parent_path() / m;
  return fs::exists(beside, ec) ? beside.string() : m.string();
}

// Outputs are checked before anything is loaded: extension, folder, inputs, and an existing
// regular file without --force (devices and FIFOs are written through).
void CheckOutputs(const RenderArgs& a, const std::vector<std::string>& inputs) {
  if (a.png.empty() && a.html.empty())
    Fail(ExitCode::kUsage, "give --png OUT.png and/or --html OUT.html");
  auto extension = [](const std::string& option, const std::string& path, const char* ext) {
    struct stat st;
    if (path.empty() || path == "-") return;
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode))
      return;  // a device
    std::string e = fs::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (e != ext && !(std::string(ext) == ".html" && e == ".htm"))
      Fail(ExitCode::kUsage, option + " '" + path + "': expected a " + ext + " file name");
  };
  extension("--png", a.png, ".png");
  extension("--html", a.html, ".html");
  io::CheckOutputPlan({{"--png", a.png}, {"--html", a.html}}, inputs);
  for (const std::string& path : {a.png, a.html}) {
    struct stat st;
    if (!path.empty() && path != "-" && !a.force && ::stat(path.c_str(), &st) == 0 &&
        S_ISREG(st.st_mode))
      Fail(ExitCode::kCantCreate,
           path + ": exists; hint: pass --force to replace it or choose another name");
  }
}

render::Overlay ModelOverlay(const io::Model& m, const ResultObject& o, size_t index) {
  render::Overlay ov;
  ov.label = log::Printable(o.model);
  ov.colour = render::PaletteColour(index);
  ov.pose = o.pose;
  if (io::FileHasFaces(m.file)) {
    ov.mesh = io::ReadMesh(m.file);
    ov.mesh.origin *= m.scale;
    for (Point& v : ov.mesh.vertices) v *= float(m.scale);
  }
  if (ov.mesh.faces.empty()) {  // a cloud model: its (scaled, finite) points
    ov.mesh.vertices = m.cloud.points;
    ov.mesh.origin = m.cloud.origin;
  }
  return ov;
}

const io::Model& Lookup(const io::ModelDatabase& db, const std::string& name,
                        const std::string& file) {
  const io::Model* m = db.Find(name);
  if (!m)
    Fail(ExitCode::kDataErr, file + ": model '" + log::Printable(name) +
                                 "' is not in the model database " + db.folder +
                                 "; hint: pass the --models DIR the result was made with");
  return *m;
}

// Candidates that repeat a detection (recognize lists its winner in both) are left out.
bool SameAsDetection(const ResultObject& c, const std::vector<ResultObject>& detections) {
  for (const auto& d : detections)
    if (d.model == c.model && (d.pose.R - c.pose.R).norm() < 1e-9 &&
        (d.pose.t - c.pose.t).norm() < 1e-9)
      return true;
  return false;
}

void WriteHtml(const RenderArgs& a, const render::Picture& pic,
               const std::vector<render::Overlay>& overlays, const ParsedResult& r,
               const io::ModelDatabase& db, const render::ThreeJs& js,
               const std::vector<std::string>& inputs) {
  render::ViewerScene s;
  s.title = "evorec: " + fs::path(a.scene).filename().string() + ", " +
            std::to_string(overlays.size()) + " detection(s)";
  s.points = pic.scan;
  s.colours = pic.scan_colours;
  s.origin = pic.origin;
  s.eye = pic.eye - pic.origin;
  s.target = pic.target;
  s.up = -pic.camera.world_to_camera.R.row(1).transpose();
  s.point_size = std::max(2.0 * pic.splat_m, 1e-4);
  s.fov_deg = std::clamp(2.0 * std::atan(0.5 * pic.frame.height / pic.camera.K.fy) * 180.0 / M_PI,
                         5.0, 120.0);
  for (size_t i = 0; i < overlays.size(); ++i)
    s.objects.push_back({overlays[i], r.detections[i].score, false});
  size_t shown = 0;
  for (const ResultObject& c : r.candidates) {
    if (SameAsDetection(c, r.detections)) continue;
    if (++shown > 50) {
      log::Info("--html: the first 50 candidates shown, " + std::to_string(r.candidates.size()) +
                " in the result");
      break;
    }
    s.objects.push_back(
        {ModelOverlay(Lookup(db, c.model, a.result), c, overlays.size() + shown - 1), c.score,
         true});
  }
  io::WriteFileAtomic(a.html, render::ViewerHtml(s, js), true, inputs);
}

int Run(const RenderArgs& a) {
  RequireRange("--width", a.width, 16, 8192);
  RequireRange("--height", a.height, 16, 8192);
  render::PictureOptions po;
  po.width = a.width;
  po.height = a.height;
  po.labels = !a.no_labels;
  if (a.shade == "depth")
    po.shading = render::Shading::kDepth;
  else if (a.shade != "normal")
    Fail(ExitCode::kUsage, "--shade '" + a.shade + "' is unknown: expected normal or depth");
  if (!a.viewpoint.empty()) {
    const std::vector<double> v = ParseNumbers("--viewpoint", a.viewpoint, 3);
    po.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  const ParsedResult r = ReadResultFile(a.result);
  const std::string models = ModelsFolder(a, r);
  std::vector<std::string> inputs = io::ModelDatabaseFiles(models);
  inputs.push_back(a.scene);
  inputs.push_back(a.result);
  CheckOutputs(a, inputs);
  const render::ThreeJs js = a.html.empty() ? render::ThreeJs{} : render::FindThreeJs();

  const io::ModelDatabase db = io::LoadModelDatabase(models);
  Cloud scene = io::ReadCloud(a.scene);
  const DropCounts dropped = DropNonFinite(scene);
  if (dropped.nan + dropped.inf > 0)
    log::Info("dropped " + std::to_string(dropped.nan) + " NaN and " + std::to_string(dropped.inf) +
              " Inf scene points");
  if (scene.empty()) log::Warn(a.scene + ": no finite points; drawing the detections only");
  std::vector<render::Overlay> overlays;
  for (size_t i = 0; i < r.detections.size(); ++i)
    overlays.push_back(
        ModelOverlay(Lookup(db, r.detections[i].model, a.result), r.detections[i], i));

  const render::Picture pic = render::RenderPicture(scene, overlays, po);
  for (const std::string& w : pic.warnings) log::Warn(w);
  log::Debug("render: viewpoint " + pic.view);
  if (Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }
  if (!a.png.empty()) {
    io::ImageRgb image{pic.frame.width, pic.frame.height, {}};
    image.rgb.reserve(pic.frame.colour.size() * 3);
    for (const render::Rgb& c : pic.frame.colour)
      image.rgb.insert(image.rgb.end(), {c.r, c.g, c.b});
    io::WritePngRgb(a.png, image, true, inputs);
  }
  if (!a.html.empty()) WriteHtml(a, pic, overlays, r, db, js, inputs);
  log::Info("rendered " + std::to_string(overlays.size()) + " detection(s) over " +
            std::to_string(scene.size()) + " points, seen from " + pic.view);
  return 0;
}

}  // namespace

Command AddRenderCommand(CLI::App& root) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* app =
      root.add_subcommand("render", "Draw a scan with its detections: a PNG, and an HTML viewer");
  app->add_option("--scene", args->scene, "The scan the result is of (PCD, PLY, XYZ; - for stdin)")
      ->required();
  app->add_option("--result", args->result, "Result JSON of evorec detect or recognize")
      ->required();
  app->add_option("--png", args->png, "Write the picture here (.png)");
  app->add_option("--html", args->html, "Write a self-contained three.js viewer here (.html)");
  app->add_option("--models", args->models,
                  "Model database folder (default: the result's \"models\")");
  app->add_option("--width", args->width, "Picture width (px)")->capture_default_str();
  app->add_option("--height", args->height, "Picture height (px)")->capture_default_str();
  app->add_option("--viewpoint", args->viewpoint,
                  "Camera position \"x y z\" (default: the scan's sensor)");
  app->add_option("--shade", args->shade, "normal | depth")->capture_default_str();
  app->add_flag("--no-labels", args->no_labels, "Draw no names (colours only)");
  app->add_flag("--force", args->force, "Replace existing output files");
  app->footer(
      "Examples:\n"
      "  evorec detect --models db --scene scan.pcd --json result.json\n"
      "  evorec render --scene scan.pcd --result result.json --png result.png\n"
      "  evorec render --scene scan.pcd --result result.json --png r.png --html r.html --force");
  return {app, [args] { return Run(*args); }};
}

}  // namespace evorec::cli
