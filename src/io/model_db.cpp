// Loads a model folder: models.json entries, a BOP models_info.json (obj_%06d.ply in mm, with
// diameters and symmetries) or every model file, sorted by name; meshes sampled, clouds cleaned and
// capped, units scaled to metres, normals estimated when missing.
#include "io/model_db.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "core/random.h"
#include "geometry/normals.h"
#include "geometry/principal_axes.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/io_util.h"
#include "io/json_text.h"

namespace evorec::io {
namespace {
namespace fs = std::filesystem;

struct Entry {
  std::string name, file;
  double scale = 1.0;
  bool symmetric = false;
  size_t points = 0;  // 0: the options' default
  int bop_obj_id = 0;
  BopModelInfo bop;  // when bop_obj_id > 0
};

bool IsModelFile(const std::string& name) {
  const std::string ext = detail::Extension(name);
  return ext == "pcd" || ext == "ply" || ext == "obj" || ext == "stl" || ext == "xyz" ||
         ext == "txt";
}

std::string Stem(const std::string& file) {
  std::string base = fs::path(file).filename().string();
  const size_t dot = base.rfind('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

uint64_t NameSeed(uint64_t seed, const std::string& name) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  return SplitMix64(seed ^ h).Next();
}

[[noreturn]] void JsonError(const std::string& json_path, const std::string& key,
                            const std::string& message) {
  Fail(ExitCode::kDataErr, json_path + ": " + key + ": " + message);
}

std::vector<Entry> ParseModelsJson(const std::string& json_path,
                                   std::vector<std::string>* warnings) {
  const nlohmann::json root = ReadJson(json_path);
  if (!root.is_object() || !root.contains("models") || !root["models"].is_array())
    JsonError(json_path, "models", "expected a top-level object with a \"models\" array");
  std::vector<Entry> entries;
  const auto& models = root["models"];
  for (size_t i = 0; i < models.size(); ++i) {
    const auto& m = models[i];
    const std::string at = "models[" + std::to_string(i) + "]";
    if (!m.is_object())
      JsonError(json_path, at, "expected an object, found " + std::string(m.type_name()));
    Entry e;
    for (auto it = m.begin(); it != m.end(); ++it) {
      const std::string key = at + "." + Excerpt(it.key());
      const auto& v = it.value();
      if (it.key() == "file") {
        if (!v.is_string() || v.get<std::string>().empty())
          JsonError(json_path, key, "expected a file name (string), found " + JsonExcerpt(v));
        e.file = v.get<std::string>();
      } else if (it.key() == "name") {
        if (!v.is_string() || v.get<std::string>().empty())
          JsonError(json_path, key, "expected a non-empty string, found " + JsonExcerpt(v));
        e.name = v.get<std::string>();
      } else if (it.key() == "units") {
        const std::string u = v.is_string() ? v.get<std::string>() : "";
        if (u == "m")
          e.scale = 1.0;
        else if (u == "cm")
          e.scale = 0.01;
        else if (u == "mm")
          e.scale = 0.001;
        else
          JsonError(json_path, key, "expected \"m\", \"cm\" or \"mm\", found " + JsonExcerpt(v));
      } else if (it.key() == "symmetric") {
        if (!v.is_boolean())
          JsonError(json_path, key, "expected true or false, found " + JsonExcerpt(v));
        e.symmetric = v.get<bool>();
      } else if (it.key() == "points") {
        if (!v.is_number_integer() || v.get<int64_t>() < 3 || v.get<int64_t>() > 100000000)
          JsonError(json_path, key,
                    "expected an integer from 3 to 100000000, found " + JsonExcerpt(v));
        e.points = size_t(v.get<int64_t>());
      } else if (it.key() == "description") {
        if (!v.is_string()) JsonError(json_path, key, "expected a string, found " + JsonExcerpt(v));
      } else {
        warnings->push_back(json_path + ": " + key + ": unknown key ignored");
      }
    }
    if (e.file.empty()) JsonError(json_path, at + ".file", "missing (every model needs its file)");
    if (e.name.empty()) e.name = Stem(e.file);
    for (const Entry& other : entries)
      if (other.name == e.name)
        JsonError(json_path, at + ".name", "duplicated model name \"" + Excerpt(e.name) + "\"");
    entries.push_back(e);
  }
  if (entries.empty())
    JsonError(json_path, "models", "the array is empty; list at least one model");
  return entries;
}

std::vector<Entry> ScanFolder(const std::string& folder);

// A BOP models folder: models_info.json lists the objects (obj_%06d.ply, millimetres); their
// diameters and symmetries come from there.
std::vector<Entry> BopEntries(const std::string& info_path) {
  std::vector<Entry> entries;
  for (const auto& [obj_id, info] : ReadBopModelsInfo(info_path)) {
    Entry e;
    e.name = BopModelName(obj_id);
    e.file = BopModelFile(obj_id);
    e.scale = 0.001;
    e.bop_obj_id = obj_id;
    e.bop = info;
    e.symmetric = !info.symmetries_discrete.empty() || !info.symmetries_continuous.empty();
    entries.push_back(e);
  }
  return entries;
}

// The database's entries and the index file they come from ("" when the folder is scanned).
std::vector<Entry> Entries(const std::string& folder, std::string* index,
                           std::vector<std::string>* warnings) {
  struct stat st;
  const std::string json = (fs::path(folder) / "models.json").string();
  const std::string info = (fs::path(folder) / "models_info.json").string();
  if (::stat(json.c_str(), &st) == 0) {
    *index = json;
    return ParseModelsJson(json, warnings);
  }
  if (::stat(info.c_str(), &st) == 0) {
    *index = info;
    return BopEntries(info);
  }
  index->clear();
  return ScanFolder(folder);
}

std::vector<Entry> ScanFolder(const std::string& folder) {
  std::vector<Entry> entries;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string base = it->path().filename().string();
    if (base.empty() || base[0] == '.' || !IsModelFile(base)) continue;
    std::error_code ec2;
    if (!fs::is_regular_file(it->path(), ec2)) continue;  // follows symlinks
    Entry e;
    e.name = Stem(base);
    e.file = base;
    entries.push_back(e);
  }
  if (ec) Fail(ExitCode::kNoInput, folder + ": cannot list the folder: " + ec.message());
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.name != b.name ? a.name < b.name : a.file < b.file;
  });
  for (size_t i = 1; i < entries.size(); ++i)
    if (entries[i].name == entries[i - 1].name)
      Fail(ExitCode::kDataErr, folder + ": two model files are named \"" + entries[i].name +
                                   "\" (" + entries[i - 1].file + ", " + entries[i].file +
                                   "); hint: remove one or name them in a models.json");
  return entries;
}

