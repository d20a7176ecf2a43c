// Reading JSON files with errors that say where: the line and column of a syntax error, the
// path of a missing or ill-typed key.
#pragma once
#include <nlohmann/json.hpp>

#include <string>

#include "core/pose.h"

namespace evorec::eval {

/// Parses the file; Error kNoInput when missing/unreadable, kDataErr (line, column) when malformed.
nlohmann::json ReadJsonFile(const std::string& path);
/// j[key], or Error kDataErr "FILE: WHERE: missing key "key" (expected WHAT)".
const nlohmann::json& Need(const nlohmann::json& j, const char* key, const std::string& file,
                           const std::string& where, const char* expected);
std::string NeedString(const nlohmann::json& j, const char* key, const std::string& file,
                       const std::string& where);
double NeedNumber(const nlohmann::json& j, const char* key, const std::string& file,
                  const std::string& where);
/// A pose from "R" (9 numbers) and "t" (3), or from "T" (16, row-major).
Pose NeedPose(const nlohmann::json& j, const std::string& file, const std::string& where);

}  // namespace evorec::eval
