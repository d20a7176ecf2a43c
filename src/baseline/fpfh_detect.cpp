// FPFH + geometric consistency grouping through PCL, as a hypothesis generator for detect.
#include "baseline/fpfh_detect.h"

#include <pcl/console/print.h>
#include <pcl/correspondence.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/recognition/cg/geometric_consistency.h>
#include <pcl/recognition/impl/cg/geometric_consistency.hpp>

#include <algorithm>
#include <cstdlib>
#include <memory>

#include "baseline/pcl_features.h"
#include "core/error.h"
#include "core/interrupt.h"

namespace evorec::baseline {
namespace {

using internal::CloudT;
using internal::Described;
using internal::PointT;

CloudT::Ptr ToPcl(const std::vector<Point>& pts) {
  CloudT::Ptr out(new CloudT);
  out->reserve(pts.size());
  for (const Point& p : pts)
    if (p.allFinite()) out->push_back(PointT(p.x(), p.y(), p.z()));
  out->width = uint32_t(out->size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

struct ModelFeatures {
  Described d;
  pcl::KdTreeFLANN<pcl::FPFHSignature33> tree;
  bool usable = false;
};

struct State {
  FpfhDetectOptions o;
  double voxel = 0, normal_radius = 0, feature_radius = 0, gc_size = 0;
  std::vector<std::unique_ptr<ModelFeatures>> models;
};

}  // namespace

detect::HypothesisGenerator MakeFpfhGcGenerator(const FpfhDetectOptions& options) {
  if (!(options.voxel >= 0) || !(options.normal_radius >= 0) || !(options.feature_radius >= 0) ||
      !(options.gc_size >= 0))
    Fail(ExitCode::kUsage, "fpfh detect options: lengths must be >= 0 (0 = derived)");
  if (options.max_correspondences < 3 || options.gc_threshold < 3 || options.max_hypotheses < 1 ||
      options.threads < 0)
    Fail(ExitCode::kUsage, "fpfh detect options: max_correspondences >= 3, gc_threshold >= 3, "
                           "max_hypotheses >= 1, threads >= 0 expected");
  // GC's RANSAC reports every group too small to sample on stderr: not errors here.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  auto state = std::make_shared<State>();
  state->o = options;
  return [state](const detect::GeneratorInput& in) {
    State& st = *state;
    const FpfhDetectOptions& o = st.o;
    if (st.models.empty()) {
      std::vector<double> d = in.diameters;
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      const double median_d = d.empty() ? 0.1 : d[d.size() / 2];
      st.voxel = o.voxel > 0 ? o.voxel : std::max(median_d / 40.0, 1.5 * in.spacing);
      st.normal_radius = o.normal_radius > 0 ? o.normal_radius : 2.0 * st.voxel;
      st.feature_radius = o.feature_radius > 0 ? o.feature_radius : 5.0 * st.voxel;
      st.gc_size = o.gc_size > 0 ? o.gc_size : 2.0 * st.voxel;
      for (size_t k = 0; k < in.full.size(); ++k) {
        auto mf = std::make_unique<ModelFeatures>();
        const Cloud* c = in.full[k] && !in.full[k]->empty() ? in.full[k] : in.models[k];
        // Centred models: normals face the centroid, negated to point outwards like the
        // scene's, which face the sensor.
        mf->d = internal::Describe(ToPcl(c->points), st.voxel, st.normal_radius, st.feature_radius,
                                   o.threads, Eigen::Vector3f::Zero(), true);
        mf->usable = mf->d.points->size() >= 3;
        if (mf->usable) mf->tree.setInputCloud(mf->d.features);
        st.models.push_back(std::move(mf));
        // ~0.1 s per model on one core: an interrupt or the spent budget is honoured between
        // models, and a partial cache is not kept.
        if (Interrupted() || (in.over_budget && in.over_budget())) {
          st.models.clear();
          return std::vector<detect::PoseHypothesis>{};
        }
      }
    }
    std::vector<detect::PoseHypothesis> out;
    if (!in.rest || in.rest->size() < 3 || (in.over_budget && in.over_budget())) return out;
    // For whatever in PCL draws from std::rand. GC's RANSAC does not: PCL 1.13's
    // CorrespondenceRejectorSampleConsensus seeds its own mt19937 with 12345 on every call, so
    // the hypotheses are the same for any seed (`--seed 2` gives `--seed 1`'s JSON).
    std::srand(static_cast<unsigned>(o.seed + uint64_t(in.round)));
    const Described scene = internal::Describe(ToPcl(*in.rest), st.voxel, st.normal_radius,
                                               st.feature_radius, o.threads,
                                               in.viewpoint.cast<float>(), false);
    if (scene.points->size() < 3) return out;
    struct Scored {
      detect::PoseHypothesis h;
      size_t size;
    };
    std::vector<Scored> all;
    pcl::Indices idx(1);
    std::vector<float> d2(1);
    for (size_t k = 0; k < st.models.size(); ++k) {
      if (Interrupted() || (in.over_budget && in.over_budget())) return out;
      const ModelFeatures& mf = *st.models[k];
      if (!mf.usable) continue;
      pcl::CorrespondencesPtr corr(new pcl::Correspondences);
      for (size_t i = 0; i < scene.features->size(); ++i) {
        if (mf.tree.nearestKSearch((*scene.features)[i], 1, idx, d2) != 1) continue;
        corr->emplace_back(idx[0], int(i), d2[0]);
      }
      std::sort(corr->begin(), corr->end(),
                [](const pcl::Correspondence& a, const pcl::Correspondence& b) { return a.distance < b.distance; });
      if (corr->size() > size_t(o.max_correspondences)) corr->resize(size_t(o.max_correspondences));
      if (corr->size() < size_t(o.gc_threshold)) continue;
      pcl::GeometricConsistencyGrouping<PointT, PointT> gc;
      gc.setGCSize(st.gc_size);
      gc.setGCThreshold(o.gc_threshold);
      gc.setInputCloud(mf.d.points);
      gc.setSceneCloud(scene.points);
      gc.setModelSceneCorrespondences(corr);
      std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>> transforms;
      std::vector<pcl::Correspondences> groups;
      gc.recognize(transforms, groups);
      std::vector<Scored> mine;
      for (size_t g = 0; g < transforms.size() && g < groups.size(); ++g) {
        if (groups[g].size() < 3) continue;
        detect::PoseHypothesis h;
        h.model = int(k);
        const Eigen::Matrix3d R = transforms[g].block<3, 3>(0, 0).cast<double>();
        h.pose.R = Eigen::Quaterniond(R).normalized().toRotationMatrix();
        h.pose.t = transforms[g].block<3, 1>(0, 3).cast<double>();
        mine.push_back({h, groups[g].size()});
      }
      std::stable_sort(mine.begin(), mine.end(), [](const Scored& a, const Scored& b) { return a.size > b.size; });
      if (mine.size() > size_t(o.max_hypotheses)) mine.resize(size_t(o.max_hypotheses));
      all.insert(all.end(), mine.begin(), mine.end());
    }
    std::stable_sort(all.begin(), all.end(), [](const Scored& a, const Scored& b) { return a.size > b.size; });
    for (const Scored& s : all) out.push_back(s.h);
    return out;
  };
}

}  // namespace evorec::baseline
