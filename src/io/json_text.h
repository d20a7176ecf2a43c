// Reading JSON inputs (models.json, truths, results) safely: nesting depth and file size bounded,
// syntax errors located by line and column, and error messages that quote at most a short excerpt
// of the input (a 100 000-level value once crashed the error path and made 120 KB "lines").
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace evorec::io {

constexpr int kMaxJsonDepth = 100;              ///< nested arrays/objects; ours need 5
constexpr size_t kMaxJsonBytes = size_t(256) << 20;  ///< far beyond any result or database
constexpr size_t kMaxQuoted = 200;              ///< characters of input an error may quote

/// Parses `text` read from `name`; Error kDataErr "name: line L, column C: not valid JSON (...)",
/// or "nested deeper than 100 levels" (no recursion, no stack overflow, whatever the depth).
nlohmann::json ParseJson(const std::string& text, const std::string& name);
/// ReadFile(path, kMaxJsonBytes) then ParseJson; "empty file" for 0 bytes.
nlohmann::json ReadJson(const std::string& path);
/// `text` cut to kMaxQuoted characters ("... (N characters)" appended when cut).
std::string Excerpt(const std::string& text);
/// A value as JSON text for an error message, cut like Excerpt.
std::string JsonExcerpt(const nlohmann::json& value);

}  // namespace evorec::io
