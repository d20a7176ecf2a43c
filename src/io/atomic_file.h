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
/// Whole file (or stdin for "-"); Error kNoInput when missing, a directory or unreadable.
std::string ReadFile(const std::string& path);
/// True when a and b name the same existing file (after symlinks).
bool SameFile(const std::string& a, const std::string& b);

}  // namespace evorec::io
