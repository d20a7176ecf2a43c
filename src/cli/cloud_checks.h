// What a target or scene cloud says before any search (bad-inputs.md cases 19 and 38): points all
// identical or mostly duplicates, a sub-micrometre extent, coordinates beyond the range the
// double-precision origin supports.
#pragma once
#include <string>
#include <vector>

#include "core/cloud.h"

namespace evorec::cli {

/// |coordinate| beyond this (metres) is out of the supported range: a float relative to a
/// double origin keeps about a micrometre there, and no scan is that far from its frame.
constexpr double kMaxCoordinate = 1e9;

/// Warnings about `cloud` (named `what`, e.g. "target"); Error kDataErr when it has finite points
/// but none within kMaxCoordinate (they would all be dropped as out of range, silently).
std::vector<std::string> CheckCloudGeometry(const Cloud& cloud, const std::string& what);

}  // namespace evorec::cli
