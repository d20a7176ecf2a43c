// The pile's ground truth (see pile_truth.h).
#include "scene/pile_truth.h"

#include "core/version.h"

namespace evorec::scene {
namespace {

constexpr const char* kVisibleDefinition =
    "visible_fraction = visible surface / unoccluded surface from the sensor's viewpoint, both "
    "measured on surface_samples points uniform over the instance's area (a point counts when "
    "it is in the field of view and the straight line from the sensor reaches it): visible with "
    "every body in place, unoccluded with every other body removed (so its self-occlusion does "
    "not count; 1 = nothing in front of it, 0 = hidden or out of view). surface_fraction = "
    "visible surface / whole surface, the meaning of clutter's visible_fraction. visible_rays / "
    "unoccluded_rays: the same on the sensor's noise-free ray grid (projected area). points: the "
    "instance's points in the cloud, after the sensor's losses";

nlohmann::ordered_json Visibility(const Scan& scan, const SurfaceCount& c, size_t owner) {
  nlohmann::ordered_json e;
  e["visible_fraction"] = c.unoccluded ? double(c.visible) / double(c.unoccluded) : 0.0;
  e["surface_fraction"] = c.samples ? double(c.visible) / double(c.samples) : 0.0;
  e["surface_samples"] = c.samples;
  e["visible_rays"] = scan.visible_rays[owner];
  e["unoccluded_rays"] = scan.unoccluded_rays[owner];
  e["points"] = scan.points[owner];
  return e;
}

}  // namespace

nlohmann::ordered_json PileTruth(const std::vector<PileItem>& items, const Table& table,
                                 const SettleResult& settled, const Scan& scan,
                                 const std::vector<SurfaceCount>& surfaces, const PileOptions& o) {
  nlohmann::ordered_json j;
  size_t finite = 0;
  for (const Point& p : scan.cloud.points) finite += p.allFinite() ? 1 : 0;
  j["cloud"] = o.cloud_name;
  j["generator"] = std::string("evorec-scene ") + kVersion + " pile";
  j["seed"] = o.seed;
  j["models"] = o.models_ref;
  j["points"] = finite;
  if (scan.width > 0) j["organized"] = {{"width", scan.width}, {"height", scan.height}};
  j["sensor"] = scan.description;
  j["plane"] = {{"present", true},
                {"z", 0.0},
                {"centre", {table.centre.x(), table.centre.y()}},
                {"half_size", {table.half.x(), table.half.y()}},
                {"points", scan.points[items.size()]}};
  j["physics"] = {{"engine", "Bullet (single-threaded, convex hulls)"},
                  {"steps", settled.steps},
                  {"time_step_s", SettleOptions{}.time_step},
                  {"at_rest", settled.at_rest},
                  {"max_penetration_m", settled.max_penetration}};
  j["visible_fraction_definition"] = kVisibleDefinition;
  nlohmann::ordered_json objects = nlohmann::ordered_json::array(), distractors = objects;
  for (size_t i = 0; i < items.size(); ++i) {
    const PileItem& it = items[i];
    nlohmann::ordered_json e;
    // The mesh's vertices are relative to its origin; the truth maps model file coordinates.
    const Pose pose{it.pose.R, it.pose.t - it.pose.R * it.mesh.origin};
    if (it.model) {
      e["model"] = it.model->name;
      e["instance"] = objects.size();
      PutPose(e, pose);
      e.update(Visibility(scan, surfaces[i], i));
      objects.push_back(e);
    } else {
      e = it.shape;
      e["distractor"] = distractors.size();
      PutPose(e, pose);
      e.update(Visibility(scan, surfaces[i], i));
      distractors.push_back(e);
    }
  }
  j["distractors"] = distractors;
  j["objects"] = objects;
  return j;
}

}  // namespace evorec::scene
