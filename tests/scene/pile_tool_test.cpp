// `evorec-scene pile`: the same files for the same seed, the organized PCD, bad options.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

int RunTool(const std::string& args) {
  const std::string tool = std::string(EVOREC_BINARY_DIR) + "/tools/scene/evorec-scene";
  const int rc = std::system((tool + " -q " + args + " 2>/dev/null").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class PileTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("evorec_pile_tool_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_EQ(RunTool("models --out " + (dir_ / "models").string()), 0);
    models_ = " --models " + (dir_ / "models").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Out(const std::string& stem, const std::string& sub = "") {
    fs::create_directories(dir_ / sub);
    return " --out " + (dir_ / sub / (stem + ".pcd")).string() + " --truth " +
           (dir_ / sub / (stem + ".json")).string();
  }
  fs::path dir_;
  std::string models_;
};

TEST_F(PileTool, TwoRunsWriteTheSameBytes) {
  for (const std::string sensor : {"laser", "depth-camera"}) {
    for (const std::string tag : {"a", "b"})
      ASSERT_EQ(RunTool("pile" + models_ + " --objects 4 --distractors 1 --seed 9 --sensor " +
                        sensor + Out(sensor, tag)),
                0);
    for (const std::string ext : {".pcd", ".json"}) {
      const std::string a = Slurp(dir_ / "a" / (sensor + ext)),
                        b = Slurp(dir_ / "b" / (sensor + ext));
      EXPECT_FALSE(a.empty());
      EXPECT_TRUE(a == b) << sensor << ext << " differs between two runs";
    }
  }
  const std::string pcd = Slurp(dir_ / "a" / "depth-camera.pcd");
  EXPECT_NE(pcd.find("WIDTH 640\nHEIGHT 480\n"), std::string::npos);
}

TEST_F(PileTool, BadOptionsExit64) {
  EXPECT_EQ(RunTool("pile" + models_ + " --objects 0" + Out("x")), 64);
  EXPECT_EQ(RunTool("pile" + models_ + " --objects 31" + Out("x")), 64);
  EXPECT_EQ(RunTool("pile" + models_ + " --distractors 31" + Out("x")), 64);
  EXPECT_EQ(RunTool("pile" + models_ + " --sensor sonar" + Out("x")), 64);
  EXPECT_EQ(RunTool("pile" + models_ + " --objects two" + Out("x")), 64);
  EXPECT_EQ(RunTool("pile" + models_ + " --out " + (dir_ / "x.pcd").string()), 64);  // no --truth
  EXPECT_FALSE(fs::exists(dir_ / "x.pcd"));
}

}  // namespace
