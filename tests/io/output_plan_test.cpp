// CheckOutputPlan and ModelDatabaseFiles (issue 19 cases 29, 30): the whole class of output
// problems refused up front, with nothing created or changed.
#include "io/output_plan.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "io/model_db.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::FilesIn;
using testing::Slurp;
using testing::TempDir;
using testing::Throws;
using testing::WriteBytes;

TEST(OutputPlan, AcceptsDistinctWritableOutputsAndCreatesNothing) {
  TempDir dir;
  WriteBytes(dir / "in.pcd", "x");
  CheckOutputPlan({{"--json", dir / "r.json"},
                   {"--save-aligned", dir / "a.ply", OutputKind::kCloud},
                   {"--save-labels", dir / "l.ply", OutputKind::kPly},
                   {"--bop", ""}},
                  {dir / "in.pcd"});
  CheckOutputPlan({{"--json", "-"}, {"--bop", dir / "r.csv"}}, {"-"});
  EXPECT_EQ(FilesIn(dir.path()), 1u);  // the probe files are gone
}

TEST(OutputPlan, TwoOutputsNamingOneFileAre64) {
  TempDir dir;
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", dir / "x"}, {"--bop", dir / "x"}}, {}); },
                     ExitCode::kUsage, "--json '" + dir / "x" + "' and --bop"));
  EXPECT_TRUE(Throws(
      [&] { CheckOutputPlan({{"--json", dir / "x"}, {"--bop", dir.path() + "/./sub/../x"}}, {}); },
      ExitCode::kUsage, "name the same file"));
  WriteBytes(dir / "x", "old");
  ASSERT_EQ(::symlink((dir / "x").c_str(), (dir / "alias").c_str()), 0);
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", dir / "x"}, {"--bop", dir / "alias"}}, {}); },
                     ExitCode::kUsage, "name the same file"));
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", "-"}, {"--bop", "-"}}, {}); },
                     ExitCode::kUsage, "--json (stdout) and --bop (stdout)"));
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", "-"}, {"--bop", "/dev/stdout"}}, {}); },
                     ExitCode::kUsage, "name the same file"));
}

TEST(OutputPlan, AnOutputThatIsAnInputIs73Untouched) {
  TempDir dir;
  WriteBytes(dir / "in.pcd", "input");
  std::filesystem::create_directory(dir / "sub");
  ASSERT_EQ(::symlink((dir / "in.pcd").c_str(), (dir / "link.pcd").c_str()), 0);
  ASSERT_EQ(::link((dir / "in.pcd").c_str(), (dir / "hard.pcd").c_str()), 0);
  for (const std::string& out :
       {dir / "in.pcd", dir / "link.pcd", dir / "hard.pcd", dir.path() + "/sub/../in.pcd"})
    EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--save-aligned", out, OutputKind::kCloud}}, {dir / "in.pcd"}); },
                       ExitCode::kCantCreate, "is an input of this run"))
        << out;
  EXPECT_EQ(Slurp(dir / "in.pcd"), "input");
}

TEST(OutputPlan, BadExtensionIs64) {
  TempDir dir;
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--save-aligned", dir / "a.pdf", OutputKind::kCloud}}, {}); },
                     ExitCode::kUsage, "--save-aligned"));
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--out", dir / "a.stl", OutputKind::kCloud}}, {}); },
                     ExitCode::kUsage, "STL"));
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--save-labels", dir / "l.pcd", OutputKind::kPly}}, {}); },
                     ExitCode::kUsage, "expected a .ply"));
}

TEST(OutputPlan, MissingFolderDirectoryDanglingLinkAndUnwritableAre73) {
  TempDir dir;
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", dir / "no/such/r.json"}}, {}); },
                     ExitCode::kCantCreate, "does not exist"));
  WriteBytes(dir / "file", "x");
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", dir / "file/r.json"}}, {}); },
                     ExitCode::kCantCreate, "does not exist"));
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", dir.path()}}, {}); }, ExitCode::kCantCreate,
                     "is a directory"));
  ASSERT_EQ(::symlink((dir / "gone").c_str(), (dir / "dangling").c_str()), 0);
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", dir / "dangling"}}, {}); },
                     ExitCode::kCantCreate, "symbolic link to a missing file"));
  // /proc takes no new file, even from root (access(2) would say yes).
  EXPECT_TRUE(Throws([&] { CheckOutputPlan({{"--json", "/proc/evorec_r.json"}}, {}); },
                     ExitCode::kCantCreate, "cannot create a file in folder /proc"));
}

TEST(OutputPlan, DevicesAndFifosPassWithoutBeingOpened) {
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  // Nobody reads the FIFO: opening it to probe would fail (or hang); the plan must not.
  CheckOutputPlan({{"--json", dir / "fifo"}, {"--bop", "/dev/stdout"}}, {});
}

TEST(ModelDatabaseFiles, ListsModelsJsonAndEveryModelFile) {
  TempDir dir;
  WriteBytes(dir / "models.json",
             R"({"models": [{"name": "a", "file": "a.ply"}, {"file": "sub/b.pcd"}]})");
  const auto files = ModelDatabaseFiles(dir.path());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], dir / "models.json");
  EXPECT_EQ(files[1], dir / "a.ply");
  EXPECT_EQ(files[2], dir / "sub/b.pcd");
  TempDir scan;
  WriteBytes(scan / "b.xyz", "0 0 0\n");
  WriteBytes(scan / "a.ply", "ply\n");
  WriteBytes(scan / "notes.md", "x");
  EXPECT_EQ(ModelDatabaseFiles(scan.path()),
            (std::vector<std::string>{scan / "a.ply", scan / "b.xyz"}));
  EXPECT_TRUE(ModelDatabaseFiles(scan / "missing").empty());
}

}  // namespace
}  // namespace evorec::io
