// Option parsing shared by the subcommands: backend names and checked numeric values.
#pragma once
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/seed.h"
#include "fitness/backend.h"

namespace evorec::cli {

fitness::BackendKind ParseBackend(const std::string& name);
fitness::Strategy ParseStrategy(const std::string& name);

/// A number as a user would write it (%g: 1e-12, not 0.000000).
inline std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// Throws Error(kUsage) naming the option unless lo <= value <= hi and value is finite.
template <typename T>
void RequireRange(const std::string& option, T value, T lo, T hi) {
  if (!std::isfinite(double(value)) || value < lo || value > hi)
    Fail(ExitCode::kUsage, option + " " + Num(double(value)) + " is out of range: expected " +
                               Num(double(lo)) + " to " + Num(double(hi)));
}

/// `count` finite numbers separated by blanks ("x y z"), or Error(kUsage) naming the option.
std::vector<double> ParseNumbers(const std::string& option, const std::string& text, size_t count);

/// For --seed: refuses "-1", "2^64", "1e26" (CLI11 alone wraps or saturates them), 64.
inline CLI::Validator SeedCheck() {
  return CLI::Validator([](std::string& text) { return SeedProblem(text); }, "SEED");
}

/// Search sizes whose work grows without bound inside each option's range (case 34): at most
/// kMaxParticlesHeld particles per model at once, and without a time budget at most
/// kMaxEvaluations pose evaluations per model (the default recognition makes 8 640).
constexpr double kMaxParticlesHeld = 1e6;
constexpr double kMaxEvaluations = 1e8;
void RequireSearchSize(int particles, int generations, int swarms, double time_budget_ms,
                       const std::string& swarms_option = "--swarms");

}  // namespace evorec::cli
