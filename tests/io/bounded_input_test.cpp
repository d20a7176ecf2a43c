// Inputs read within bounds (issue 19 cases 31, 35): JSON nesting depth, what an error may quote,
// and the bytes taken from a non-regular input such as /dev/zero.
#include <gtest/gtest.h>

#include <string>

#include "io/atomic_file.h"
#include "io/json_text.h"
#include "io/model_db.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::TempDir;
using testing::Throws;
using testing::WriteBytes;

std::string Nested(size_t levels, const std::string& inner = "1") {
  return std::string(levels, '[') + inner + std::string(levels, ']');
}

TEST(BoundedJson, DepthUpToTheLimitParses) {
  const nlohmann::json j = ParseJson(Nested(size_t(kMaxJsonDepth)), "x.json");
  EXPECT_TRUE(j.is_array());
  EXPECT_TRUE(ParseJson(R"({"a": {"b": [1, {"c": []}]}})", "x.json").is_object());
}

TEST(BoundedJson, Case31DeepNestingIs65WithAShortMessage) {
  for (size_t levels : {size_t(kMaxJsonDepth) + 1, size_t(100000), size_t(1000000)}) {
    std::string message;
    EXPECT_TRUE(Throws([&] { ParseJson(Nested(levels), "deep.json"); }, ExitCode::kDataErr,
                       "deep.json: JSON nested deeper than 100 levels"))
        << levels;
    try {
      ParseJson("{\"models\": " + Nested(levels, "{\"x\": 1}") + "}", "deep.json");
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_LT(message.size(), 400u) << message.substr(0, 400);
  }
}

TEST(BoundedJson, ErrorsQuoteAtMostAShortExcerpt) {
  // A syntax error inside a 1 MB string: nlohmann quotes the whole token; we keep 200 characters.
  const std::string text = "{\"models\": \"" + std::string(1 << 20, 'a') + "\x01\"}";
  std::string message;
  try {
    ParseJson(text, "long.json");
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("long.json: line 1, column"), std::string::npos) << message.substr(0, 300);
  EXPECT_LT(message.size(), 2 * kMaxQuoted + 200) << message.substr(0, 300);
  EXPECT_EQ(Excerpt("short"), "short");
  EXPECT_EQ(Excerpt(std::string(1000, 'b')).size(), kMaxQuoted + std::string("... (1000 characters)").size());
  nlohmann::json wide = nlohmann::json::array();
  for (int i = 0; i < 60000; ++i) wide.push_back(i);
  EXPECT_LE(JsonExcerpt(wide).size(), kMaxQuoted + 40);
}

TEST(BoundedJson, ModelsJsonValueErrorsAreShort) {
  TempDir dir;
  std::string wide = "[";
  for (int i = 0; i < 60000; ++i) wide += (i ? ",1" : "1");
  wide += "]";
  WriteBytes(dir / "models.json", R"({"models": [{"name": "m", "file": )" + wide + "}]}");
  std::string message;
  try {
    LoadModelDatabase(dir.path());
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    message = e.what();
  }
  EXPECT_NE(message.find("models[0].file: expected a file name"), std::string::npos) << message.substr(0, 300);
  EXPECT_LT(message.size(), 500u);
  WriteBytes(dir / "models.json", R"({"models": [{"name": "m", "file": )" + Nested(100000) + "}]}");
  EXPECT_TRUE(Throws([&] { LoadModelDatabase(dir.path()); }, ExitCode::kDataErr, "nested deeper"));
}

TEST(BoundedRead, Case35EndlessDeviceIsCutAtTheLimit) {
  // /dev/zero never ends: read up to the limit, then 65 naming it.
  EXPECT_TRUE(Throws([] { ReadFile("/dev/zero", size_t(1) << 20); }, ExitCode::kDataErr,
                     "/dev/zero: more than 1 MiB from a non-regular input"));
  EXPECT_TRUE(Throws([] { ReadJson("/dev/zero"); }, ExitCode::kDataErr, "/dev/zero: more than"));
  EXPECT_GE(StreamLimit(), size_t(1) << 20);
}

TEST(BoundedRead, RegularFilesAboveALimitAreRefusedBeforeReading) {
  TempDir dir;
  WriteBytes(dir / "big.json", std::string(3 << 20, ' '));
  EXPECT_TRUE(Throws([&] { ReadFile(dir / "big.json", size_t(2) << 20); }, ExitCode::kDataErr,
                     "more than 2 MiB"));
  EXPECT_EQ(ReadFile(dir / "big.json").size(), size_t(3) << 20);  // no limit asked: all of it
  // /proc files say size 0 but have content: read, within the stream limit.
  EXPECT_NE(ReadFile("/proc/self/status").find("Name:"), std::string::npos);
}

}  // namespace
}  // namespace evorec::io
