// WriteFileAtomic/ReadFile/SameFile: refusals (73), replacement through symlinks, modes, stdout.
#include "io/atomic_file.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "core/interrupt.h"
#include "io/cloud_io.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::FilesIn;
using testing::Slurp;
using testing::TempDir;
using testing::Throws;
using testing::WriteBytes;

TEST(AtomicFile, WritesReplacesAndReads) {
  TempDir dir;
  WriteFileAtomic(dir / "a.txt", "first");
  EXPECT_EQ(ReadFile(dir / "a.txt"), "first");
  WriteFileAtomic(dir / "a.txt", "second, longer");
  EXPECT_EQ(ReadFile(dir / "a.txt"), "second, longer");
  WriteFileAtomic(dir / "empty.txt", "");
  EXPECT_EQ(ReadFile(dir / "empty.txt"), "");
  EXPECT_EQ(FilesIn(dir.path()), 2u);  // no temporary files left behind
  struct stat st;
  ASSERT_EQ(::stat((dir / "a.txt").c_str(), &st), 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
  ::chmod((dir / "a.txt").c_str(), 0640);
  WriteFileAtomic(dir / "a.txt", "third");
  ASSERT_EQ(::stat((dir / "a.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);  // an existing file keeps its mode
}

TEST(AtomicFile, Case25RefusesWithCantCreate) {
  TempDir dir;
  WriteFileAtomic(dir / "in.pcd", "input");
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(dir / "in.pcd", "x", true, {dir / "in.pcd"}); },
                     ExitCode::kCantCreate, "same file as input"));
  ASSERT_EQ(::symlink((dir / "in.pcd").c_str(), (dir / "alias.pcd").c_str()), 0);
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(dir / "alias.pcd", "x", true, {dir / "in.pcd"}); },
                     ExitCode::kCantCreate, "same file as input"));
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(dir / "./in.pcd", "x", true, {dir / "in.pcd"}); },
                     ExitCode::kCantCreate, "same file as input"));
  EXPECT_EQ(ReadFile(dir / "in.pcd"), "input");
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(dir / "in.pcd", "x", false); }, ExitCode::kCantCreate,
                     "exists"));
  EXPECT_TRUE(
      Throws([&] { WriteFileAtomic(dir.path(), "x"); }, ExitCode::kCantCreate, "is a directory"));
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(dir / "no/such/folder/out.pcd", "x"); },
                     ExitCode::kCantCreate, "cannot create a file in folder"));
  // /proc refuses new files even for root.
  EXPECT_TRUE(Throws([&] { WriteFileAtomic("/proc/evorec_out.pcd", "x"); }, ExitCode::kCantCreate,
                     "cannot create a file in folder /proc"));
  EXPECT_TRUE(Throws(
      [&] {
        WriteCloud(dir / "out.unknown", Cloud{{{1, 2, 3}}, {}, {}});
      },
      ExitCode::kUsage, "unknown output extension"));
  EXPECT_TRUE(SameFile(dir / "in.pcd", dir / "alias.pcd"));
  EXPECT_FALSE(SameFile(dir / "in.pcd", dir / "missing.pcd"));
  EXPECT_FALSE(SameFile("-", "-"));
}

TEST(AtomicFile, UnwritableFolder) {
  TempDir dir;
  std::filesystem::create_directory(dir / "ro");
  WriteFileAtomic(dir / "ro/old.pcd", "old");
  ::chmod((dir / "ro").c_str(), 0555);
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: folder permissions are not enforced";
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(dir / "ro/old.pcd", "new"); }, ExitCode::kCantCreate,
                     "Permission denied"));
  EXPECT_EQ(ReadFile(dir / "ro/old.pcd"), "old");
}

TEST(AtomicFile, F7InterruptStopsAReadWith130) {
  TempDir dir;
  Cloud c;
  for (int i = 0; i < 70000; ++i) c.points.emplace_back(float(i), 0.f, 0.f);
  WriteCloud(dir / "big.xyz", c);
  RequestInterrupt();
  EXPECT_TRUE(Throws([&] { ReadCloud(dir / "big.xyz"); }, ExitCode::kInterrupted,
                     "interrupted while reading"));
  ClearInterrupt();
  EXPECT_EQ(ReadCloud(dir / "big.xyz").size(), 70000u);
}

// Case 28: a rename over a non-regular file would replace the node itself (as root, /dev/null).
TEST(AtomicFile, Case28WritesThroughFifosPipesAndDevices) {
  TempDir dir;
  const std::string fifo = dir / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(fifo, "x"); }, ExitCode::kCantCreate, "needs a reader"));
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  WriteFileAtomic(fifo, "through the fifo");
  char buffer[64] = {};
  EXPECT_EQ(::read(reader, buffer, sizeof buffer), 16);
  EXPECT_STREQ(buffer, "through the fifo");
  ::close(reader);
  struct stat st;
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));

  // /dev/stdout with stdout a pipe: the same as /proc/self/fd/N of a pipe.
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  WriteFileAtomic("/proc/self/fd/" + std::to_string(fds[1]), "down the pipe");
  ::close(fds[1]);
  char piped[64] = {};
  EXPECT_EQ(::read(fds[0], piped, sizeof piped), 13);
  EXPECT_STREQ(piped, "down the pipe");
  ::close(fds[0]);

  // Through a link to /dev/null: the link and the device both survive.
  ASSERT_EQ(::symlink("/dev/null", (dir / "null.json").c_str()), 0);
  WriteFileAtomic(dir / "null.json", "discarded");
  ASSERT_EQ(::lstat((dir / "null.json").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_TRUE(
      Throws([&] { WriteFileAtomic("/dev/full", "x"); }, ExitCode::kIoErr, "No space left"));
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(AtomicFile, Case28RefusesADanglingSymlink) {
  TempDir dir;
  ASSERT_EQ(::symlink((dir / "missing.json").c_str(), (dir / "link.json").c_str()), 0);
  EXPECT_TRUE(Throws([&] { WriteFileAtomic(dir / "link.json", "x"); }, ExitCode::kCantCreate,
                     "symbolic link to a missing file"));
  struct stat st;
  ASSERT_EQ(::lstat((dir / "link.json").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_FALSE(std::filesystem::exists(dir / "missing.json"));
}

TEST(AtomicFile, Case39NamesUpTo255BytesWork) {
  TempDir dir;
  for (size_t length : {244u, 250u, 255u}) {
    const std::string name = std::string(length - 5, 'n') + ".json";
    WriteFileAtomic(dir / name, "long");
    EXPECT_EQ(ReadFile(dir / name), "long");
  }
  EXPECT_EQ(FilesIn(dir.path()), 3u);
}

TEST(AtomicFile, DashWritesStdout) {
  ::testing::internal::CaptureStdout();
  WriteFileAtomic("-", "to stdout\n");
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "to stdout\n");
}

}  // namespace
}  // namespace evorec::io
