// BOP's files are JSON keyed by image id (as a string), with row-major matrices in millimetres;
// every key read here is checked so that a broken dataset names the file and the key.
#include "io/bop_dataset.h"

#include <sys/stat.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "io/json_text.h"
#include "io/png_io.h"

namespace evorec::io {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void Bad(const std::string& file, const std::string& where, const std::string& what) {
  Fail(ExitCode::kDataErr, file + ": " + where + ": " + what);
}

const json& Key(const json& j, const char* key, const std::string& file, const std::string& where,
                const char* expected) {
  if (!j.is_object()) Bad(file, where, "expected an object, found " + JsonExcerpt(j));
  const auto it = j.find(key);
  if (it == j.end())
    Bad(file, where, std::string("missing key \"") + key + "\" (" + expected + ")");
  return *it;
}

std::vector<double> Numbers(const json& v, size_t n, const std::string& file,
                            const std::string& where) {
  if (!v.is_array() || v.size() != n)
    Bad(file, where, "expected " + std::to_string(n) + " numbers, found " + JsonExcerpt(v));
  std::vector<double> out;
  for (const json& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>()))
      Bad(file, where,
          "expected " + std::to_string(n) + " finite numbers, found " + JsonExcerpt(v));
    out.push_back(x.get<double>());
  }
  return out;
}

double PositiveNumber(const json& v, const std::string& file, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0))
    Bad(file, where, "expected a number > 0, found " + JsonExcerpt(v));
  return v.get<double>();
}

int Id(const json& v, const std::string& file, const std::string& where) {
  if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > 999999)
    Bad(file, where, "expected an integer id from 0 to 999999, found " + JsonExcerpt(v));
  return int(v.get<int64_t>());
}

// A rotation given by 9 row-major numbers; BOP's are orthonormal to ~1e-6.
Eigen::Matrix3d Rotation(const std::vector<double>& r, const std::string& file,
                         const std::string& where) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = r[i];
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 ||
      R.determinant() < 0)
    Bad(file, where, "not a rotation (rows not orthonormal within 1e-3, or a reflection)");
  return R;
}

void RequireFile(const std::string& path, const char* what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    Fail(ExitCode::kNoInput, path + ": " + what +
                                 " not found; hint: is --bop-dataset the folder "
                                 "that holds models/ and the split folders?");
  if (S_ISDIR(st.st_mode)) Fail(ExitCode::kNoInput, path + ": expected a file, found a folder");
}

std::string Six(int id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", id);
  return buf;
}

// The image entry of a per-scene file (keys are image ids as strings).
const json& ImageEntry(const json& root, int im_id, const std::string& file) {
  if (!root.is_object()) Bad(file, "top level", "expected an object keyed by image id");
  const auto it = root.find(std::to_string(im_id));
  if (it == root.end())
    Bad(file, "\"" + std::to_string(im_id) + "\"",
        "no entry for image " + std::to_string(im_id) + " (" + std::to_string(root.size()) +
            " images listed)");
  return *it;
}

// The dataset's camera file for this split (camera_primesense.json for test_primesense, else
// camera.json), or "" when there is none: BOP gives the image size there.
std::string DatasetCamera(const BopFrameId& id) {
  std::error_code ec;
  const size_t us = id.split.find('_');
  if (us != std::string::npos) {
    const fs::path typed = fs::path(id.dataset) / ("camera" + id.split.substr(us) + ".json");
    if (fs::is_regular_file(typed, ec)) return typed.string();
  }
  const fs::path plain = fs::path(id.dataset) / "camera.json";
  return fs::is_regular_file(plain, ec) ? plain.string() : "";
}

