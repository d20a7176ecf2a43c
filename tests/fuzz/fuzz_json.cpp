// libFuzzer target for the JSON readers: ground truth (eval::ReadTruth), results
// (eval::ReadResult) or models.json (io::LoadModelDatabase over a scratch folder holding two tiny
// model files), chosen by EVOREC_FUZZ_JSON. The readers take paths, so each input is written
// to a per-process scratch file first. evorec::Error is the expected answer to bad JSON.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "eval/eval.h"
#include "io/model_db.h"

namespace {

namespace fs = std::filesystem;

const std::string& Scratch() {
  static const std::string dir = [] {
    const fs::path d = fs::temp_directory_path() / ("evorec_fuzz_" + std::to_string(getpid()));
    fs::create_directories(d);
    std::ofstream(d / "a.xyz") << "0 0 0\n0.1 0 0\n0 0.1 0\n0 0 0.1\n0.05 0.05 0.02\n";
    std::ofstream(d / "b.obj") << "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
    return d.string();
  }();
  return dir;
}

// The harness keeps models.json inside its scratch folder and cheap: file names with a path
// separator (which could reach /dev/zero) and sample counts above 20000 are skipped, not
// judged; the reader's own limits are not what these skips test.
bool OutsideHarness(const nlohmann::json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    return s.find('/') != std::string::npos || s.find('\\') != std::string::npos || s.find("..") != std::string::npos;
  }
  if (j.is_number() && j.get<double>() > 20000) return true;
  if (j.is_structured())
    for (const auto& v : j)
      if (OutsideHarness(v)) return true;
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string mode = EVOREC_FUZZ_JSON;
  const std::string path = Scratch() + (mode == "models" ? "/models.json" : "/in.json");
  if (mode == "models") {
    const nlohmann::json j = nlohmann::json::parse(bytes, nullptr, false);
    if (!j.is_discarded() && OutsideHarness(j)) return 0;
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  try {
    if (mode == "truth") {
      const evorec::eval::Truth t = evorec::eval::ReadTruth(path);
      for (const auto& o : t.objects)
        if (!o.pose.R.allFinite()) __builtin_trap();
    } else if (mode == "result") {
      evorec::eval::ReadResult(path);
    } else {
      const evorec::io::ModelDatabase db = evorec::io::LoadModelDatabase(Scratch());
      for (const auto& m : db.models)
        if (m.cloud.size() < 3) __builtin_trap();  // unusable models must be refused
    }
  } catch (const evorec::Error&) {
  }
  return 0;
}
