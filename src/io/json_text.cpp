// Bounded JSON parsing: nlohmann's parser is iterative, but the value it builds is not bounded in
// depth; its callback sees every nesting step, so a depth limit stops the parse early.
#include "io/json_text.h"

#include "core/error.h"
#include "io/atomic_file.h"

namespace evorec::io {
namespace {

struct TooDeep {};

std::string Location(const std::string& text, size_t byte) {
  size_t line = 1, column = 1;
  const size_t end = std::min(byte, text.size());
  for (size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace

std::string Excerpt(const std::string& text) {
  if (text.size() <= kMaxQuoted) return text;
  return text.substr(0, kMaxQuoted) + "... (" + std::to_string(text.size()) + " characters)";
}

std::string JsonExcerpt(const nlohmann::json& value) {
  // Depth is bounded at parse time, so dump() cannot recurse deeply; it may still be long.
  return Excerpt(value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

nlohmann::json ParseJson(const std::string& text, const std::string& name) {
  const auto bound = [](int depth, nlohmann::json::parse_event_t event, nlohmann::json&) {
    if ((event == nlohmann::json::parse_event_t::object_start ||
         event == nlohmann::json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth)
      throw TooDeep{};
    return true;
  };
  try {
    return nlohmann::json::parse(text, bound);
  } catch (const TooDeep&) {
    Fail(ExitCode::kDataErr, name + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                 " levels (arrays or objects); expected a flat file such as "
                                 "{\"models\": [...]}");
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based and points just past the offending character.
    std::string what = e.what();
    const size_t colon = what.find("error: ");
    if (colon != std::string::npos) what = what.substr(colon + 7);
    Fail(ExitCode::kDataErr, name + ": " + Location(text, e.byte > 0 ? e.byte - 1 : 0) +
                                 ": not valid JSON (" + Excerpt(what) +
                                 "); check the file was written completely");
  } catch (const nlohmann::json::exception& e) {
    // out_of_range.406: a number beyond double (found by fuzz_truth_json/fuzz_models_json).
    Fail(ExitCode::kDataErr, name + ": not valid JSON (" + Excerpt(e.what()) + ")");
  }
}

nlohmann::json ReadJson(const std::string& path) {
  const std::string text = ReadFile(path, kMaxJsonBytes);
  const std::string name = path == "-" ? "stdin" : path;
  if (text.empty()) Fail(ExitCode::kDataErr, name + ": empty file (expected a JSON object)");
  return ParseJson(text, name);
}

}  // namespace evorec::io
