// The paper's baseline (voxel downsampling, normals, FPFH, SAC-IA, ICP) and PCL's stronger
// SampleConsensusPrerejective, behind evorec types only: PCL stays inside fpfh.cpp.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"

namespace evorec::baseline {

/// Which coarse alignment runs before ICP.
enum class FpfhVariant {
  kSacIa,         ///< pcl::SampleConsensusInitialAlignment (the paper's)
  kPrerejective,  ///< pcl::SampleConsensusPrerejective (polygon prerejection + inlier fraction)
};
/// "sac-ia" or "prerejective"; Error kUsage for anything else.
FpfhVariant ParseFpfhVariant(const std::string& name);
std::string FpfhVariantName(FpfhVariant variant);

/// Parameters in metres; a 0 length means "derived from the model diameter d" as noted.
struct FpfhOptions {
  FpfhVariant variant = FpfhVariant::kSacIa;
  double voxel = 0.0;                ///< downsampling voxel edge; 0 = d / 40
  double normal_radius = 0.0;        ///< normal estimation radius; 0 = 2 voxels
  double feature_radius = 0.0;       ///< FPFH radius; 0 = 5 voxels
  double min_sample_distance = 0.0;  ///< SAC-IA: min distance between samples; 0 = d / 10
  double max_correspondence = 0.0;   ///< consensus inlier distance (not squared); 0 = 2 voxels
  int iterations = 0;  ///< consensus hypotheses; 0 = 1000 (SAC-IA), 5000 (prerejective)
  int samples = 3;     ///< correspondences per hypothesis
  int correspondence_randomness = 5;    ///< a sample's match is drawn from its k nearest features
  double similarity_threshold = 0.9;    ///< prerejective: polygon edge-length similarity in [0, 1)
  double inlier_fraction = 0.25;        ///< prerejective: model points that must be inliers, [0, 1]
  int icp_iterations = 50;              ///< ICP refinement iterations; 0 = no ICP
  double icp_max_correspondence = 0.0;  ///< ICP pair distance; 0 = 2 voxels
  uint64_t seed = 1;  ///< PCL draws from std::rand: srand(seed) before each consensus
  /// 0 = none; counted from the call's start and checked between chunks of the consensus (the
  /// features and ICP always run in full).
  double time_budget_ms = 0.0;
  int threads = 1;  ///< OpenMP threads for normals and features; 0 = all
};

/// Wall-clock time of each stage, in milliseconds.
struct FpfhTimings {
  double features = 0.0;   ///< centring, downsampling, normals and FPFH of model and target
  double consensus = 0.0;  ///< SAC-IA or prerejective
  double icp = 0.0;
  double total = 0.0;
};

/// One alignment: `pose` maps model coordinates to target coordinates (p_target = R p_model + t).
struct FpfhResult {
  bool found = false;  ///< false: the consensus produced no hypothesis; pose is meaningless
  Pose pose;
  /// The paper's fitness: mean over target points of the squared distance to the posed model (m^2).
  double fitness = std::numeric_limits<double>::infinity();
  double inlier_fraction = 0.0;  ///< target points within max_correspondence of the posed model
  double rmse = 0.0;             ///< RMS of those inlier distances (m)
  bool icp_used = false;         ///< ICP ran and lowered the fitness
  bool timed_out = false;        ///< the time budget cut the consensus short
  int iterations_run = 0;        ///< consensus hypotheses actually drawn
  size_t model_keypoints = 0;    ///< model points after downsampling (with features)
  size_t target_keypoints = 0;   ///< target points after downsampling (with features)
  FpfhTimings timing_ms;
};

/// Aligns `model` to `target`. Both are centred in double precision internally and the reported
/// pose is in their file frames. Non-finite points are ignored. Both PCL consensus classes draw
/// from std::rand, so this reseeds it (srand) and is repeatable only while no other thread calls
/// std::rand meanwhile. Error kDataErr when either cloud has too few finite points, kUsage for an
/// option out of range.
FpfhResult AlignFpfh(const Cloud& model, const Cloud& target, const FpfhOptions& options = {});

/// A reference object for recognition.
struct NamedCloud {
  std::string name;
  Cloud cloud;
};

/// One reference's best alignment to the target.
struct FpfhCandidate {
  std::string name;
  size_t index = 0;  ///< position in the `models` argument
  FpfhResult result;
};

/// Aligns every model to `target` (each with the same seed, so the order of models does not
/// matter) and ranks them: found before not found, then by fitness, lowest first. A time budget
/// is shared: each model gets an equal part of what is left.
std::vector<FpfhCandidate> RecognizeFpfh(const std::vector<NamedCloud>& models, const Cloud& target,
                                         const FpfhOptions& options = {});

}  // namespace evorec::baseline
