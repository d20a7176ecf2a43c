// Errors that carry the process exit code of interface.md, so every layer can fail precisely and
// the CLI turns them into one "error:" line and the right status.
#pragma once
#include <stdexcept>
#include <string>

namespace evorec {

/// Exit codes from ../shared/spec/interface.md (sysexits-style).
enum class ExitCode : int {
  kOk = 0,
  kNoneFound = 1,      ///< --fail-if-none and nothing detected
  kUsage = 64,         ///< bad usage or option value
  kDataErr = 65,       ///< bad input data
  kNoInput = 66,       ///< input missing or unreadable
  kUnavailable = 69,   ///< requested backend unavailable
  kSoftware = 70,      ///< internal or kernel error
  kCantCreate = 73,    ///< output cannot be created
  kIoErr = 74,         ///< I/O error while writing
  kTempFail = 75,      ///< resources exhausted after fallbacks
  kInterrupted = 130,  ///< SIGINT/SIGTERM
};

/// An error with its exit code; `what()` is the whole message (without the "error: " prefix).
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

[[noreturn]] inline void Fail(ExitCode code, const std::string& message) {
  throw Error(code, message);
}

}  // namespace evorec
