#include "core/log.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <string>

namespace evorec::log {
namespace {
std::atomic<Level> g_level{Level::kInfo};
// Continuation lines of a multi-line message (an OpenCL build log, whose own lines start with
// "error:") are indented, so scripts that look for lines starting "error:" see only real errors.
void Emit(const char* prefix, const std::string& message) {
  std::string text = prefix;
  for (char c : message) {
    text += c;
    if (c == '\n') text += "  ";
  }
  while (!text.empty() && (text.back() == ' ' || text.back() == '\n')) text.pop_back();
  std::fprintf(stderr, "%s\n", text.c_str());
}
}  // namespace

void SetLevel(Level level) { g_level = level; }
Level GetLevel() { return g_level; }
void Error(const std::string& m) { Emit("error: ", m); }
void Warn(const std::string& m) {
  if (g_level >= Level::kWarn) Emit("warning: ", m);
}
void Info(const std::string& m) {
  if (g_level >= Level::kInfo) Emit("", m);
}
void Debug(const std::string& m) {
  if (g_level >= Level::kDebug) Emit("debug: ", m);
}
bool ProgressEnabled() { return g_level >= Level::kInfo && isatty(STDERR_FILENO); }

}  // namespace evorec::log
