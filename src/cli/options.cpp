#include "cli/options.h"

#include <sstream>

namespace evorec::cli {

fitness::BackendKind ParseBackend(const std::string& name) {
  if (name == "auto") return fitness::BackendKind::kAuto;
  if (name == "cpu") return fitness::BackendKind::kCpu;
  if (name == "opencl") return fitness::BackendKind::kOpenCL;
  if (name == "cuda") return fitness::BackendKind::kCuda;
  Fail(ExitCode::kUsage, "--backend '" + name + "' is unknown: expected auto, cuda, opencl or cpu");
}

fitness::Strategy ParseStrategy(const std::string& name) {
  if (name == "field") return fitness::Strategy::kField;
  if (name == "exact") return fitness::Strategy::kExact;
  Fail(ExitCode::kUsage, "--strategy '" + name + "' is unknown: expected field or exact");
}

std::vector<double> ParseNumbers(const std::string& option, const std::string& text, size_t count) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(token, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != token.size() || !std::isfinite(x))
      Fail(ExitCode::kUsage, option + " '" + text + "': '" + token + "' is not a finite number");
    v.push_back(x);
  }
  if (v.size() != count)
    Fail(ExitCode::kUsage, option + " '" + text + "': expected " + std::to_string(count) +
                               " numbers, found " + std::to_string(v.size()));
  return v;
}

void RequireSearchSize(int particles, int generations, int swarms, double time_budget_ms,
                       const std::string& swarms_option) {
  const std::string sizes = "--particles " + std::to_string(particles) + " x " + swarms_option +
                            " " + std::to_string(swarms);
  const double held = double(particles) * swarms;
  if (held > kMaxParticlesHeld)
    Fail(ExitCode::kUsage, sizes + " = " + Num(held) + " particles held at once per model (about " +
                               Num(held * 200 / 1e9) + " GB): at most " + Num(kMaxParticlesHeld));
  const double evaluations = held * generations;
  if (time_budget_ms <= 0 && evaluations > kMaxEvaluations)
    Fail(ExitCode::kUsage, sizes + " x --generations " + std::to_string(generations) + " = " +
                               Num(evaluations) + " pose evaluations per model: at most " +
                               Num(kMaxEvaluations) +
                               " without --time-budget-ms; lower one, or give a budget");
}

}  // namespace evorec::cli
