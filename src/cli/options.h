// Option parsing shared by the subcommands: backend names and checked numeric values.
#pragma once
#include <cmath>
#include <string>

#include "core/error.h"
#include "fitness/backend.h"

namespace evorec::cli {

fitness::BackendKind ParseBackend(const std::string& name);
fitness::Strategy ParseStrategy(const std::string& name);

/// Throws Error(kUsage) naming the option unless lo <= value <= hi and value is finite.
template <typename T>
void RequireRange(const std::string& option, T value, T lo, T hi) {
  if (!std::isfinite(double(value)) || value < lo || value > hi)
    Fail(ExitCode::kUsage, option + " " + std::to_string(value) + " is out of range: expected " +
                               std::to_string(lo) + " to " + std::to_string(hi));
}

}  // namespace evorec::cli