// Random subset of `keep` points, in their original order (deterministic for a seed).
void Downsample(Cloud& cloud, size_t keep, uint64_t seed) {
  const size_t n = cloud.size();
  if (keep == 0 || n <= keep) return;
  std::vector<uint32_t> idx(n);
  for (size_t i = 0; i < n; ++i) idx[i] = uint32_t(i);
  SplitMix64 rng(seed);
  for (size_t i = 0; i < keep; ++i) std::swap(idx[i], idx[i + rng.Below(n - i)]);
  idx.resize(keep);
  std::sort(idx.begin(), idx.end());
  Cloud out;
  out.sensor_origin = cloud.sensor_origin;
  out.origin = cloud.origin;
  for (uint32_t i : idx) {
    out.points.push_back(cloud.points[i]);
    if (cloud.has_normals()) out.normals.push_back(cloud.normals[i]);
  }
  cloud = std::move(out);
}

// < 3 points, all identical, or on one line: no pose can be recovered from it. True when the
// points lie in one plane (usable, but its pose is ambiguous: turns about the normal, flips).
bool CheckUsable(const std::string& path, const Cloud& cloud) {
  if (cloud.size() < 3)
    Fail(ExitCode::kDataErr, path + ": model unusable: " + std::to_string(cloud.size()) +
                                 " finite points, need at least 3 not on one line");
  const Eigen::Vector3d spread = geometry::PrincipalAxesOf(cloud.points).spread;  // largest first
  if (!(spread[0] > 0))
    Fail(ExitCode::kDataErr,
         path + ": model unusable: all " + std::to_string(cloud.size()) + " points are identical");
  if (spread[1] <= 1e-10 * spread[0])
    Fail(ExitCode::kDataErr, path + ": model unusable: all points lie on one line (collinear)");
  return spread[2] <= 1e-8 * spread[0];
}

std::string ModelPath(const std::string& folder, const Entry& e) {
  return fs::path(e.file).is_absolute() ? e.file : (fs::path(folder) / e.file).string();
}

constexpr size_t kMaxMeshSamples = 1000000;

// The surface samples of a mesh model: its "points", else the options' count, seeded by name.
void SampleModelMesh(Model& m, const Entry& e, const Mesh& mesh, const ModelLoadOptions& options,
                     std::vector<std::string>* warnings) {
  size_t count = e.points ? e.points : options.mesh_points;
  if (count > kMaxMeshSamples) {  // 1e8 samples took 4.7 GB and 40 s, for 4000 used (case 40)
    warnings->push_back(
        "model " + log::Printable(e.name) + ": \"points\": " + std::to_string(count) +
        " surface samples would need about " + std::to_string(count * 28 / 1000000) +
        " MB; sampling " + std::to_string(kMaxMeshSamples) +
        " (searches use a few thousand: --max-points)");
    count = kMaxMeshSamples;
  }
  try {
    m.cloud = SampleMesh(mesh, count, NameSeed(options.seed, e.name));
  } catch (const Error& err) {
    Fail(err.code(), m.file + ": " + err.what());
  }
  DropNonFinite(m.cloud);
}

