// §5.2 of the paper: wall time of the recognizer's search (10 references x 24 particles,
// ~4000 target points, 90 generations) on each backend and thread count this build can run.
#pragma once
#include <string>
#include <vector>

#include "runner.h"

namespace evorec::experiments {

/// One measured configuration.
struct TimingRow {
  std::string backend;   ///< cpu, opencl, cuda
  std::string device;    ///< the backend's device string
  std::string strategy;  ///< field or exact
  int threads = 0;       ///< CPU threads (0 for devices)
  int references = 0, particles = 0;
  size_t target_points = 0;
  int generations = 0;   ///< update generations actually run (the paper: 90)
  int repeats = 0;       ///< runs whose median is reported
  double setup_ms = 0;   ///< uploading references and building their fields
  double search_ms = 0;  ///< median search time of `generations`
  double projected_90_ms = 0;  ///< search_ms scaled to 90 generations (equal when measured at 90)
};

/// Measures every available configuration. `quick` runs a few generations once; the exact
/// strategy (brute force, the paper's) always runs few generations and is projected to 90.
std::vector<TimingRow> RunTiming(const ModelSet& models, bool quick);

std::string TimingCsvHeader();
std::string TimingCsvLine(const TimingRow& row);

}  // namespace evorec::experiments
