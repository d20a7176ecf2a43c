// `evorec info FILE`: what a cloud or mesh file holds (format, points, fields, faces, bounds,
// NaN/Inf counts, dense flag, organized size), as text or, with --json, as JSON on stdout.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "core/log.h"
#include "io/cloud_io.h"

namespace evorec::cli {
namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Six significant digits, but a tenth of a millimetre for coordinates far from zero (1e6 m).
std::string Text(const Eigen::Vector3d& v) {
  std::string s = "[";
  for (int i = 0; i < 3; ++i) {
    char buf[48];
    std::snprintf(buf, sizeof buf, std::abs(v[i]) >= kLargeCoordinate ? "%.4f" : "%.6g", v[i]);
    s += (i ? ", " : "") + std::string(buf);
  }
  return s + "]";
}

nlohmann::json InfoJson(const std::string& file, const io::FileContents& c) {
  const io::FileInfo& i = c.info;
  const size_t finite = i.points - i.nan_points - i.inf_points;
  nlohmann::json j = {{"file", file},
                      {"format", i.format},
                      {"points", i.points},
                      {"finite_points", finite},
                      {"nan_points", i.nan_points},
                      {"inf_points", i.inf_points},
                      {"fields", i.fields},
                      {"normals", c.cloud.has_normals()},
                      {"faces", i.faces},
                      {"dense", i.dense_flag},
                      {"organized", i.height > 1},
                      {"width", i.height > 1 ? i.width : i.points},
                      {"height", i.height > 1 ? i.height : size_t(1)},
                      {"warnings", i.warnings}};
  if (finite > 0)
    j["bounds"] = {{"min", Vec(i.bounds.min)}, {"max", Vec(i.bounds.max)},
                   {"extent", Vec(i.bounds.Extent())}};
  else
    j["bounds"] = nullptr;
  j["sensor_origin"] = c.cloud.sensor_origin ? Vec(*c.cloud.sensor_origin) : nlohmann::json(nullptr);
  return j;
}

void PrintText(const std::string& file, const io::FileContents& c) {
  const io::FileInfo& i = c.info;
  std::string fields;
  for (const std::string& f : i.fields) fields += (fields.empty() ? "" : " ") + f;
  std::cout << "file:      " << file << "\n"
            << "format:    " << i.format << "\n"
            << "points:    " << i.points << " (finite " << i.points - i.nan_points - i.inf_points
            << ", NaN " << i.nan_points << ", Inf " << i.inf_points << ")\n"
            << "fields:    " << fields << (c.cloud.has_normals() ? " (normals read)" : "") << "\n"
            << "faces:     " << i.faces << "\n"
            << "dense:     " << (i.dense_flag ? "true" : "false") << "\n"
            << "organized: ";
  if (i.height > 1)
    std::cout << i.width << " x " << i.height << "\n";
  else
    std::cout << "no\n";
  if (i.points > i.nan_points + i.inf_points)
    std::cout << "bounds:    min " << Text(i.bounds.min) << " max " << Text(i.bounds.max)
              << " extent " << Text(i.bounds.Extent()) << "\n";
  else
    std::cout << "bounds:    none (no finite points)\n";
  if (c.cloud.sensor_origin) std::cout << "viewpoint: " << Text(*c.cloud.sensor_origin) << "\n";
}

}  // namespace

Command AddInfoCommand(CLI::App& root) {
  CLI::App* app = root.add_subcommand("info", "Describe a cloud or mesh file (PCD, PLY, XYZ, OBJ, STL)");
  struct Options {
    std::string file;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  app->add_option("FILE", opt->file, "Cloud or mesh file; - reads stdin")->required();
  app->add_flag("--json", opt->json, "Print the description as JSON on stdout");
  app->footer(
      "Examples:\n  evorec info scan.pcd\n  evorec info --json model.ply\n"
      "  cat scan.pcd | evorec info -");
  return {app, [opt] {
            const io::FileContents c = io::ReadAny(opt->file);
            for (const std::string& w : c.info.warnings) log::Warn(w);
            if (opt->json)
              std::cout << InfoJson(opt->file, c).dump(2) << "\n";
            else
              PrintText(opt->file, c);
            return 0;
          }};
}

}  // namespace evorec::cli
