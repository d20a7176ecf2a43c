// The scenes of `evorec-bench detect` and a hash of a run's detections.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "detect/detector.h"
#include "scene/target.h"

namespace evorec::bench {

/// kind "pile" (depth camera) or "pile-laser": a Bullet pile (seed 14) of `instances` of the
/// first five built-in models, cut to at most `points` by a seeded random subset; "clutter":
/// seeded clutter of the models `names`, rescaled once towards `points`.
scene::Scene MakeDetectScene(const std::string& kind, int instances, size_t points,
                             const std::vector<std::string>& names);

/// FNV-1a over every detection's model, pose, score and explained points (to the bit).
uint64_t DetectionsHash(const std::vector<detect::Detection>& detections);

}  // namespace evorec::bench
