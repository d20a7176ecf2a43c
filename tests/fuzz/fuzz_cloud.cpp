// libFuzzer target for the cloud/mesh readers: decodes the input through io::ParseBytes as a
// file with the extension EVOREC_FUZZ_EXT (one binary per format). evorec::Error is the
// expected answer to bad bytes; anything else (crash, sanitizer report, other exception,
// huge allocation) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "io/cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const evorec::io::FileContents c = evorec::io::ParseBytes("fuzz." EVOREC_FUZZ_EXT, bytes);
    // Every face must index a vertex: consumers index without checking.
    for (const auto& f : c.faces)
      for (uint32_t v : f)
        if (v >= c.cloud.points.size()) __builtin_trap();
    if (!c.cloud.normals.empty() && c.cloud.normals.size() != c.cloud.points.size()) __builtin_trap();
    if (c.info.points < c.cloud.points.size()) __builtin_trap();
    // The double origin of far-away clouds is always a finite whole-metre position.
    if (!c.cloud.origin.allFinite() || c.cloud.origin != c.cloud.origin.array().round().matrix()) __builtin_trap();
  } catch (const evorec::Error&) {
  }
  return 0;
}
