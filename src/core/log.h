// Minimal leveled logging to stderr (data goes to stdout; logs, progress and errors to stderr).
#pragma once
#include <string>

namespace evorec::log {

enum class Level { kQuiet = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

void SetLevel(Level level);
Level GetLevel();
/// "error: ..." whatever the level; continuation lines are indented so there is one error line.
void Error(const std::string& message);
void Warn(const std::string& message);   ///< "warning: ..." unless quiet
void Info(const std::string& message);   ///< plain line at normal verbosity
void Debug(const std::string& message);  ///< only with -v
/// `name` with control characters escaped (\n, \0, \r, \t, \xNN), for a model or file name
/// inside a log line: a newline or NUL in a name must not split or cut the line (case 40).
std::string Printable(const std::string& name);
/// True when stderr is a terminal and the level allows progress lines.
bool ProgressEnabled();

}  // namespace evorec::log