void CheckImageSize(const BopFrame& f, const std::string& camera_json) {
  if (!camera_json.empty()) {
    const json cam = ReadJson(camera_json);
    const double w =
        PositiveNumber(Key(cam, "width", camera_json, "top level", "pixels"), camera_json, "width");
    const double h = PositiveNumber(Key(cam, "height", camera_json, "top level", "pixels"),
                                    camera_json, "height");
    if (w != f.width || h != f.height)
      Fail(ExitCode::kDataErr, f.depth_path + ": the depth image is " + std::to_string(f.width) +
                                   "x" + std::to_string(f.height) + ", but " + camera_json +
                                   " gives " + std::to_string(int64_t(w)) + "x" +
                                   std::to_string(int64_t(h)));
  }
  const double cx = f.K(0, 2), cy = f.K(1, 2);
  if (!(cx >= 0 && cx <= f.width && cy >= 0 && cy <= f.height))
    Fail(ExitCode::kDataErr, f.depth_path + ": the depth image is " + std::to_string(f.width) +
                                 "x" + std::to_string(f.height) +
                                 ", but cam_K's principal point (" + std::to_string(cx) + ", " +
                                 std::to_string(cy) + ") lies outside it: wrong image size?");
}

void ReadCamera(const std::string& file, int im_id, BopFrame* f) {
  const json root = ReadJson(file);
  const json& e = ImageEntry(root, im_id, file);
  const std::string at = "\"" + std::to_string(im_id) + "\"";
  const auto k = Numbers(Key(e, "cam_K", file, at, "9 numbers, row-major"), 9, file, at + ".cam_K");
  for (int i = 0; i < 9; ++i) f->K(i / 3, i % 3) = k[i];
  if (!(f->K(0, 0) > 0 && f->K(1, 1) > 0))
    Bad(file, at + ".cam_K", "the focal lengths fx, fy must be > 0");
  f->depth_scale = 1.0;  // BOP's default when the key is absent (older datasets)
  if (e.contains("depth_scale"))
    f->depth_scale = PositiveNumber(e["depth_scale"], file, at + ".depth_scale");
}

void ReadGt(const std::string& file, const std::string& info_file, int im_id, BopFrame* f) {
  const json root = ReadJson(file);
  const json& list = ImageEntry(root, im_id, file);
  const std::string at = "\"" + std::to_string(im_id) + "\"";
  if (!list.is_array()) Bad(file, at, "expected a list of objects, found " + JsonExcerpt(list));
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string w = at + "[" + std::to_string(i) + "]";
    BopGtObject o;
    o.obj_id = Id(Key(list[i], "obj_id", file, w, "an integer"), file, w + ".obj_id");
    o.model_to_camera.R = Rotation(
        Numbers(Key(list[i], "cam_R_m2c", file, w, "9 numbers"), 9, file, w + ".cam_R_m2c"), file,
        w + ".cam_R_m2c");
    const auto t =
        Numbers(Key(list[i], "cam_t_m2c", file, w, "3 numbers, mm"), 3, file, w + ".cam_t_m2c");
    o.model_to_camera.t = Eigen::Vector3d(t[0], t[1], t[2]) / 1000.0;
    f->objects.push_back(o);
  }
  std::error_code ec;
  if (!fs::exists(info_file, ec)) {
    f->warnings.push_back(info_file + ": not found: visible fractions unknown (taken as 1)");
    return;
  }
  f->has_gt_info = true;
  const json info_root = ReadJson(info_file);
  const json& infos = ImageEntry(info_root, im_id, info_file);
  if (!infos.is_array() || infos.size() != list.size())
    Bad(info_file, at,
        "expected a list of " + std::to_string(list.size()) +
            " entries (one per scene_gt.json object), found " + JsonExcerpt(infos));
  for (size_t i = 0; i < infos.size(); ++i) {
    const std::string w = at + "[" + std::to_string(i) + "]";
    const json& v = Key(infos[i], "visib_fract", info_file, w, "a fraction");
    if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= 1))
      Bad(info_file, w + ".visib_fract", "expected a fraction in [0, 1], found " + JsonExcerpt(v));
    f->objects[i].visible_fraction = v.get<double>();
  }
}

