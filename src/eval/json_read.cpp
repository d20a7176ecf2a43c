// JSON reading with located errors (line/column for syntax, key paths for content).
#include "eval/json_read.h"

#include <cmath>

#include "core/error.h"
#include "io/json_text.h"

namespace evorec::eval {

nlohmann::json ReadJsonFile(const std::string& path) { return io::ReadJson(path); }

const nlohmann::json& Need(const nlohmann::json& j, const char* key, const std::string& file,
                           const std::string& where, const char* expected) {
  if (!j.is_object() || !j.contains(key))
    Fail(ExitCode::kDataErr, file + ": " + where + ": missing key \"" + key + "\" (expected " +
                                 expected + ")");
  return j[key];
}

std::string NeedString(const nlohmann::json& j, const char* key, const std::string& file,
                       const std::string& where) {
  const auto& v = Need(j, key, file, where, "a string");
  if (!v.is_string())
    Fail(ExitCode::kDataErr, file + ": " + where + "." + key + ": expected a string, found " + io::JsonExcerpt(v));
  return v.get<std::string>();
}

double NeedNumber(const nlohmann::json& j, const char* key, const std::string& file,
                  const std::string& where) {
  const auto& v = Need(j, key, file, where, "a number");
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    Fail(ExitCode::kDataErr, file + ": " + where + "." + key + ": expected a finite number, found " + io::JsonExcerpt(v));
  return v.get<double>();
}

namespace {

std::vector<double> Numbers(const nlohmann::json& v, size_t count, const std::string& file,
                            const std::string& where) {
  if (!v.is_array() || v.size() != count)
    Fail(ExitCode::kDataErr, file + ": " + where + ": expected an array of " + std::to_string(count) +
                                 " numbers, found " + (v.is_array() ? std::to_string(v.size()) + " elements" : io::JsonExcerpt(v)));
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      Fail(ExitCode::kDataErr, file + ": " + where + "[" + std::to_string(i) +
                                   "]: expected a finite number, found " + io::JsonExcerpt(v[i]));
    out.push_back(v[i].get<double>());
  }
  return out;
}

}  // namespace

Pose NeedPose(const nlohmann::json& j, const std::string& file, const std::string& where) {
  Pose p;
  if (j.is_object() && j.contains("R") && j.contains("t")) {
    const auto R = Numbers(j["R"], 9, file, where + ".R"), t = Numbers(j["t"], 3, file, where + ".t");
    for (int i = 0; i < 9; ++i) p.R(i / 3, i % 3) = R[size_t(i)];
    p.t = Eigen::Vector3d(t[0], t[1], t[2]);
  } else if (j.is_object() && j.contains("T")) {
    const auto T = Numbers(j["T"], 16, file, where + ".T");
    for (int i = 0; i < 12; ++i) {
      if (i % 4 == 3)
        p.t[i / 4] = T[size_t(i)];
      else
        p.R(i / 4, i % 4) = T[size_t(i)];
    }
  } else {
    Fail(ExitCode::kDataErr, file + ": " + where + ": missing key \"R\" and \"t\" (or \"T\"): expected "
                                 "a pose (R 9 numbers row-major, t 3 numbers in metres)");
  }
  if ((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).norm() > 1e-3 || p.R.determinant() < 0)
    Fail(ExitCode::kDataErr, file + ": " + where + ".R: not a rotation (orthonormal, det +1 "
                                 "within 1e-3); write R row-major");
  return p;
}

}  // namespace evorec::eval
