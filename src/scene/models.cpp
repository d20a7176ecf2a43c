// The ten built-in models, built from primitives in metres (z up, base on z = 0), and their
// writer. Parts are unions: hidden ends are left open so no interior surface is sampled.
#include "scene/models.h"

#include <nlohmann/json.hpp>

#include <filesystem>

#include "core/error.h"
#include "io/cloud_io.h"
#include "io/atomic_file.h"
#include "scene/mesh_builder.h"

namespace evorec::scene {
namespace {

using V = Eigen::Vector3d;
constexpr int kSeg = 48;      // angular steps of revolution surfaces
constexpr int kTubeSeg = 20;  // angular steps of tubes

Mesh Mallet() {
  // Head along x, handle along z: a 180-degree turn about z maps it onto itself.
  Mesh m = Cylinder({-0.06, 0, 0.215}, {0.06, 0, 0.215}, 0.035, kSeg);
  // The handle's top end is left open: it ends inside the head, so no hidden cap is sampled.
  Append(m, Cylinder({0, 0, 0}, {0, 0, 0.215 - 0.033}, 0.013, kTubeSeg, true, false));
  return m;
}

Mesh Ewer() {
  const std::vector<ProfilePoint> profile = {
      {0, 0},        {0.035, 0},     {0.046, 0.02},  {0.052, 0.05}, {0.052, 0.08},
      {0.047, 0.11}, {0.036, 0.14},  {0.024, 0.165}, {0.018, 0.185}, {0.019, 0.2},
      {0.027, 0.215}, {0.027, 0.22}, {0, 0.22}};
  Mesh m = Revolution(profile, kSeg);
  // Handle at -x from shoulder to belly, its ends buried a few millimetres inside the body.
  const auto handle = Bezier(V(-0.034, 0, 0.14), V(-0.11, 0, 0.18), V(-0.115, 0, 0.06),
                             V(-0.048, 0, 0.05), 28);
  Append(m, Tube(handle, std::vector<double>(handle.size(), 0.006), kTubeSeg, false, false));
  // Tapered spout at +x, open end buried in the body, tip capped.
  const auto spout = Bezier(V(0.04, 0, 0.07), V(0.07, 0, 0.1), V(0.09, 0, 0.14), V(0.105, 0, 0.18), 16);
  std::vector<double> radius;
  for (size_t i = 0; i < spout.size(); ++i) radius.push_back(0.012 - 0.007 * double(i) / (spout.size() - 1));
  Append(m, Tube(spout, radius, kTubeSeg, false, true));
  return m;
}

Mesh Burner() {
  // Bunsen-type burner: chamfered base, riser tube, flared head, gas inlet (+x), valve knob (+y).
  Mesh m = Revolution({{0, 0}, {0.06, 0}, {0.06, 0.011}, {0.056, 0.015}, {0, 0.015}}, kSeg);
  Append(m, Cylinder({0, 0, 0.014}, {0, 0, 0.131}, 0.012, kTubeSeg, false, false));
  Append(m, Revolution({{0, 0.125}, {0.0125, 0.125}, {0.03, 0.15}, {0.03, 0.16}, {0, 0.16}}, kSeg));
  Append(m, Cylinder({0.008, 0, 0.045}, {0.058, 0, 0.045}, 0.005, kTubeSeg, false, true));
  Append(m, Cylinder({0, 0.008, 0.08}, {0, 0.032, 0.08}, 0.01, kTubeSeg, false, true));
  return m;
}

Mesh Horse() {
  Mesh m = Ellipsoid({0, 0, 0.09}, {0.07, 0.03, 0.035}, kSeg);
  for (double x : {-0.045, 0.045})
    for (double y : {-0.018, 0.018})
      Append(m, Cylinder({x, y, 0}, {x, y, 0.085}, 0.008, kTubeSeg, true, false));
  Append(m, Cylinder({0.05, 0, 0.1}, {0.085, 0, 0.16}, 0.014, kTubeSeg, false, false));
  Append(m, Ellipsoid({0.1, 0, 0.165}, {0.035, 0.015, 0.018}, 32));
  Append(m, Cylinder({-0.065, 0, 0.1}, {-0.095, 0, 0.06}, 0.005, kTubeSeg, false, true));
  return m;
}

Mesh Mug() {
  // Thick-walled cup (outer wall, rim, inner wall, inner floor) and a D-shaped handle whose open
  // ends sit inside the 4 mm wall.
  const double ro = 0.041, ri = 0.037, h = 0.095;
  Mesh m = Revolution({{0, 0}, {ro, 0}, {ro, h}, {ri, h}, {ri, 0.006}, {0, 0.006}}, kSeg);
  std::vector<V> arc;
  for (int i = 0; i <= 24; ++i) {
    const double phi = -M_PI / 2 + M_PI * i / 24;
    arc.push_back(V(ro - 0.001, 0, 0.05) + 0.03 * V(std::cos(phi), 0, std::sin(phi)));
  }
  Append(m, Tube(arc, std::vector<double>(arc.size(), 0.0055), kTubeSeg, false, false));
  return m;
}

Mesh BoxModel(double sx, double sy, double sz) { return Box({sx, sy, sz}, {0, 0, sz / 2}); }

}  // namespace

std::vector<BuiltinModel> BuiltinModels() {
  return {
      {"mallet", "wooden mallet: cylindrical head on a round handle", true, Mallet()},
      {"ewer", "ewer: bulging vase with neck, handle and spout", false, Ewer()},
      {"burner", "Bunsen-type burner with gas inlet and valve knob", false, Burner()},
      {"horse", "toy horse: body, four legs, neck, head and tail", false, Horse()},
      {"mug", "mug with a D-shaped handle", false, Mug()},
      {"box_book", "flat box 20 x 14 x 3 cm", true, BoxModel(0.20, 0.14, 0.03)},
      {"box_bar", "long box 25 x 6 x 6 cm", true, BoxModel(0.25, 0.06, 0.06)},
      {"box_cereal", "tall box 19 x 7 x 28 cm", true, BoxModel(0.19, 0.07, 0.28)},
      {"box_small", "small box 8 x 6 x 5 cm", true, BoxModel(0.08, 0.06, 0.05)},
      {"box_cube", "cube 10 x 10 x 10 cm", true, BoxModel(0.10, 0.10, 0.10)},
  };
}

std::string ModelsJson(const std::vector<BuiltinModel>& models, size_t points_per_model) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const BuiltinModel& m : models)
    list.push_back({{"name", m.name}, {"file", m.name + ".ply"}, {"units", "m"},
                    {"symmetric", m.symmetric}, {"points", points_per_model},
                    {"description", m.description}});
  nlohmann::ordered_json doc;
  doc["models"] = list;
  return doc.dump(2) + "\n";
}

void WriteBuiltinModels(const std::string& dir, bool force) {
  namespace fs = std::filesystem;
  const std::vector<BuiltinModel> models = BuiltinModels();
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    Fail(ExitCode::kCantCreate, "--out " + dir + ": exists and is not a folder; pick another path");
  std::vector<std::string> files = {(fs::path(dir) / "models.json").string()};
  for (const BuiltinModel& m : models) files.push_back((fs::path(dir) / (m.name + ".ply")).string());
  if (!force)
    for (const std::string& f : files)
      if (fs::exists(f, ec))
        Fail(ExitCode::kCantCreate, f + ": already exists; pass --force to overwrite");
  fs::create_directories(dir, ec);
  if (ec) Fail(ExitCode::kCantCreate, "--out " + dir + ": cannot create the folder: " + ec.message());
  for (const BuiltinModel& m : models)
    io::WriteMesh((fs::path(dir) / (m.name + ".ply")).string(), m.mesh, true);
  io::WriteFileAtomic(files[0], ModelsJson(models), true);
}

}  // namespace evorec::scene