void BackProject(const Image16& depth, BopFrame* f) {
  f->width = depth.width;
  f->height = depth.height;
  const double fx = f->K(0, 0), fy = f->K(1, 1), cx = f->K(0, 2), cy = f->K(1, 2);
  const double to_m = f->depth_scale / 1000.0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  f->cloud.points.assign(depth.pixels.size(), Point(nan, nan, nan));
  f->depth_m.assign(depth.pixels.size(), 0.0f);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const size_t i = size_t(v) * depth.width + u;
      if (depth.pixels[i] == 0) continue;
      const double z = depth.pixels[i] * to_m;
      f->depth_m[i] = float(z);
      f->cloud.points[i] = Point(float((u - cx) * z / fx), float((v - cy) * z / fy), float(z));
    }
  }
  f->cloud.sensor_origin = Eigen::Vector3d::Zero();
}

}  // namespace

std::string BopSceneDir(const BopFrameId& id) {
  return (fs::path(id.dataset) / id.split / Six(id.scene_id)).string();
}

std::vector<std::string> BopFrameFiles(const BopFrameId& id) {
  const fs::path s = BopSceneDir(id);
  std::vector<std::string> files = {
      (s / "scene_camera.json").string(), (s / "scene_gt.json").string(),
      (s / "scene_gt_info.json").string(), (s / "depth" / (Six(id.im_id) + ".png")).string()};
  const std::string cam = DatasetCamera(id);
  if (!cam.empty()) files.push_back(cam);
  return files;
}

BopFrame ReadBopFrame(const BopFrameId& id) {
  if (id.scene_id < 0 || id.im_id < 0 || id.scene_id > 999999 || id.im_id > 999999)
    Fail(ExitCode::kUsage, "--scene-id " + std::to_string(id.scene_id) + " / --im-id " +
                               std::to_string(id.im_id) + ": expected ids from 0 to 999999");
  if (id.split.empty() || id.split.find('/') != std::string::npos || id.split == "..")
    Fail(ExitCode::kUsage,
         "--split '" + id.split + "': expected a split folder name (test, val, ...)");
  std::error_code ec;
  if (!fs::is_directory(id.dataset, ec))
    Fail(ExitCode::kNoInput, id.dataset + ": BOP dataset folder not found");
  const std::string scene = BopSceneDir(id);
  if (!fs::is_directory(scene, ec))
    Fail(ExitCode::kNoInput, scene + ": scene folder not found (split " + id.split + ", scene " +
                                 std::to_string(id.scene_id) + ")");
  BopFrame f;
  f.id = id;
  const std::string camera = (fs::path(scene) / "scene_camera.json").string();
  const std::string gt = (fs::path(scene) / "scene_gt.json").string();
  f.depth_path = (fs::path(scene) / "depth" / (Six(id.im_id) + ".png")).string();
  RequireFile(camera, "scene_camera.json");
  RequireFile(gt, "scene_gt.json");
  RequireFile(f.depth_path, "depth image");
  ReadCamera(camera, id.im_id, &f);
  ReadGt(gt, (fs::path(scene) / "scene_gt_info.json").string(), id.im_id, &f);
  const Image16 depth = ReadPng16(f.depth_path);
  f.width = depth.width;
  f.height = depth.height;
  CheckImageSize(f, DatasetCamera(id));
  BackProject(depth, &f);
  return f;
}

