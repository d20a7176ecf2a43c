// Squared-distance fields: their geometry (bounds + margin, voxel) and an exact builder (a
// kd-tree radius query per block of samples, then a brute force over its candidates).
#pragma once
#include <vector>

#include "core/cloud.h"
#include "fitness/backend.h"

namespace evorec::fitness {

/// Samples along the longest side of the padded box at the default resolution: 128^3 floats
/// is 8 MiB, the budget for one reference's field.
constexpr int kDefaultFieldSamples = 128;
/// Margin around the cloud's bounds, as a fraction of the longest extent.
constexpr double kFieldMarginFraction = 0.1;
/// Largest field evorec builds (a scene of 1 m^3 at 2 mm with its margin is ~0.87 GB).
constexpr size_t kMaxFieldBytes = size_t(2) << 30;

/// Geometry of the field of `points` at `voxel` metres (0: `samples` along the longest side of
/// the padded box; at least 2).
FieldInfo PlanField(const std::vector<Point>& points, float voxel,
                    int samples = kDefaultFieldSamples);
/// Exact squared distance from each sample to the nearest point, x fastest, then y, then z.
/// `reach` > 0: a sample with no point within `reach` holds reach^2 instead of its distance (the
/// kd-tree stops there, which is most of a scene's box). Evaluations truncated at tau <=
/// reach - 2 sqrt(3) voxel read the same fitness and inliers from it as from the exact field:
/// every cell with such a sample lies wholly beyond tau + sqrt(3) voxel, so its interpolated
/// squared distances are above tau^2 either way.
/// `simd` false: the portable brute force instead of AVX2 (the same values).
std::vector<float> BuildField(const std::vector<Point>& points, const FieldInfo& info, int threads,
                              double reach = 0.0, bool simd = true);

}  // namespace evorec::fitness