// Scale, usability, centroid, diameter, BOP facts and unit normals of a loaded model.
void FinishModel(Model& m, const Entry& e, std::vector<std::string>* warnings) {
  if (e.scale != 1.0) {
    for (Point& p : m.cloud.points) p = (p.cast<double>() * e.scale).cast<float>();
    m.cloud.origin *= e.scale;
    if (m.cloud.sensor_origin) *m.cloud.sensor_origin *= e.scale;
  }
  if (CheckUsable(m.file, m.cloud))  // bad-inputs.md case 20
    warnings->push_back("model " + log::Printable(e.name) +
                        ": pose ambiguous: all its points lie in one plane (a plate), so turns "
                        "about its normal and flips over fit a view equally well");
  m.centroid = Centroid(m.cloud);
  m.diameter = Diameter(m.cloud.points);
  if (e.bop_obj_id > 0) {  // BOP's thresholds are fractions of its own diameter
    m.bop_obj_id = e.bop_obj_id;
    m.diameter = e.bop.diameter;
    m.symmetries_discrete = e.bop.symmetries_discrete;
    m.symmetries_continuous = e.bop.symmetries_continuous;
  }
  bool normals_ok = m.cloud.has_normals();
  for (size_t i = 0; normals_ok && i < m.cloud.size(); ++i) {
    const float len = m.cloud.normals[i].norm();
    normals_ok = std::isfinite(len) && len > 0.5f;
    if (normals_ok) m.cloud.normals[i] /= len;
  }
  if (!normals_ok) {
    geometry::NormalOptions no;
    no.away_from = m.centroid - m.cloud.origin;
    const geometry::NormalStats s = geometry::EstimateNormals(m.cloud, no);
    if (s.duplicates > 0)
      warnings->push_back("model " + log::Printable(e.name) + ": " + std::to_string(s.duplicates) +
                          " of " + std::to_string(m.cloud.size()) + " points are duplicates");
    if (s.degenerate > 0)
      warnings->push_back("model " + log::Printable(e.name) + ": " + std::to_string(s.degenerate) +
                          " points have no well-defined normal (too few distinct neighbours); "
                          "they point away from the centroid");
  }
}

Model LoadModel(const std::string& folder, const Entry& e, const ModelLoadOptions& options,
                std::vector<std::string>* warnings) {
  Model m;
  m.name = e.name;
  m.file = ModelPath(folder, e);
  m.symmetric = e.symmetric;
  m.scale = e.scale;
  FileContents contents = ReadAny(m.file);
  for (const std::string& w : contents.info.warnings) warnings->push_back(w);
  if (!contents.faces.empty()) {
    const Mesh mesh{std::move(contents.cloud.points), std::move(contents.faces),
                    contents.cloud.origin};
    SampleModelMesh(m, e, mesh, options, warnings);
  } else {
    m.cloud = std::move(contents.cloud);
    const DropCounts dropped = DropNonFinite(m.cloud);
    if (dropped.nan + dropped.inf > 0)
      warnings->push_back("model " + log::Printable(e.name) + ": dropped " +
                          std::to_string(dropped.nan) + " NaN and " + std::to_string(dropped.inf) +
                          " Inf points");
    size_t cap = options.max_points;
    if (e.points) cap = cap ? std::min(cap, e.points) : e.points;
    Downsample(m.cloud, cap, NameSeed(options.seed, e.name));
  }
  FinishModel(m, e, warnings);
  return m;
}

}  // namespace

Model ModelFromMesh(const std::string& name, bool symmetric, const Mesh& mesh,
                    const ModelLoadOptions& options, std::vector<std::string>* warnings) {
  Entry e;
  e.name = name;
  e.file = "builtin:" + name;
  e.symmetric = symmetric;
  Model m;
  m.name = name;
  m.file = e.file;
  m.symmetric = symmetric;
  std::vector<std::string> ignored;
  std::vector<std::string>* w = warnings ? warnings : &ignored;
  SampleModelMesh(m, e, mesh, options, w);
  FinishModel(m, e, w);
  return m;
}

const Model* ModelDatabase::Find(const std::string& name) const {
  for (const Model& m : models)
    if (m.name == name) return &m;
  return nullptr;
}

std::vector<std::string> ModelDatabaseFiles(const std::string& folder) {
  struct stat st;
  if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return {};
  std::vector<std::string> files, ignored;
  std::string index;
  const std::vector<Entry> entries = Entries(folder, &index, &ignored);
  if (!index.empty()) files.push_back(index);
  for (const Entry& e : entries) files.push_back(ModelPath(folder, e));
  return files;
}

ModelDatabase LoadModelDatabase(const std::string& folder, const ModelLoadOptions& options) {
  struct stat st;
  if (::stat(folder.c_str(), &st) != 0)
    Fail(ExitCode::kNoInput, folder +
                                 ": models folder not found; hint: create one with "
                                 "`evorec-scene models --out DIR`");
  if (!S_ISDIR(st.st_mode))
    Fail(ExitCode::kNoInput, folder + ": expected a models folder, found a file");
  ModelDatabase db;
  db.folder = folder;
  std::string index;
  const std::vector<Entry> entries = Entries(folder, &index, &db.warnings);
  if (entries.empty())
    Fail(ExitCode::kNoInput,
         folder + ": no model files (.pcd .ply .obj .stl .xyz .txt) in the folder");
  for (const Entry& e : entries) db.models.push_back(LoadModel(folder, e, options, &db.warnings));
  return db;
}

}  // namespace evorec::io
