#include "render/html_viewer.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"

namespace evorec::render {

extern const char kViewerJs[];  // viewer.js, embedded at build time (viewer_js.cpp.in)

namespace {

namespace fs = std::filesystem;

bool ReadText(const fs::path& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return bool(in) || in.eof();
}

// Numbers to a tenth of a millimetre (%.4f of metres): the page stays small, and nothing a
// viewer shows is finer.
void AppendFixed(std::string* out, double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.4f", std::isfinite(v) ? v : 0.0);
  out->append(buf, size_t(n));
}

void AppendVector(std::string* out, const Eigen::Vector3d& v) {
  *out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i) *out += ',';
    AppendFixed(out, v[i]);
  }
  *out += ']';
}

// Inside a <script> element only "</" can end it early: JSON allows "<\/" for it.
std::string ScriptSafe(std::string text) {
  for (size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.replace(at, 2, "<\\/");
  return text;
}

void AppendObject(std::string* out, const ViewerObject& o, const Eigen::Vector3d& origin) {
  const Overlay& ov = o.overlay;
  nlohmann::json meta = {{"label", ov.label},
                         {"colour", {ov.colour.r, ov.colour.g, ov.colour.b}},
                         {"score", std::isfinite(o.score) ? o.score : 0.0},
                         {"candidate", o.candidate}};
  std::string head = meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  head.pop_back();  // the closing brace: the arrays follow
  *out += head + ",\"vertices\":[";
  Pose to_local = ov.pose;
  to_local.t -= origin;
  for (size_t i = 0; i < ov.mesh.vertices.size(); ++i) {
    const Eigen::Vector3d p = to_local * (ov.mesh.origin + ov.mesh.vertices[i].cast<double>());
    for (int k = 0; k < 3; ++k) {
      if (i || k) *out += ',';
      AppendFixed(out, p[k]);
    }
  }
  *out += "],\"faces\":[";
  for (size_t i = 0; i < ov.mesh.faces.size(); ++i)
    for (int k = 0; k < 3; ++k)
      *out += (i || k ? "," : "") + std::to_string(ov.mesh.faces[i][size_t(k)]);
  *out += "]}";
}

std::string DataJson(const ViewerScene& s) {
  const Eigen::Vector3d forward = s.target - s.eye;
  nlohmann::json meta = {{"title", s.title}, {"point_size", s.point_size}, {"fov_deg", s.fov_deg}};
  std::string out = meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out.pop_back();
  out += ",\"eye\":";
  AppendVector(&out, s.eye);
  out += ",\"target\":";
  AppendVector(&out, forward.norm() > 0 ? s.target : s.eye + Eigen::Vector3d::UnitZ());
  out += ",\"up\":";
  AppendVector(&out, s.up);
  const size_t step = (s.points.size() + kMaxViewerPoints - 1) / kMaxViewerPoints;
  std::string colours;
  out += ",\"points\":[";
  bool first = true;
  for (size_t i = 0; i < s.points.size(); i += std::max<size_t>(1, step)) {
    for (int k = 0; k < 3; ++k) {
      if (!first) out += ',', colours += ',';
      first = false;
      AppendFixed(&out, s.points[i][k]);
      const Rgb c = i < s.colours.size() ? s.colours[i] : Rgb{200, 200, 200};
      colours += std::to_string(k == 0 ? c.r : k == 1 ? c.g : c.b);
    }
  }
  out += "],\"colours\":[" + colours + "],\"objects\":[";
  for (size_t i = 0; i < s.objects.size(); ++i) {
    if (i) out += ',';
    AppendObject(&out, s.objects[i], s.origin);
  }
  return out + "]}";
}

std::string Escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (static_cast<unsigned char>(c) < 0x20)
      out += '?';
    else
      out += c;
  }
  return out;
}

}  // namespace

std::vector<std::string> ThreeJsFolders() {
  if (const char* env = std::getenv("EVOREC_THREE_JS"); env && *env) return {env};
  return {"/usr/share/javascript/three"};
}

ThreeJs FindThreeJs() {
  std::string tried;
  for (const std::string& folder : ThreeJsFolders()) {
    ThreeJs js;
    js.folder = folder;
    const fs::path three = fs::path(folder) / "three.min.js";
    const fs::path orbit = fs::path(folder) / "examples/js/controls/OrbitControls.js";
    if (ReadText(three, &js.three) && ReadText(orbit, &js.orbit) && !js.three.empty()) return js;
    tried += (tried.empty() ? "" : ", ") + three.string() + " + " + orbit.string();
  }
  Fail(ExitCode::kUnavailable, "--html needs three.js, not found (tried " + tried +
                                   "); hint: apt-get install libjs-three, or set EVOREC_THREE_JS "
                                   "to a folder with three.min.js and examples/js/controls/");
}

std::string ViewerHtml(const ViewerScene& scene, const ThreeJs& js) {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
      Escaped(scene.title) +
      "</title>\n<style>\nhtml,body{margin:0;height:100%;overflow:hidden;background:#181a1f;"
      "font:14px sans-serif;color:#ddd}\n#panel{position:absolute;top:8px;left:8px;padding:8px "
      "10px;"
      "background:rgba(0,0,0,.6);border-radius:6px;max-height:90%;overflow:auto}\n#panel "
      "h1{font-size:"
      "15px;margin:0 0 6px}\n#toggles "
      "label{display:block;white-space:nowrap;cursor:pointer}\n.swatch{"
      "display:inline-block;width:12px;height:12px;margin:0 6px;vertical-align:middle}\n</style>\n"
      "</head>\n<body>\n<div id=\"panel\"><h1>" +
      Escaped(scene.title) +
      "</h1><div id=\"status\">drag: orbit &middot; wheel: zoom &middot; right drag: pan</div>"
      "<div id=\"toggles\"></div></div>\n";
  html += "<script>/* three.js r111, from " + Escaped(js.folder) + "/three.min.js (MIT) */\n" +
          ScriptSafe(js.three) + "\n</script>\n";
  html += "<script>/* OrbitControls.js (MIT) */\n" + ScriptSafe(js.orbit) + "\n</script>\n";
  html += "<script id=\"evorec-data\" type=\"application/json\">" + ScriptSafe(DataJson(scene)) +
          "</script>\n";
  html += "<script>\n" + ScriptSafe(kViewerJs) + "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace evorec::render
