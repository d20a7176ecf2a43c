#include "core/log.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace evorec::log {
namespace {
std::atomic<Level> g_level{Level::kInfo};
void Emit(const char* prefix, const std::string& message) {
  std::fprintf(stderr, "%s%s\n", prefix, message.c_str());
}
}  // namespace

void SetLevel(Level level) { g_level = level; }
Level GetLevel() { return g_level; }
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
