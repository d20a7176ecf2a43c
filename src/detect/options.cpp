// Option checks and the default search of the detector's stages.
#include "detect/options.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace evorec::detect {
namespace {

void Require(bool ok, const std::string& option, double value, const std::string& expected) {
  if (!ok)
    Fail(ExitCode::kUsage,
         option + " " + std::to_string(value) + " is invalid: expected " + expected);
}

}  // namespace

optim::Params ProposeOptions::DefaultSearch() {
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.population = 24;
  p.generations = 50;
  p.stagnation_generations = 12;
  return p;
}

void ValidateOptions(const DetectOptions& o) {
  Require(std::isfinite(o.scene.max_range) && o.scene.max_range >= 0, "--max-range",
          o.scene.max_range, "metres > 0");
  Require(std::isfinite(o.scene.voxel) && o.scene.voxel >= 0, "--voxel", o.scene.voxel,
          "metres > 0");
  Require(std::isfinite(o.tau) && o.tau >= 0, "--tau", o.tau, "metres > 0");
  Require(o.scene.flying_pixel_angle >= 0 && o.scene.flying_pixel_angle < 90,
          "scene.flying_pixel_angle", o.scene.flying_pixel_angle, "degrees in [0, 90)");
  Require(o.scene.depth_smoothing >= 0 && o.scene.depth_smoothing <= 10, "scene.depth_smoothing",
          o.scene.depth_smoothing, "pixels in [0, 10]");
  Require(o.scene.depth_smoothing_tolerance > 0 && o.scene.depth_smoothing_tolerance < 1,
          "scene.depth_smoothing_tolerance", o.scene.depth_smoothing_tolerance,
          "a fraction in (0, 1)");
  Require(std::isfinite(o.scene.plane_threshold) && o.scene.plane_threshold >= 0,
          "--plane-threshold", o.scene.plane_threshold, "metres > 0");
  Require(o.verify.min_score >= 0 && o.verify.min_score <= 1, "--min-score", o.verify.min_score,
          "a value in [0, 1]");
  Require(o.verify.min_inlier_fraction >= 0 && o.verify.min_inlier_fraction <= 1,
          "--min-inlier-fraction", o.verify.min_inlier_fraction, "a value in [0, 1]");
  Require(std::isfinite(o.verify.max_clutter_fraction) && o.verify.max_clutter_fraction >= 0,
          "--max-clutter", o.verify.max_clutter_fraction, ">= 0");
  Require(o.select.max_overlap > 0 && o.select.max_overlap <= 1, "--max-overlap",
          o.select.max_overlap, "a value in (0, 1]");
  Require(o.propose.swarms_per_seed >= 1 && o.propose.swarms_per_seed <= 256, "--swarms",
          o.propose.swarms_per_seed, "1 .. 256");
  Require(o.select.max_instances >= 0, "--max-instances", o.select.max_instances,
          "an integer >= 0");
  Require(o.select.max_rounds >= 1 && o.select.max_rounds <= 100, "--rounds", o.select.max_rounds,
          "1 .. 100");
  Require(std::isfinite(o.time_budget_ms) && o.time_budget_ms >= 0, "--time-budget-ms",
          o.time_budget_ms, "milliseconds >= 0");
  Require(o.propose.search.population >= 4 && o.propose.search.population <= 100000, "--particles",
          o.propose.search.population, "4 .. 100000");
  Require(o.propose.search.generations >= 0 && o.propose.search.generations <= 1000000,
          "--generations", o.propose.search.generations, "0 .. 1000000");
  Require(o.propose.min_cluster_fraction >= 0 && o.propose.min_cluster_fraction <= 10,
          "--min-cluster-fraction", o.propose.min_cluster_fraction, "0 .. 10");
  Require(std::isfinite(o.propose.search_tau_factor) && o.propose.search_tau_factor >= 1 &&
              o.propose.search_tau_factor <= 10,
          "--search-tau-factor", o.propose.search_tau_factor, "1 .. 10");
  Require(o.refine.spin_steps >= 0 && o.refine.spin_steps <= 360, "--spin-steps",
          o.refine.spin_steps, "0 .. 360");
  Require(o.refine.slide_steps >= 0 && o.refine.slide_steps <= 100, "--slide-steps",
          o.refine.slide_steps, "0 .. 100");
  Require(o.refine.spin_candidates >= 0 && o.refine.spin_candidates <= 64, "--spin-candidates",
          o.refine.spin_candidates, "0 .. 64");
  Require(o.refine.wide_spin_candidates >= 0 && o.refine.wide_spin_candidates <= 64,
          "--wide-spin-candidates", o.refine.wide_spin_candidates, "0 .. 64");
  Require(o.refine.seen_turn_candidates >= 0 && o.refine.seen_turn_candidates <= 64,
          "refine.seen_turn_candidates", o.refine.seen_turn_candidates, "0 .. 64");
  Require(o.refine.seen_turn_score >= 0 && o.refine.seen_turn_score <= 1, "refine.seen_turn_score",
          o.refine.seen_turn_score, "a value in [0, 1]");
  Require(o.refine.turn_passes >= 1 && o.refine.turn_passes <= 8, "refine.turn_passes",
          o.refine.turn_passes, "1 .. 8");
  Require(std::isfinite(o.refine.wide_spin_score) && o.refine.wide_spin_score >= 0,
          "--wide-spin-score", o.refine.wide_spin_score, ">= 0");
  Require(o.refine.screen_score >= 0 && o.refine.screen_score <= 1, "refine.screen_score",
          o.refine.screen_score, "a value in [0, 1]");
  Require(std::isfinite(o.refine.spin_margin) && o.refine.spin_margin >= 0, "--spin-margin",
          o.refine.spin_margin, ">= 0");
  Require(std::isfinite(o.verify.segment_angle) && o.verify.segment_angle >= 0 &&
              o.verify.segment_angle <= 90,
          "--segment-angle", o.verify.segment_angle, "degrees in [0, 90]");
  Require(std::isfinite(o.verify.max_incidence) && o.verify.max_incidence > 0 &&
              o.verify.max_incidence <= 90,
          "--max-incidence", o.verify.max_incidence, "degrees in (0, 90]");
  for (const auto& [name, v] : {std::pair{"--unobserved-incidence", o.verify.unobserved_incidence},
                                {"--continuation-angle", o.verify.continuation_angle},
                                {"--veil-incidence", o.verify.veil_incidence}})
    Require(std::isfinite(v) && v >= 0 && v <= 90, name, v, "degrees in [0, 90]");
  Require(std::isfinite(o.verify.continuation_tol_tau) && o.verify.continuation_tol_tau >= 0,
          "--continuation-tol", o.verify.continuation_tol_tau, ">= 0");
  Require(std::isfinite(o.verify.continuation_radius_tau) && o.verify.continuation_radius_tau >= 0,
          "verify.continuation_radius_tau", o.verify.continuation_radius_tau, ">= 0");
  Require(std::isfinite(o.verify.continuation_step_tol_tau) && o.verify.continuation_step_tol_tau > 0,
          "verify.continuation_step_tol_tau", o.verify.continuation_step_tol_tau, "> 0");
  Require(o.compete.swarms >= 0 && o.compete.swarms <= 256, "compete.swarms", o.compete.swarms,
          "0 .. 256");
  Require(std::isfinite(o.compete.generator_reach) && o.compete.generator_reach >= 0,
          "compete.generator_reach", o.compete.generator_reach, ">= 0");
  Require(o.threads >= 0 && o.threads <= 4096, "--threads", o.threads, "0 (all cores) .. 4096");
  Require(o.models.search_points >= 10, "--search-points", double(o.models.search_points), ">= 10");
  Require(o.models.verify_points >= 10, "--verify-points", double(o.models.verify_points), ">= 10");
  if (o.scene.crop) {
    const Bounds& c = *o.scene.crop;
    if (!c.min.allFinite() || !c.max.allFinite() || (c.min.array() > c.max.array()).any())
      Fail(ExitCode::kUsage,
           "--crop: expected finite \"xmin ymin zmin xmax ymax zmax\" with min <= max");
  }
  if (o.scene.viewpoint && !o.scene.viewpoint->allFinite())
    Fail(ExitCode::kUsage, "--viewpoint: expected three finite numbers");
}

}  // namespace evorec::detect
