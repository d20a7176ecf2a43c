// FPFH + SAC-IA/prerejective + ICP through PCL. The only translation unit of the baseline that
// includes PCL (its headers are slow to compile), so all PCL types stay in this file.
#include "baseline/fpfh.h"

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ia_ransac.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>

#include "baseline/bounded_search.h"
#include "baseline/pcl_features.h"
#include "core/deadline.h"
#include "core/error.h"

namespace evorec::baseline {
namespace {

using internal::CloudT;
using internal::FeaturesT;
using internal::PointT;
using Clock = std::chrono::steady_clock;

// Every length the pipeline uses, with the defaults resolved against the model diameter.
struct Scales {
  double voxel, normal_radius, feature_radius, min_sample_distance, max_correspondence,
      icp_max_correspondence;
  int iterations;
};

void Require(bool ok, const std::string& what) {
  if (!ok) Fail(ExitCode::kUsage, "fpfh options: " + what);
}

void Validate(const FpfhOptions& o) {
  Require(o.voxel >= 0 && o.normal_radius >= 0 && o.feature_radius >= 0 &&
              o.min_sample_distance >= 0 && o.max_correspondence >= 0 &&
              o.icp_max_correspondence >= 0,
          "lengths must be >= 0 (0 = derived from the model diameter)");
  Require(o.iterations >= 0, "iterations must be >= 0, got " + std::to_string(o.iterations));
  Require(o.samples >= 3, "samples must be >= 3 (a rigid transform needs 3 pairs), got " +
                              std::to_string(o.samples));
  Require(o.correspondence_randomness >= 1, "correspondence_randomness must be >= 1, got " +
                                                std::to_string(o.correspondence_randomness));
  Require(o.similarity_threshold >= 0 && o.similarity_threshold < 1,
          "similarity_threshold must be in [0, 1), got " + std::to_string(o.similarity_threshold));
  Require(o.inlier_fraction >= 0 && o.inlier_fraction <= 1,
          "inlier_fraction must be in [0, 1], got " + std::to_string(o.inlier_fraction));
  Require(o.icp_iterations >= 0, "icp_iterations must be >= 0");
  Require(o.time_budget_ms >= 0, "time_budget_ms must be >= 0");
  Require(o.threads >= 0, "threads must be >= 0 (0 = all)");
}

Scales Resolve(const FpfhOptions& o, double diameter) {
  Scales s{};
  s.voxel = o.voxel > 0 ? o.voxel : diameter / 40.0;
  s.normal_radius = o.normal_radius > 0 ? o.normal_radius : 2.0 * s.voxel;
  s.feature_radius = o.feature_radius > 0 ? o.feature_radius : 5.0 * s.voxel;
  s.min_sample_distance = o.min_sample_distance > 0 ? o.min_sample_distance : diameter / 10.0;
  s.max_correspondence = o.max_correspondence > 0 ? o.max_correspondence : 2.0 * s.voxel;
  s.icp_max_correspondence =
      o.icp_max_correspondence > 0 ? o.icp_max_correspondence : 2.0 * s.voxel;
  s.iterations = o.iterations > 0 ? o.iterations : (o.variant == FpfhVariant::kSacIa ? 1000 : 5000);
  return s;
}

// Finite points only, shifted by -centre in double before rounding to float.
CloudT::Ptr ToPcl(const Cloud& cloud, const Eigen::Vector3d& centre) {
  CloudT::Ptr out(new CloudT);
  out->reserve(cloud.size());
  for (const Point& p : cloud.points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3f q = (p.cast<double>() - centre).cast<float>();
    out->push_back(PointT(q.x(), q.y(), q.z()));
  }
  out->width = static_cast<uint32_t>(out->size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

Eigen::Vector3d FiniteCentroid(const Cloud& cloud, size_t* count) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (const Point& p : cloud.points)
    if (p.allFinite()) sum += p.cast<double>(), ++n;
  *count = n;
  return n ? Eigen::Vector3d(sum / double(n)) : sum;
}

using internal::Described;

// Normals face the cloud's centroid (the origin here): model and target agree on the sign
// whenever the target shows most of the object, and FPFH depends on that sign.
Described Describe(const CloudT::ConstPtr& cloud, const Scales& s, int threads) {
  return internal::Describe(cloud, s.voxel, s.normal_radius, s.feature_radius, threads);
}

// Scores a hypothesis the way the consensus does, so chunks of a time-budgeted run compare:
// SAC-IA's truncated squared error (lower is better) or, for prerejective, the mean squared
// inlier distance among hypotheses that reach the inlier fraction.
struct HypothesisScore {
  double truncated = 0.0;
  double inlier_fraction = 0.0;
  double inlier_mse = 0.0;
};

HypothesisScore ScoreHypothesis(const CloudT& source, const pcl::KdTreeFLANN<PointT>& target_tree,
                                const Eigen::Matrix4f& T, double max_distance) {
  const float thr2 = static_cast<float>(max_distance * max_distance);
  CloudT moved;
  pcl::transformPointCloud(source, moved, T);
  pcl::Indices idx(1);
  std::vector<float> d2(1);
  HypothesisScore s;
  size_t inliers = 0;
  for (const PointT& p : moved) {
    if (target_tree.nearestKSearch(p, 1, idx, d2) < 1) continue;
    s.truncated += d2[0] <= thr2 ? d2[0] / thr2 : 1.0;
    if (d2[0] <= thr2) ++inliers, s.inlier_mse += d2[0];
  }
  s.inlier_fraction = moved.empty() ? 0.0 : double(inliers) / double(moved.size());
  s.inlier_mse = inliers ? s.inlier_mse / double(inliers) : std::numeric_limits<double>::infinity();
  return s;
}

bool Better(FpfhVariant v, const HypothesisScore& a, const HypothesisScore& b) {
  if (v == FpfhVariant::kSacIa) return a.truncated < b.truncated;
  return a.inlier_mse < b.inlier_mse;
}

// The paper's target-centric fitness and the inlier statistics, with the pose in centred frames.
struct Fit {
  double fitness = std::numeric_limits<double>::infinity();
  double inlier_fraction = 0.0;
  double rmse = 0.0;
};

Fit TargetFitness(const CloudT& target, const pcl::KdTreeFLANN<PointT>& model_tree,
                  const Eigen::Matrix4f& T, double max_distance) {
  // Distances are rigid-invariant: map the target into the model frame instead of posing the model.
  CloudT back;
  pcl::transformPointCloud(target, back, Eigen::Matrix4f(T.inverse()));
  pcl::Indices idx(1);
  std::vector<float> d2(1);
  double sum = 0.0, inlier_sum = 0.0;
  size_t inliers = 0;
  const double thr2 = max_distance * max_distance;
  for (const PointT& p : back) {
    if (model_tree.nearestKSearch(p, 1, idx, d2) < 1) continue;
    sum += d2[0];
    if (d2[0] <= thr2) ++inliers, inlier_sum += d2[0];
  }
  Fit f;
  if (back.empty()) return f;
  f.fitness = sum / double(back.size());
  f.inlier_fraction = double(inliers) / double(back.size());
  f.rmse = inliers ? std::sqrt(inlier_sum / double(inliers)) : 0.0;
  return f;
}

void SeedPclRandom(uint64_t seed) {
  // Both consensus classes draw every random index from std::rand().
  std::srand(static_cast<unsigned>(seed ^ (seed >> 32)));
}

struct Consensus {
  bool found = false;
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  int iterations = 0;
  bool timed_out = false;
};

Consensus RunConsensus(const Described& model, const Described& target, const Scales& s,
                       const FpfhOptions& o, Clock::time_point start) {
  const int k = std::min<int>(o.correspondence_randomness, static_cast<int>(target.points->size()));
  const bool budgeted = o.time_budget_ms > 0;
  const int chunk = budgeted ? (o.variant == FpfhVariant::kSacIa ? 25 : 500) : s.iterations;

  pcl::KdTreeFLANN<PointT> target_tree;
  if (budgeted) target_tree.setInputCloud(target.points);

  pcl::SampleConsensusInitialAlignment<PointT, PointT, pcl::FPFHSignature33> sac;
  pcl::SampleConsensusPrerejective<PointT, PointT, pcl::FPFHSignature33> pre;
  // A hair over the correspondence distance, so that float rounding cannot drop a point on it.
  const auto search =
      std::make_shared<internal::BoundedNearestSearch>(s.max_correspondence * (1 + 1e-5));
  if (o.variant == FpfhVariant::kSacIa) {
    sac.setSearchMethodTarget(search);
    sac.setInputSource(model.points);
    sac.setSourceFeatures(model.features);
    sac.setInputTarget(target.points);
    sac.setTargetFeatures(target.features);
    sac.setMinSampleDistance(static_cast<float>(s.min_sample_distance));
    // SAC-IA compares squared distances with this threshold (known-traps.md).
    sac.setMaxCorrespondenceDistance(s.max_correspondence * s.max_correspondence);
    sac.setNumberOfSamples(o.samples);
    sac.setCorrespondenceRandomness(k);
  } else {
    pre.setSearchMethodTarget(search);
    pre.setInputSource(model.points);
    pre.setSourceFeatures(model.features);
    pre.setInputTarget(target.points);
    pre.setTargetFeatures(target.features);
    pre.setMaxCorrespondenceDistance(s.max_correspondence);  // squared inside getFitness
    pre.setNumberOfSamples(o.samples);
    pre.setCorrespondenceRandomness(k);
    pre.setSimilarityThreshold(static_cast<float>(o.similarity_threshold));
    pre.setInlierFraction(static_cast<float>(o.inlier_fraction));
  }

  SeedPclRandom(o.seed);
  Consensus best;
  HypothesisScore best_score;
  CloudT aligned;
  while (best.iterations < s.iterations) {
    const int n = std::min(chunk, s.iterations - best.iterations);
    bool converged = false;
    Eigen::Matrix4f T;
    if (o.variant == FpfhVariant::kSacIa) {
      sac.setMaximumIterations(n);
      sac.align(aligned);
      converged = sac.hasConverged();
      T = sac.getFinalTransformation();
    } else {
      pre.setMaximumIterations(n);
      pre.align(aligned);
      // Without a hypothesis reaching the inlier fraction PCL returns the guess: not a result.
      converged = pre.hasConverged();
      T = pre.getFinalTransformation();
    }
    best.iterations += n;
    if (converged) {
      if (!budgeted) {
        best.found = true;
        best.T = T;
      } else {
        const HypothesisScore score =
            ScoreHypothesis(*model.points, target_tree, T, s.max_correspondence);
        if (!best.found || Better(o.variant, score, best_score)) {
          best.found = true;
          best.T = T;
          best_score = score;
        }
      }
    }
    if (budgeted && best.iterations < s.iterations && MsSince(start) >= o.time_budget_ms) {
      best.timed_out = true;
      break;
    }
  }
  return best;
}

Pose ToFilePose(const Eigen::Matrix4f& T, const Eigen::Vector3d& model_centre,
                const Eigen::Vector3d& target_centre) {
  // q - ct = R (p - cm) + tc  =>  q = R p + (ct + tc - R cm)
  Pose p;
  // PCL's float rotation is orthonormal to ~1e-7 only; re-normalise it in double.
  p.R = Eigen::Quaterniond(Eigen::Matrix3d(T.block<3, 3>(0, 0).cast<double>()))
            .normalized()
            .toRotationMatrix();
  const Eigen::Vector3d tc = T.block<3, 1>(0, 3).cast<double>();
  p.t = target_centre + tc - p.R * model_centre;
  return p;
}

std::string CountMessage(const char* which, size_t finite, size_t keypoints, const Scales& s) {
  std::ostringstream m;
  m << "fpfh: the " << which << " cloud has " << finite << " finite points and " << keypoints
    << " keypoints with features at voxel " << s.voxel
    << " m; expected at least 3 finite points and enough keypoints for the samples. Hint: check "
       "that the cloud is in metres, or set a smaller voxel";
  return m.str();
}

}  // namespace

FpfhVariant ParseFpfhVariant(const std::string& name) {
  if (name == "sac-ia") return FpfhVariant::kSacIa;
  if (name == "prerejective") return FpfhVariant::kPrerejective;
  Fail(ExitCode::kUsage, "fpfh variant: expected sac-ia or prerejective, got '" + name + "'");
}

std::string FpfhVariantName(FpfhVariant variant) {
  return variant == FpfhVariant::kSacIa ? "sac-ia" : "prerejective";
}

FpfhResult AlignFpfh(const Cloud& model, const Cloud& target, const FpfhOptions& options) {
  const Clock::time_point start = Clock::now();
  Validate(options);
  size_t model_finite = 0, target_finite = 0;
  const Eigen::Vector3d model_centre = FiniteCentroid(model, &model_finite);
  const Eigen::Vector3d target_centre = FiniteCentroid(target, &target_finite);
  const CloudT::Ptr model_pcl = ToPcl(model, model_centre);
  const CloudT::Ptr target_pcl = ToPcl(target, target_centre);

  std::vector<Point> model_points;
  model_points.reserve(model_pcl->size());
  for (const PointT& p : *model_pcl) model_points.emplace_back(p.x, p.y, p.z);
  const double diameter = Diameter(model_points);
  const Scales s = Resolve(options, diameter > 0 ? diameter : 1.0);
  if (model_finite < 3 || diameter <= 0)
    Fail(ExitCode::kDataErr, CountMessage("model", model_finite, 0, s));
  if (target_finite < 3) Fail(ExitCode::kDataErr, CountMessage("target", target_finite, 0, s));

  FpfhResult r;
  const Described m = Describe(model_pcl, s, options.threads);
  const Described t = Describe(target_pcl, s, options.threads);
  r.model_keypoints = m.points->size();
  r.target_keypoints = t.points->size();
  const size_t need = static_cast<size_t>(options.samples);
  if (r.model_keypoints < need)
    Fail(ExitCode::kDataErr, CountMessage("model", model_finite, r.model_keypoints, s));
  if (r.target_keypoints < need)
    Fail(ExitCode::kDataErr, CountMessage("target", target_finite, r.target_keypoints, s));
  r.timing_ms.features = MsSince(start);

  const Clock::time_point consensus_start = Clock::now();
  const Consensus c = RunConsensus(m, t, s, options, start);
  r.timing_ms.consensus = MsSince(consensus_start);
  r.iterations_run = c.iterations;
  r.timed_out = c.timed_out;
  if (!c.found) {
    r.timing_ms.total = MsSince(start);
    return r;
  }

  pcl::KdTreeFLANN<PointT> model_tree;
  model_tree.setInputCloud(model_pcl);
  // ICP's correspondences beyond its distance are dropped, so the bounded search serves it too.
  const auto model_search =
      std::make_shared<internal::BoundedNearestSearch>(s.icp_max_correspondence * (1 + 1e-5));
  model_search->setInputCloud(model_pcl);
  Eigen::Matrix4f best_T = c.T;
  Fit best_fit = TargetFitness(*target_pcl, model_tree, c.T, s.max_correspondence);

  if (options.icp_iterations > 0) {
    const Clock::time_point icp_start = Clock::now();
    // ICP runs target -> model, the direction of the paper's fitness: every target point of a
    // partial scan has a counterpart on the model, while model points hidden in the scan would
    // pull a model -> target ICP towards the scan's border.
    pcl::IterativeClosestPoint<PointT, PointT> icp;
    icp.setInputSource(t.points);
    icp.setInputTarget(model_pcl);
    icp.setSearchMethodTarget(model_search, true);
    icp.setMaxCorrespondenceDistance(s.icp_max_correspondence);
    icp.setMaximumIterations(options.icp_iterations);
    icp.setTransformationEpsilon(1e-10);
    icp.setEuclideanFitnessEpsilon(1e-12);
    CloudT aligned;
    icp.align(aligned, Eigen::Matrix4f(c.T.inverse()));
    if (icp.hasConverged()) {
      const Eigen::Matrix4f T = icp.getFinalTransformation().inverse();
      const Fit fit = TargetFitness(*target_pcl, model_tree, T, s.max_correspondence);
      // Keep ICP only when the fitness on all target points agrees that it helped.
      if (fit.fitness <= best_fit.fitness) best_T = T, best_fit = fit, r.icp_used = true;
    }
    r.timing_ms.icp = MsSince(icp_start);
  }

  r.found = true;
  r.pose = ToFilePose(best_T, model_centre, target_centre);
  r.fitness = best_fit.fitness;
  r.inlier_fraction = best_fit.inlier_fraction;
  r.rmse = best_fit.rmse;
  r.timing_ms.total = MsSince(start);
  return r;
}

std::vector<FpfhCandidate> RecognizeFpfh(const std::vector<NamedCloud>& models, const Cloud& target,
                                         const FpfhOptions& options) {
  if (models.empty())
    Fail(ExitCode::kUsage, "fpfh recognition: no models given; expected at least one");
  const Clock::time_point start = Clock::now();
  std::vector<FpfhCandidate> out;
  out.reserve(models.size());
  for (size_t i = 0; i < models.size(); ++i) {
    FpfhOptions o = options;
    if (options.time_budget_ms > 0) {
      const double left = std::max(0.0, options.time_budget_ms - MsSince(start));
      // Never 0 (which means "no budget"): an exhausted budget still allows one chunk.
      o.time_budget_ms = std::max(1e-3, left / double(models.size() - i));
    }
    out.push_back({models[i].name, i, AlignFpfh(models[i].cloud, target, o)});
  }
  std::stable_sort(out.begin(), out.end(), [](const FpfhCandidate& a, const FpfhCandidate& b) {
    if (a.result.found != b.result.found) return a.result.found;
    return a.result.fitness < b.result.fitness;
  });
  return out;
}

}  // namespace evorec::baseline
