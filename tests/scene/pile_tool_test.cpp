// `evorec-scene pile`: the same files for the same seed, the organized PCD, bad options.
#include "tool_test_util.h"

namespace evorec::scene::testing {
namespace {

class PileTool : public ToolDirTest {
 protected:
  PileTool() : ToolDirTest("pile_tool") {}
  std::string Out(const std::string& stem, const std::string& sub = "") {
    fs::create_directories(dir_ / sub);
    return " --out " + (dir_ / sub / (stem + ".pcd")).string() + " --truth " +
           (dir_ / sub / (stem + ".json")).string();
  }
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
}  // namespace evorec::scene::testing
