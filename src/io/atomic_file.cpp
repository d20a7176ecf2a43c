// Whole-file reads (with stdin for "-") and atomic writes: a temporary file beside the target,
// then rename(2), so a failure midway never leaves a partial or clobbered output.
#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/error.h"
#include "core/fault.h"
#include "core/interrupt.h"

namespace evorec::io {
namespace {

std::string ErrnoText(int err) { return std::strerror(err); }

std::string DirName(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Reads everything from fd, at most `limit` bytes (one more tells that there was more);
// `expected` is a size hint (0 when unknown, e.g. a pipe).
bool ReadAll(int fd, size_t expected, size_t limit, std::string* out) {
  out->clear();
  if (expected) out->reserve(std::min(expected, limit));
  char buffer[1 << 16];
  while (out->size() <= limit) {
    if (Interrupted()) {  // SIGINT/SIGTERM: stop a long read promptly
      errno = EINTR;
      return false;
    }
    const ssize_t n = ::read(fd, buffer, std::min(sizeof buffer, limit + 1 - out->size()));
    if (n == 0) return true;
    if (n < 0) {
      if (errno == EINTR && !Interrupted()) continue;
      return false;
    }
    out->append(buffer, size_t(n));
  }
  return true;
}

std::string Mib(size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

[[noreturn]] void TooLarge(const std::string& name, size_t limit, bool stream) {
  Fail(ExitCode::kDataErr,
       name + ": more than " + Mib(limit) + " " +
           (stream ? "from a non-regular input (a pipe or device, which may never end); such "
                     "inputs are read up to " + Mib(limit) +
                         " (EVOREC_MAX_STREAM_MB); hint: save it to a regular file first"
                   : "; larger than any file of this kind should be"));
}

bool WriteAll(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= size_t(n);
  }
  return true;
}

// The file a write really replaces: a symlink's target, so the link itself survives.
std::string ResolveTarget(const std::string& path) {
  char resolved[PATH_MAX];
  struct stat st;
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode) &&
      ::realpath(path.c_str(), resolved) != nullptr)
    return resolved;
  return path;
}

// Devices, FIFOs, sockets and /dev/stdout (a link to a pipe or a terminal) are written through,
// never renamed over: a rename would replace the node itself (e.g. the machine's /dev/null).
// O_NONBLOCK so a FIFO nobody reads is refused instead of hanging the run.
void WriteThrough(const std::string& path, const std::string& content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int err = errno;
    Fail(ExitCode::kCantCreate,
         path + ": cannot open for writing: " + ErrnoText(err) +
             (err == ENXIO ? "; hint: a FIFO needs a reader before the run starts" : ""));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  const bool fault = FaultHit("file_write");
  const bool ok = !fault && WriteAll(fd, content.data(), content.size());
  const int err = errno;
  if (::close(fd) != 0 && ok) Fail(ExitCode::kIoErr, path + ": write failed: " + ErrnoText(errno));
  if (!ok)
    Fail(ExitCode::kIoErr, path + ": write failed: " +
                               (fault ? std::string("injected fault file_write") : ErrnoText(err)));
}

}  // namespace

size_t StreamLimit() {
  static const size_t limit = [] {
    const char* v = std::getenv("EVOREC_MAX_STREAM_MB");
    char* end = nullptr;
    const unsigned long long mb = v ? std::strtoull(v, &end, 10) : 0;
    return v && end != v && *end == '\0' && mb > 0 && mb < (1ull << 40) ? size_t(mb) << 20
                                                                         : size_t(2048) << 20;
  }();
  return limit;
}

