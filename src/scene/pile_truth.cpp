// The pile's ground truth (see pile_truth.h).
#include "scene/pile_truth.h"

#include "core/version.h"

namespace evorec::scene {
namespace {

constexpr const char* kVisibleDefinition =
    "visible_fraction = visible_rays / unoccluded_rays, counted on the sensor's noise-free ray "
    "grid: visible_rays meet the instance first, unoccluded_rays meet it at all (what it would "
    "show were every other body removed; its self-occlusion is not counted). 1 = nothing in "
    "front of it, 0 = hidden (or out of view, when unoccluded_rays is 0). points: the instance's "
    "points in the cloud, after the sensor's losses";

nlohmann::ordered_json Visibility(const Scan& scan, size_t owner) {
  nlohmann::ordered_json e;
  const size_t vis = scan.visible_rays[owner], all = scan.unoccluded_rays[owner];
  e["visible_fraction"] = all ? double(vis) / double(all) : 0.0;
  e["visible_rays"] = vis;
  e["unoccluded_rays"] = all;
  e["points"] = scan.points[owner];
  return e;
}

}  // namespace

nlohmann::ordered_json PileTruth(const std::vector<PileItem>& items, const Table& table,
                                 const SettleResult& settled, const Scan& scan,
                                 const PileOptions& o) {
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
      e.update(Visibility(scan, i));
      objects.push_back(e);
    } else {
      e = it.shape;
      e["distractor"] = distractors.size();
      PutPose(e, pose);
      e.update(Visibility(scan, i));
      distractors.push_back(e);
    }
  }
  j["distractors"] = distractors;
  j["objects"] = objects;
  return j;
}

}  // namespace evorec::scene
