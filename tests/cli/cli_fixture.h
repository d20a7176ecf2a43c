// Shared inputs of the CLI tests: a small model database (three built-in models at 600 points)
// and a target scan made by evorec-scene, built once per build tree under a file lock (ctest
// runs every test in its own process, possibly in parallel), plus a fresh temp folder per test.
#pragma once
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_test_util.h"

namespace evorec::clitest {

/// Paths of the shared inputs.
struct Inputs {
  std::string db;         ///< model folder (mug, horse, box_cube)
  std::string target;     ///< binary PCD of mug, seed 5
  std::string truth;      ///< its ground truth
  std::string result;     ///< `recognize` result JSON of target (fast CPU settings)
};
const Inputs& SharedInputs();

std::string EvorecBin();
std::string SceneBin();

/// `base` (binary, subcommand, then "--option value" pairs) with `extra` appended; an option
/// of `extra` already in `base` replaces its value instead (CLI11 refuses repeats).
std::vector<std::string> WithOptions(std::vector<std::string> base, const std::vector<std::string>& extra);
/// `evorec recognize` on the CPU backend with small, fast settings, then `extra`.
std::vector<std::string> RecognizeArgs(const std::string& target, const std::vector<std::string>& extra = {},
                                       const std::string& db = "");
/// The first detection's model, R (9) and t (3) of a result JSON text (throws when absent).
struct Pose12 {
  std::string model;
  std::vector<double> R, t;
};
Pose12 FirstDetection(const std::string& json_text);
/// A copy of the shared model database in folder `to`, every model moved by `offset` (the
/// far-from-zero cases); returns `to`.
std::string ShiftedDatabase(const std::string& to, const Eigen::Vector3d& offset);
/// Rotation angle (deg) between two row-major rotations; translation distance.
double RotationDeg(const std::vector<double>& a, const std::vector<double>& b);
double Distance(const std::vector<double>& a, const std::vector<double>& b);

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  std::string tmp_;
  const Inputs* in_ = nullptr;
};

}  // namespace evorec::clitest
