// `detect` without its files: the options (the CLI's flags), their checks and translation into
// the detector's options, and one run on a loaded database and scene that builds the result JSON.
// The `evorec detect` command and the Python package (src/python) share it.
#pragma once
#include <CLI/CLI.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/bop_input.h"
#include "core/cloud.h"
#include "detect/detector.h"
#include "fitness/backend.h"
#include "io/model_db.h"

namespace evorec::cli {

// The swarms and FPFH's hypotheses together where the PCL baseline is built: on the held-out
// piles 71 % recall at 81 % strict precision against the swarms' 64 % / 80 %, and the 48
// clutter scenes and the Kinect milk scene no worse (docs/results/detect-piles.md).
#ifdef EVOREC_HAVE_FPFH_DETECT
constexpr const char* kDefaultMethod = "both";
#else
constexpr const char* kDefaultMethod = "pso";
#endif

struct DetectArgs {
  std::string models, scene, backend = "auto", strategy = "field", method = kDefaultMethod;
  std::string json, bop, save_labels, crop, viewpoint;
  int max_instances = 0, particles = 0, generations = -1, swarms = 0, rounds = 0;
  int threads = 0;  ///< CPU threads (0 = all cores); the result does not depend on it
  double min_score = -1, voxel = 0, max_range = 0, time_budget_ms = 0, tau = 0, field_voxel = 0;
  // verification terms (detect::VerifyOptions); the detector's defaults unless given
  double max_clutter = -1, continuation_angle = -1, continuation_tol = -1, veil_incidence = -1,
         unobserved_incidence = -1;
  uint64_t seed = 1;
  bool remove_plane = false, sor = false, fail_if_none = false, device_loop = false;
  bool compete = detect::CompeteOptions{}.enabled;
  bool depth_filter = detect::SceneOptions{}.depth_smoothing > 0;
  int scene_id = 0, im_id = 0;
  BopInputArgs bop_input;
};

/// Every `evorec detect` option, bound to `args`.
void AddDetectOptions(CLI::App* app, DetectArgs* args);

/// The detector's and the backend's options from the parsed flags (`app` tells which were
/// given: the rest keep the detector's defaults), checked (Error kUsage / kUnavailable).
struct DetectSetup {
  detect::DetectOptions opt;
  fitness::BackendOptions bopt;
  std::string method;  ///< the JSON's "method"
};
DetectSetup MakeDetectSetup(const DetectArgs& args, const CLI::App& app);

/// A finished detection: the result, the backend that ran it, and its JSON (interface.md)
/// without input.bop.
struct DetectRun {
  detect::DetectResult result;
  std::string backend;
  nlohmann::json json;
};

/// Detects `db`'s models in `scene`. `input_warnings` are the reader's; `args.models` names the
/// database in the JSON.
DetectRun RunDetect(const DetectArgs& args, const DetectSetup& setup, const io::ModelDatabase& db,
                    const Cloud& scene, const std::vector<std::string>& input_warnings,
                    std::chrono::steady_clock::time_point t_start, double load_ms);

}  // namespace evorec::cli
