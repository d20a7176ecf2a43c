// The version string reported by `evorec version` and in every result JSON.
#pragma once

namespace evorec {
inline constexpr const char* kVersion = "0.1.0";
}
