// `evorec info` (src/cli/cmd_info.cpp) through its CLI11 subcommand: text and --json output.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "io/cloud_io.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::TempDir;
using testing::Throws;

std::string RunInfo(std::vector<std::string> args) {
  CLI::App app{"test", "evorec"};
  cli::Command info = cli::AddInfoCommand(app);
  args.insert(args.begin(), "info");
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  app.parse(args);
  ::testing::internal::CaptureStdout();
  try {
    EXPECT_EQ(info.run(), 0);
  } catch (...) {
    ::testing::internal::GetCapturedStdout();
    throw;
  }
  return ::testing::internal::GetCapturedStdout();
}

TEST(InfoCommand, TextAndJson) {
  TempDir dir;
  Cloud c{{{0, 0, 0}, {1, 2, 3}, {std::nanf(""), 0, 0}}, {}, {}};
  WriteCloud(dir / "s.pcd", c, Format::kPcdBinaryCompressed);
  const std::string text = RunInfo({dir / "s.pcd"});
  EXPECT_NE(text.find("format:    pcd binary_compressed"), std::string::npos) << text;
  EXPECT_NE(text.find("points:    3 (finite 2, NaN 1, Inf 0)"), std::string::npos) << text;
  EXPECT_NE(text.find("dense:     false"), std::string::npos) << text;
  const auto j = nlohmann::json::parse(RunInfo({"--json", dir / "s.pcd"}));
  EXPECT_EQ(j["points"], 3);
  EXPECT_EQ(j["nan_points"], 1);
  EXPECT_EQ(j["fields"], nlohmann::json({"x", "y", "z"}));
  EXPECT_EQ(j["bounds"]["max"], nlohmann::json({1.0, 2.0, 3.0}));
  EXPECT_EQ(j["organized"], false);
  WriteMesh(dir / "m.stl", Mesh{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}});
  EXPECT_EQ(nlohmann::json::parse(RunInfo({"--json", dir / "m.stl"}))["faces"], 1);
  EXPECT_TRUE(Throws([&] { RunInfo({dir / "missing.pcd"}); }, ExitCode::kNoInput, "missing.pcd"));
}

}  // namespace
}  // namespace evorec::io
