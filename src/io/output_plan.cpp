// One check of every output path before a run loads or searches anything, shared by recognize,
// detect, eval and evorec-scene, so a bad --json is reported in milliseconds, not after the search.
#include "io/output_plan.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/io_util.h"

namespace evorec::io {
namespace {
namespace fs = std::filesystem;

// "-" is stdout: compared as /dev/stdout, so `--json - --bop /dev/stdout` is caught too.
std::string Name(const std::string& path) { return path == "-" ? "/dev/stdout" : path; }

// Same file: the same inode when both exist, else the same absolute path once symlinks and
// "." / ".." are resolved.
bool Same(const std::string& a, const std::string& b) {
  if (SameFile(a, b)) return true;
  std::error_code ec1, ec2;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ec1);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), ec2);
  return !ec1 && !ec2 && ca == cb;
}

std::string Label(const PlannedOutput& o) {
  return o.option + (o.path == "-" ? " (stdout)" : " '" + o.path + "'");
}

void CheckKind(const PlannedOutput& o) {
  if (o.path == "-" || o.kind == OutputKind::kAny) return;
  if (o.kind == OutputKind::kPly) {
    if (detail::Extension(o.path) != "ply")
      Fail(ExitCode::kUsage, o.option + " '" + o.path +
                                 "': expected a .ply file name (the output is a coloured PLY)");
    return;
  }
  try {
    OutputCloudFormat(o.path);
  } catch (const Error& e) {
    Fail(e.code(), o.option + " " + e.what());
  }
}

// The folder must exist and take a new file: probed with a real file, since access(2) says
// yes to root even on a read-only mount or /proc.
void CheckWritable(const PlannedOutput& o) {
  struct stat st, link;
  const bool exists = ::stat(o.path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode))
    Fail(ExitCode::kCantCreate, Label(o) + " is a directory; expected a file name");
  if (!exists && ::lstat(o.path.c_str(), &link) == 0 && S_ISLNK(link.st_mode))
    Fail(ExitCode::kCantCreate, Label(o) + " is a symbolic link to a missing file; hint: remove "
                                           "the link or give its target's path");
  if (exists && !S_ISREG(st.st_mode)) return;  // a device or FIFO: written through later
  std::error_code ec;
  const fs::path target = exists ? fs::canonical(o.path, ec) : fs::absolute(o.path);
  const std::string folder = target.parent_path().string();
  struct stat fst;
  if (::stat(folder.c_str(), &fst) != 0 || !S_ISDIR(fst.st_mode))
    Fail(ExitCode::kCantCreate, Label(o) + ": folder " + folder +
                                    " does not exist; hint: create it first (mkdir -p)");
  std::string probe = folder + "/.evorec.XXXXXX";
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) {
    const int err = errno;
    Fail(ExitCode::kCantCreate, Label(o) + ": cannot create a file in folder " + folder + ": " +
                                    std::strerror(err) + "; hint: choose a writable folder");
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace

void CheckOutputPlan(const std::vector<PlannedOutput>& outputs,
                     const std::vector<std::string>& inputs) {
  std::vector<const PlannedOutput*> used;
  for (const PlannedOutput& o : outputs)
    if (!o.path.empty()) used.push_back(&o);
  for (size_t i = 0; i < used.size(); ++i)
    for (size_t j = i + 1; j < used.size(); ++j)
      if (Same(Name(used[i]->path), Name(used[j]->path)))
        Fail(ExitCode::kUsage, Label(*used[i]) + " and " + Label(*used[j]) +
                                   " name the same file; give each output its own name");
  for (const PlannedOutput* o : used) {
    if (o->path == "-") continue;
    for (const std::string& in : inputs)
      if (!in.empty() && in != "-" && Same(o->path, in))
        Fail(ExitCode::kCantCreate, Label(*o) + " is an input of this run (" + in +
                                        "); it would be overwritten; choose another path");
  }
  for (const PlannedOutput* o : used) CheckKind(*o);
  for (const PlannedOutput* o : used)
    if (o->path != "-") CheckWritable(*o);
}

}  // namespace evorec::io
