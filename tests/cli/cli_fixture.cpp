// Builds the shared CLI test inputs once per build tree (flock-guarded) with evorec-scene.
#include "cli_fixture.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "io/cloud_io.h"

namespace evorec::clitest {
namespace fs = std::filesystem;

std::string EvorecBin() { return EVOREC_BIN; }
std::string SceneBin() { return EVOREC_SCENE_BIN; }

std::string ShiftedDatabase(const std::string& to, const Eigen::Vector3d& offset) {
  const std::string& from = SharedInputs().db;
  fs::create_directories(to);
  for (const char* m : {"mug", "horse", "box_cube"}) {
    Mesh shifted = io::ReadMesh(from + "/" + m + ".ply");
    shifted.origin += offset;  // the same vertices, far away: written as doubles
    io::WriteMesh(to + "/" + m + ".ply", shifted);
  }
  fs::copy_file(from + "/models.json", to + "/models.json");
  return to;
}

namespace {

// Rebuilt when either binary changes (a stale target from an older generator would mislead).
std::string Stamp() {
  const auto t = [](const std::string& f) {
    return std::to_string(fs::last_write_time(f).time_since_epoch().count());
  };
  return t(EvorecBin()) + " " + t(SceneBin());
}

void Must(const Proc& p, const std::string& what) {
  if (p.code != 0) throw std::runtime_error(what + " failed (" + std::to_string(p.code) + "): " + p.err);
}

void Build(const std::string& root) {
  const std::string full = root + "/full", db = root + "/db";
  fs::create_directories(db);
  Must(Exec({SceneBin(), "-q", "models", "--out", full, "--force"}), "evorec-scene models");
  for (const char* m : {"mug", "horse", "box_cube"})
    fs::copy_file(full + "/" + m + ".ply", db + "/" + m + ".ply", fs::copy_options::overwrite_existing);
  WriteAll(db + "/models.json",
           R"({"models": [{"name": "mug", "file": "mug.ply", "points": 600},
                          {"name": "horse", "file": "horse.ply", "points": 600},
                          {"name": "box_cube", "file": "box_cube.ply", "points": 600}]})");
  Must(Exec({SceneBin(), "-q", "target", "--models", db, "--model", "mug", "--out", root + "/target.pcd",
            "--truth", root + "/target_truth.json", "--seed", "5", "--points", "1500", "--noise", "0.0005",
            "--force"}),
       "evorec-scene target");
  Must(Exec(RecognizeArgs(root + "/target.pcd", {"--json", root + "/result.json"}, db)), "evorec recognize");
  WriteAll(root + "/ready", Stamp());
}

}  // namespace

const Inputs& SharedInputs() {
  static Inputs in = [] {
    const std::string root = std::string(EVOREC_BINARY_DIR) + "/cli_test_inputs";
    fs::create_directories(root);
    const int lock = open((root + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    flock(lock, LOCK_EX);
    if (ReadAll(root + "/ready") != Stamp()) Build(root);
    flock(lock, LOCK_UN);
    close(lock);
    return Inputs{root + "/db", root + "/target.pcd", root + "/target_truth.json", root + "/result.json"};
  }();
  return in;
}

std::vector<std::string> WithOptions(std::vector<std::string> a, const std::vector<std::string>& extra) {
  for (size_t i = 0; i < extra.size(); ++i) {
    bool replaced = false;
    for (size_t k = 2; k + 1 < a.size() && i + 1 < extra.size(); k += 2)
      if (a[k] == extra[i]) {
        a[k + 1] = extra[++i];
        replaced = true;
        break;
      }
    if (!replaced) a.push_back(extra[i]);
  }
  return a;
}

std::vector<std::string> RecognizeArgs(const std::string& target, const std::vector<std::string>& extra,
                                       const std::string& db) {
  std::vector<std::string> a = {EvorecBin(), "recognize", "--models", db.empty() ? SharedInputs().db : db,
                                "--target", target, "--backend", "cpu", "--particles", "16",
                                "--generations", "15", "--max-points", "400", "--search-points", "200",
                                "--seed", "1"};
  return WithOptions(a, extra);
}

Pose12 FirstDetection(const std::string& json_text) {
  const nlohmann::json j = nlohmann::json::parse(json_text);
  const nlohmann::json& d = j.at("detections").at(0);
  return {d.at("model").get<std::string>(), d.at("R").get<std::vector<double>>(),
          d.at("t").get<std::vector<double>>()};
}

double RotationDeg(const std::vector<double>& a, const std::vector<double>& b) {
  Eigen::Matrix3d A, B;
  for (int i = 0; i < 9; ++i) {
    A(i / 3, i % 3) = a.at(size_t(i));
    B(i / 3, i % 3) = b.at(size_t(i));
  }
  const double c = std::clamp(((A.transpose() * B).trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

double Distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < 3; ++i) s += (a.at(i) - b.at(i)) * (a.at(i) - b.at(i));
  return std::sqrt(s);
}

void CliTest::SetUp() {
  in_ = &SharedInputs();
  tmp_ = MakeTempDir("t");
}

void CliTest::TearDown() { RemoveTree(tmp_); }

}  // namespace evorec::clitest
