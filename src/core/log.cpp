#include "core/log.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <string>

namespace evorec::log {
namespace {
std::atomic<Level> g_level{Level::kInfo};
void Escape(char c, std::string* out) {
  static const char* hex = "0123456789abcdef";
  const unsigned char u = static_cast<unsigned char>(c);
  if (c == '\0') *out += "\\0";
  else if (c == '\n') *out += "\\n";
  else if (c == '\r') *out += "\\r";
  else if (c == '\t') *out += "\\t";
  else if (u < 0x20 || u == 0x7f) *out += std::string("\\x") + hex[u >> 4] + hex[u & 15];
  else *out += c;
}

// Continuation lines of a multi-line message (an OpenCL build log, whose own lines start with
// "error:") are indented, so scripts that look for lines starting "error:" see only real errors.
// Other control characters (a NUL or a carriage return in a file or model name) are escaped.
void Emit(const char* prefix, const std::string& message) {
  std::string text = prefix;
  for (char c : message) {
    if (c == '\n') {
      text += "\n  ";
    } else if (c == '\t') {  // build logs are indented with tabs
      text += c;
    } else {
      Escape(c, &text);
    }
  }
  while (!text.empty() && (text.back() == ' ' || text.back() == '\n')) text.pop_back();
  text += '\n';
  std::fwrite(text.data(), 1, text.size(), stderr);
}
}  // namespace

std::string Printable(const std::string& name) {
  std::string out;
  for (char c : name) Escape(c, &out);
  return out;
}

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
