// Writing outputs safely: a temporary file beside the target, then rename, so a failed or
// interrupted write leaves nothing partial and the old output untouched.
#pragma once
#include <string>
#include <vector>

namespace evorec::io {

/// Writes `content` to `path` ("-" writes stdout). Errors: kCantCreate when the folder is not
/// writable, the path is a directory or equals one of `inputs`, or it exists and !overwrite;
/// kIoErr when writing fails midway (disk full). Honours the "file_write" fault site.
void WriteFileAtomic(const std::string& path, const std::string& content, bool overwrite = true,
                     const std::vector<std::string>& inputs = {});
/// The most bytes read from a non-regular input (stdin, a pipe, a device such as /dev/zero, which
/// never ends): EVOREC_MAX_STREAM_MB mebibytes, default 2048.
size_t StreamLimit();
/// Whole file (or stdin for "-"); Error kNoInput when missing, a directory or unreadable;
/// kDataErr when a non-regular input gives more than StreamLimit() bytes, or the input is larger
/// than `max_bytes` (0: no limit beyond StreamLimit(); a regular file is refused before reading).
std::string ReadFile(const std::string& path, size_t max_bytes = 0);
/// True when a and b name the same existing file (after symlinks).
bool SameFile(const std::string& a, const std::string& b);

}  // namespace evorec::io
