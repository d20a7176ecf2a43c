// The "file_write" fault (EVOREC_FAULT=file_write:2): the second write fails midway, leaving
// the old output untouched and no temporary file. One test, since the fault counts per process.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>

#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::Slurp;
using testing::TempDir;
using testing::Throws;

// Before main, hence before the first FaultHit reads the variable.
const bool kFaultSet = [] { return ::setenv("EVOREC_FAULT", "file_write:2", 1) == 0; }();

TEST(Fault, FileWriteFailsMidwayAndLeavesTheOldOutput) {
  ASSERT_TRUE(kFaultSet);
  TempDir dir;
  Cloud small{{{1, 2, 3}}, {}, {}};
  WriteCloud(dir / "out.pcd", small);  // write 1: fine
  const std::string old = Slurp(dir / "out.pcd");
  Cloud big;
  for (int i = 0; i < 10000; ++i) big.points.emplace_back(float(i), 0.f, 1.f);
  EXPECT_TRUE(Throws([&] { WriteCloud(dir / "out.pcd", big); }, ExitCode::kIoErr,
                     "injected fault file_write"));  // write 2: the fault
  EXPECT_EQ(Slurp(dir / "out.pcd"), old);
  size_t files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) (void)e, ++files;
  EXPECT_EQ(files, 1u) << "a temporary file was left behind";
  WriteCloud(dir / "out.pcd", big);  // write 3: fine again
  EXPECT_EQ(ReadCloud(dir / "out.pcd").size(), 10000u);
}

}  // namespace
}  // namespace evorec::io
