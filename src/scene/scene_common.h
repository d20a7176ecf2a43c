// Helpers shared by the target and clutter generators (internal to src/scene).
#pragma once
#include <nlohmann/json.hpp>

#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "scene/degrade.h"
#include "scene/sensor.h"
#include "scene/target.h"

namespace evorec::scene {

/// Seed of an independent PRNG stream for one purpose (pose, samples, noise...).
uint64_t StreamSeed(uint64_t seed, uint64_t stream);
/// Rejects bad values of the options every generator has (Error kUsage naming the option).
void CheckCommon(size_t points, double noise, double dropout, double voxel);
/// Mesh vertices mapped by pose, in double precision.
Points Transformed(const Mesh& mesh, const Pose& pose);
/// Visibility of every point (owners[i] is the owner of point i).
std::vector<Occlusion> QueryAll(const SensorImage& image, const Points& points,
                                const std::vector<uint32_t>& owners);
/// Indices (ascending) of the visible points; with `nearest_per_bin` only the nearest in each
/// sensor bin, so the sensor's angular resolution caps the density (a range image).
std::vector<size_t> VisibleIndices(const SensorImage& image, const Points& points,
                                   const std::vector<Occlusion>& occlusion, bool nearest_per_bin);
void AddNoise(Points& points, double noise, NoiseKind kind, const Eigen::Vector3d& origin, Rng& rng);
nlohmann::ordered_json SensorJson(const RangeSensor& sensor);

}  // namespace evorec::scene
