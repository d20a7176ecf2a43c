#include "cli/result_json.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "core/error.h"

#include "core/version.h"
#include "io/atomic_file.h"

namespace evorec::cli {

nlohmann::ordered_json PoseJson(const Pose& pose) {
  nlohmann::ordered_json R = nlohmann::ordered_json::array(), t = nlohmann::ordered_json::array(),
                 T = nlohmann::ordered_json::array();
  const Eigen::Matrix4d M = pose.Matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.push_back(pose.R(r, c));
    t.push_back(pose.t[r]);
  }
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T.push_back(M(r, c));
  return {{"R", R}, {"t", t}, {"T", T}};
}

namespace {

std::string StatusName(optim::Status s) {
  switch (s) {
    case optim::Status::kTimeout:
      return "timeout";
    case optim::Status::kInterrupted:
      return "interrupted";
    default:
      return "ok";
  }
}

}  // namespace

nlohmann::ordered_json ResultSkeleton(const std::string& command, optim::Status status,
                              uint64_t seed) {
  return {{"evorec_version", kVersion}, {"command", command}, {"status", StatusName(status)},
          {"seed", seed},               {"detections", nlohmann::ordered_json::array()},
          {"candidates", nlohmann::ordered_json::array()}, {"warnings", nlohmann::ordered_json::array()}};
}

std::string ModelsField(const std::string& folder) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(folder, ec);
  return ec ? folder : p.lexically_normal().string();
}

void EmitResult(const nlohmann::ordered_json& result, const std::string& path,
                const std::vector<std::string>& inputs) {
  const std::string text = result.dump(2) + "\n";
  if (path.empty() || path == "-") {
    std::cout << text << std::flush;
    if (!std::cout) Fail(ExitCode::kIoErr, std::string("stdout: write failed: ") + std::strerror(errno));
    return;
  }
  io::WriteFileAtomic(path, text, true, inputs);
}

}  // namespace evorec::cli