std::string ReadFile(const std::string& path, size_t max_bytes) {
  std::string out;
  const size_t stream_limit = max_bytes ? std::min(max_bytes, StreamLimit()) : StreamLimit();
  if (path == "-") {
    if (!ReadAll(STDIN_FILENO, 0, stream_limit, &out)) {
      if (Interrupted()) Fail(ExitCode::kInterrupted, "stdin: interrupted while reading");
      Fail(ExitCode::kNoInput, "stdin: cannot read: " + ErrnoText(errno));
    }
    if (out.size() > stream_limit) TooLarge("stdin", stream_limit, true);
    return out;
  }
  if (path.empty()) Fail(ExitCode::kNoInput, "empty file name; hint: give a path or - for stdin");
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    Fail(ExitCode::kNoInput,
         path + ": cannot open: " + ErrnoText(err) +
             (err == ENOENT ? "; hint: check the path and the working folder" : ""));
  }
  if (S_ISDIR(st.st_mode)) Fail(ExitCode::kNoInput, path + ": is a directory, expected a file");
  const bool regular = S_ISREG(st.st_mode);
  // A regular file's size is known (its readers check it against what it claims); anything
  // else is read only up to the stream limit. /proc files are regular with size 0: bounded too.
  const size_t limit = regular && st.st_size > 0 ? (max_bytes ? max_bytes : SIZE_MAX - 1) : stream_limit;
  if (regular && size_t(st.st_size) > limit) TooLarge(path, limit, false);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    Fail(ExitCode::kNoInput, path + ": cannot open: " + ErrnoText(err) +
                                 (err == EACCES ? "; hint: check the file's permissions" : ""));
  }
  const bool ok = ReadAll(fd, regular ? size_t(st.st_size) : 0, limit, &out);
  const int err = errno;
  ::close(fd);
  if (!ok && Interrupted()) Fail(ExitCode::kInterrupted, path + ": interrupted while reading");
  if (!ok) Fail(ExitCode::kNoInput, path + ": cannot read: " + ErrnoText(err));
  if (out.size() > limit) TooLarge(path, limit, !regular || st.st_size == 0);
  return out;
}

bool SameFile(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-") return false;
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void WriteFileAtomic(const std::string& path, const std::string& content, bool overwrite,
                     const std::vector<std::string>& inputs) {
  if (path == "-") {
    const bool fault = FaultHit("file_write");
    if (fault || !WriteAll(STDOUT_FILENO, content.data(), content.size()))
      Fail(ExitCode::kIoErr, std::string("stdout: write failed: ") +
                                 (fault ? "injected fault file_write" : ErrnoText(errno)));
    return;
  }
  if (path.empty()) Fail(ExitCode::kCantCreate, "empty output file name");
  for (const std::string& input : inputs)
    if (input == path || SameFile(input, path))
      Fail(ExitCode::kCantCreate, path + ": output is the same file as input " + input +
                                      "; hint: choose another output name");
  struct stat st;
  bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && !S_ISDIR(st.st_mode) && !S_ISREG(st.st_mode)) return WriteThrough(path, content);
  struct stat link;
  if (!exists && ::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode))
    Fail(ExitCode::kCantCreate, path +
                                    ": is a symbolic link to a missing file; hint: remove the "
                                    "link or give its target's path");
  const std::string target = ResolveTarget(path);
  exists = ::stat(target.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode))
    Fail(ExitCode::kCantCreate, path + ": is a directory, expected a file name");
  if (exists && !overwrite)
    Fail(ExitCode::kCantCreate, path + ": exists; hint: pass --force or choose another name");

  const std::string folder = DirName(target);
  // A short temporary name, so an output name near NAME_MAX (255 bytes) still fits.
  std::string temp = folder + "/.evorec.XXXXXX";
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) {
    const int err = errno;
    Fail(ExitCode::kCantCreate, path + ": cannot create a file in folder " + folder + ": " +
                                    ErrnoText(err) +
                                    "; hint: check that it exists and is writable");
  }
  // Should the interrupt watchdog force an exit midway, it removes this file first.
  struct Registered {
    int slot;
    ~Registered() { UnregisterTempFile(slot); }
  } registered{RegisterTempFile(temp.c_str())};
  // mkstemp makes 0600; outputs should get the usual 0666 & ~umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, exists ? (st.st_mode & 07777) : (0666 & ~mask));

  auto fail_write = [&](const std::string& why) {
    ::close(fd);
    ::unlink(temp.c_str());
    Fail(ExitCode::kIoErr, path + ": write failed: " + why +
                               "; nothing was written (the old file, if any, is untouched)");
  };
  // Half the content first, so the injected fault really strikes midway.
  const size_t half = content.size() / 2;
  if (!WriteAll(fd, content.data(), half)) fail_write(ErrnoText(errno));
  if (FaultHit("file_write")) fail_write("injected fault file_write");
  if (!WriteAll(fd, content.data() + half, content.size() - half)) fail_write(ErrnoText(errno));
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    Fail(ExitCode::kIoErr, path + ": write failed: " + ErrnoText(err));
  }
  if (Interrupted()) {  // SIGINT/SIGTERM during the write: leave nothing behind
    ::unlink(temp.c_str());
    Fail(ExitCode::kInterrupted, path + ": interrupted while writing; nothing was written");
  }
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    Fail(ExitCode::kCantCreate, path + ": cannot replace: " + ErrnoText(err));
  }
}

}  // namespace evorec::io
