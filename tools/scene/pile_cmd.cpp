// `evorec-scene pile`: options and help.
#include "pile_cmd.h"

#include "core/seed.h"

namespace evorec::scene_tool {

CLI::App* AddPileCommand(CLI::App& app, PileArgs& a, std::string& models, std::string& out,
                         std::string& truth, bool& force) {
  CLI::App* cmd = app.add_subcommand("pile",
                                     "Objects and distractors dropped into a pile (Bullet), "
                                     "scanned by a laser or a depth camera");
  cmd->add_option("--models", models, "Model database folder (meshes)")->required();
  cmd->add_option("--objects", a.options.objects,
                  "Modelled instances (distinct models while there are enough)")
      ->capture_default_str();
  cmd->add_option("--distractors", a.options.distractors,
                  "Boxes, cylinders, spheres, convex blobs with no model")
      ->capture_default_str();
  cmd->add_option("--sensor", a.sensor, "laser|depth-camera")
      ->capture_default_str()
      ->check(CLI::IsMember({"laser", "depth-camera"}));
  cmd->add_option("--elevation", a.elevation,
                  "Sensor elevation above the table, MIN MAX degrees (lower hides more)")
      ->expected(2)
      ->capture_default_str();
  cmd->add_option("--seed", a.options.seed, "Random seed (same seed, same bytes)")
      ->capture_default_str()
      ->check(CLI::Validator([](std::string& v) { return SeedProblem(v); }, "SEED"));
  cmd->add_option("--out", out, "Output cloud (.pcd keeps the depth camera's organized image)")
      ->required();
  cmd->add_option("--truth", truth, "Output ground-truth JSON")->required();
  cmd->add_flag("--force", force, "Overwrite existing files");
  cmd->footer(
      "Bodies fall from random poses into a bin that is then taken away, onto the table (z = 0)\n"
      "and onto each other, and settle (Bullet, convex hulls). One sensor, at a random azimuth\n"
      "and an elevation drawn from --elevation, ray casts the meshes.\n"
      "laser: angular grid, 0.1-0.5 mm range noise, fewer returns at grazing angles "
      "(unorganized).\n"
      "depth-camera: 640 x 480 pinhole, axial noise growing with depth, disparity quantisation,\n"
      "projector shadows, no returns at grazing angles, flying pixels at depth edges (organized\n"
      "with NaN in .pcd; other formats get the finite points).\n"
      "The truth lists each instance's pose, visible_fraction and surface_fraction (see its\n"
      "visible_fraction_definition), and the distractors apart.\n"
      "Example:\n"
      "  evorec-scene pile --models scenes/models --objects 5 --distractors 2 --sensor laser \\\n"
      "      --seed 7 --out p.pcd --truth p.json");
  return cmd;
}

scene::PileOptions PileOptionsOf(const PileArgs& a) {
  scene::PileOptions o = a.options;
  o.elevation_min_deg = a.elevation[0];
  o.elevation_max_deg = a.elevation[1];
  o.sensor = a.sensor == "laser" ? scene::PileSensor::kLaser : scene::PileSensor::kDepthCamera;
  return o;
}

}  // namespace evorec::scene_tool