std::map<int, BopModelInfo> ReadBopModelsInfo(const std::string& path) {
  const json root = ReadJson(path);
  if (!root.is_object()) Bad(path, "top level", "expected an object keyed by object id");
  std::map<int, BopModelInfo> out;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string at = "\"" + Excerpt(it.key()) + "\"";
    int obj_id = -1;
    try {
      size_t used = 0;
      obj_id = std::stoi(it.key(), &used);
      if (used != it.key().size()) obj_id = -1;
    } catch (const std::exception&) {
    }
    if (obj_id < 0 || obj_id > 999999) Bad(path, at, "expected an object id (an integer) as key");
    BopModelInfo m;
    m.diameter =
        PositiveNumber(Key(it.value(), "diameter", path, at, "mm"), path, at + ".diameter") /
        1000.0;
    if (it.value().contains("symmetries_discrete")) {
      const json& list = it.value()["symmetries_discrete"];
      if (!list.is_array())
        Bad(path, at + ".symmetries_discrete", "expected a list of 4x4 transforms");
      for (size_t k = 0; k < list.size(); ++k) {
        const std::string w = at + ".symmetries_discrete[" + std::to_string(k) + "]";
        const auto v = Numbers(list[k], 16, path, w);
        Pose s;
        s.R = Rotation({v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]}, path, w);
        s.t = Eigen::Vector3d(v[3], v[7], v[11]) / 1000.0;
        if (v[12] != 0 || v[13] != 0 || v[14] != 0 || v[15] != 1)
          Bad(path, w, "the last row must be 0 0 0 1");
        m.symmetries_discrete.push_back(s);
      }
    }
    if (it.value().contains("symmetries_continuous")) {
      const json& list = it.value()["symmetries_continuous"];
      if (!list.is_array())
        Bad(path, at + ".symmetries_continuous", "expected a list of {axis, offset}");
      for (size_t k = 0; k < list.size(); ++k) {
        const std::string w = at + ".symmetries_continuous[" + std::to_string(k) + "]";
        const auto a = Numbers(Key(list[k], "axis", path, w, "3 numbers"), 3, path, w + ".axis");
        const auto o =
            Numbers(Key(list[k], "offset", path, w, "3 numbers, mm"), 3, path, w + ".offset");
        BopContinuousSymmetry s;
        s.axis = Eigen::Vector3d(a[0], a[1], a[2]);
        if (!(s.axis.norm() > 0)) Bad(path, w + ".axis", "the axis must not be zero");
        s.axis.normalize();
        s.offset = Eigen::Vector3d(o[0], o[1], o[2]) / 1000.0;
        m.symmetries_continuous.push_back(s);
      }
    }
    out[obj_id] = m;
  }
  if (out.empty()) Bad(path, "top level", "no objects listed");
  return out;
}

nlohmann::ordered_json BopTruth(const BopFrame& f, const std::string& cloud_name,
                                const std::string& models_ref) {
  nlohmann::ordered_json j;
  std::error_code ec;
  j["cloud"] = cloud_name;
  j["generator"] = "evorec-scene from-bop";
  j["models"] = models_ref;
  j["points"] = std::count_if(f.cloud.points.begin(), f.cloud.points.end(),
                              [](const Point& p) { return p.allFinite(); });
  j["organized"] = {{"width", f.width}, {"height", f.height}};
  j["sensor"] = {
      {"origin", {0, 0, 0}}, {"kind", "depth-camera"}, {"resolution", {f.width, f.height}}};
  std::vector<double> k;
  for (int i = 0; i < 9; ++i) k.push_back(f.K(i / 3, i % 3));
  j["camera"] = {{"K", k}, {"width", f.width}, {"height", f.height}};
  j["bop"] = {{"dataset", fs::absolute(f.id.dataset, ec).lexically_normal().string()},
              {"split", f.id.split},
              {"scene_id", f.id.scene_id},
              {"im_id", f.id.im_id},
              {"depth", fs::absolute(f.depth_path, ec).lexically_normal().string()},
              {"depth_scale", f.depth_scale}};
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  for (size_t i = 0; i < f.objects.size(); ++i) {
    const BopGtObject& o = f.objects[i];
    nlohmann::ordered_json e;
    e["model"] = BopModelName(o.obj_id);
    e["obj_id"] = o.obj_id;
    e["instance"] = i;
    std::vector<double> r, t(o.model_to_camera.t.data(), o.model_to_camera.t.data() + 3), m;
    for (int a = 0; a < 9; ++a) r.push_back(o.model_to_camera.R(a / 3, a % 3));
    const Eigen::Matrix4d T = o.model_to_camera.Matrix();
    for (int a = 0; a < 16; ++a) m.push_back(T(a / 4, a % 4));
    e["R"] = r;
    e["t"] = t;
    e["T"] = m;
    if (f.has_gt_info) e["visible_fraction"] = o.visible_fraction;
    objects.push_back(e);
  }
  j["objects"] = objects;
  return j;
}

std::string BopModelName(int obj_id) { return "obj_" + Six(obj_id); }
std::string BopModelFile(int obj_id) { return BopModelName(obj_id) + ".ply"; }

}  // namespace evorec::io
