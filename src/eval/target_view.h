// The camera through which BOP's image metrics (MSPD, VSD) see a generated target. A target of
// `evorec-scene target` is a point sample, not a camera image: eval places BOP's Linemod camera
// at the view the generator recorded and makes the "measured" depth image from the target's own
// points and the ray cut's board, so that VSD's visibility masks hide what the data hides.
#pragma once
#include <nlohmann/json.hpp>
#include <vector>

#include "eval/eval.h"

namespace evorec::eval {

/// Linemod's (BOP LM / LM-O) Kinect intrinsics, 640 x 480.
render::Intrinsics TargetIntrinsics();

/// Whether `truth` is a generated scene with no camera of its own (it has "noise_origin", the
/// generator's sensor position, and no "camera").
bool IsGeneratedTarget(const nlohmann::json& truth);

/// The camera of a generated target: TargetIntrinsics() at the view the generator used, taken
/// from, in this order, "sensor" (origin, look_at: the --sensor view), "degradations.occluder"
/// (the ray cut's view) or "noise_origin" looking at the centroid of `cloud` (default targets:
/// 0.6 m above the model; the slab is not a view, so this camera looks down on the slab's cut).
/// Image up is scene +y (as the generator's sensor), scene -x for a view along y. Its depth image
/// is the nearest of `cloud`'s points at each pixel (one pixel per point; empty pixels are 0,
/// which BOP's VSD counts as visible) and of the occluder's board, if any.
TruthCamera GeneratedTargetCamera(const nlohmann::json& truth,
                                  const std::vector<Eigen::Vector3d>& cloud);

}  // namespace evorec::eval
