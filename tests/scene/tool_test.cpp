// The evorec-scene binary: files byte-identical for the same seed, refusal to overwrite.
#include "tool_test_util.h"

namespace evorec::scene::testing {
namespace {

class ToolCli : public ToolDirTest {
 protected:
  ToolCli() : ToolDirTest("scene_tool") {}
};

TEST_F(ToolCli, ModelsRefuseToOverwriteWithoutForce) {
  EXPECT_EQ(RunTool("models --out " + (dir_ / "models").string()), 73);
  EXPECT_EQ(RunTool("models --force --out " + (dir_ / "models").string()), 0);
  EXPECT_TRUE(fs::exists(dir_ / "models" / "models.json"));
  EXPECT_TRUE(fs::exists(dir_ / "models" / "mug.ply"));
}

TEST_F(ToolCli, TargetAndClutterFilesAreByteIdenticalForTheSameSeed) {
  const std::string& m = models_;
  for (const char* tag : {"a", "b"}) {
    const fs::path d = dir_ / tag;
    fs::create_directories(d);
    ASSERT_EQ(RunTool("target" + m + " --model mug --seed 3 --noise 0.002 --occlusion 0.2 --sensor --out " +
                  (d / "t.pcd").string() + " --truth " + (d / "t.json").string()), 0);
    ASSERT_EQ(RunTool("target" + m + " --model horse --seed 5 --occlusion 0.6 --occlusion-model ray --out " +
                  (d / "r.pcd").string() + " --truth " + (d / "r.json").string()), 0);
    ASSERT_EQ(RunTool("clutter" + m + " --objects 4 --points 1000 --plane --seed 3 --out " +
                  (d / "c.pcd").string() + " --truth " + (d / "c.json").string()), 0);
  }
  for (const char* f : {"t.pcd", "t.json", "r.pcd", "r.json", "c.pcd", "c.json"}) {
    const std::string a = Slurp(dir_ / "a" / f), b = Slurp(dir_ / "b" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, b) << f;
  }
}

TEST_F(ToolCli, BadOptionsAreUsageErrors) {
  const std::string& m = models_;
  const std::string out = " --out " + (dir_ / "x.pcd").string() + " --truth " + (dir_ / "x.json").string();
  EXPECT_EQ(RunTool("target" + m + " --model nope" + out), 64);
  EXPECT_EQ(RunTool("target" + m + " --model mug --occlusion 1.5" + out), 64);
  EXPECT_EQ(RunTool("target" + m + " --model mug --occlusion-model cone" + out), 64);
  EXPECT_EQ(RunTool("target" + m + " --model mug --pose \"1 2 3\"" + out), 64);
  EXPECT_EQ(RunTool("target --models " + (dir_ / "missing").string() + " --model mug" + out), 66);
  EXPECT_EQ(RunTool("target" + m + " --model mug --noise -1" + out), 64);
  EXPECT_EQ(RunTool("target" + m + " --model mug --fov \"200 40\" --sensor" + out), 64);
  EXPECT_EQ(RunTool("clutter" + m + " --objects 0" + out), 64);
  EXPECT_EQ(RunTool("clutter" + m + " --objects 3 --dropout 1" + out), 64);
  EXPECT_FALSE(fs::exists(dir_ / "x.pcd"));
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
  // Existing outputs are kept unless --force.
  ASSERT_EQ(RunTool("target" + m + " --model mug" + out), 0);
  EXPECT_EQ(RunTool("target" + m + " --model mug --seed 2" + out), 73);
  EXPECT_EQ(RunTool("target" + m + " --model mug --seed 2 --force" + out), 0);
  const std::string mug = (dir_ / "models" / "mug.ply").string();
  const std::string before = Slurp(mug);
  EXPECT_EQ(RunTool("target" + m + " --model mug --force --out " + mug + " --truth " + (dir_ / "x.json").string()), 73);
  EXPECT_EQ(Slurp(mug), before);
}

}  // namespace
}  // namespace evorec::scene::testing
