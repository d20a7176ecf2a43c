// Checking a --seed value as text: CLI11 would wrap "-1" and saturate "2^64" or "1e26" silently.
#pragma once
#include <cstdint>
#include <string>

namespace evorec {

/// "" when `text` is a whole decimal number from 0 to 2^64 - 1 (no sign, point or exponent);
/// otherwise why it is not a seed (bad-inputs.md case 36).
inline std::string SeedProblem(const std::string& text) {
  const std::string expected = "expected a whole number from 0 to 18446744073709551615";
  if (text.empty()) return "an empty seed: " + expected;
  uint64_t value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return "'" + text.substr(0, 40) + "' is not a seed: " + expected;
    const uint64_t digit = uint64_t(c - '0');
    if (value > (UINT64_MAX - digit) / 10)
      return "'" + text.substr(0, 40) + "' is beyond 2^64 - 1: " + expected;
    value = value * 10 + digit;
  }
  return "";
}

}  // namespace evorec
