// Shared by the evorec-scene binary tests (tool_test.cpp, pile_tool_test.cpp): running the tool,
// reading its files back, and a scratch folder holding the built-in models.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace evorec::scene::testing {

namespace fs = std::filesystem;

inline std::string ToolPath() {
  return std::string(EVOREC_BINARY_DIR) + "/tools/scene/evorec-scene";
}

/// Runs `evorec-scene -q ARGS` (stderr dropped); its exit status, -1 when it did not exit.
inline int RunTool(const std::string& args) {
  const int rc = std::system((ToolPath() + " -q " + args + " 2>/dev/null").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh folder per process (/tmp/evorec_<tag>_<pid>) with the built-in models in dir_/models;
/// removed at the end of the test.
class ToolDirTest : public ::testing::Test {
 protected:
  explicit ToolDirTest(std::string tag) : tag_(std::move(tag)) {}
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("evorec_" + tag_ + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_EQ(RunTool("models --out " + (dir_ / "models").string()), 0);
    models_ = " --models " + (dir_ / "models").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string tag_;
  fs::path dir_;
  std::string models_;  ///< " --models DIR"
};

}  // namespace evorec::scene::testing
