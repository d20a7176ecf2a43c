// The result JSON of interface.md, shared by `recognize` and `detect`.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "core/pose.h"
#include "optim/optimizer.h"

namespace evorec::cli {

/// {"R": row-major 9, "t": 3, "T": row-major 16}.
nlohmann::ordered_json PoseJson(const Pose& pose);
/// The skeleton every result starts from: version, command, status ("ok", "timeout",
/// "interrupted"), seed.
nlohmann::ordered_json ResultSkeleton(const std::string& command, optim::Status status, uint64_t seed);
/// The "models" field of a result: the database folder as an absolute path, so `evorec render`
/// finds it from any working folder.
std::string ModelsField(const std::string& folder);
/// Writes `result` to `path` ("-" or empty = stdout), atomically; refuses to overwrite an input.
void EmitResult(const nlohmann::ordered_json& result, const std::string& path,
                const std::vector<std::string>& inputs);

}  // namespace evorec::cli
