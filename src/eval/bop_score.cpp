// BOP's scoring of one (truth, result) pair: the errors of every estimate against every
// same-object instance, then per threshold the toolkit's greedy matching (pose_matching.py):
// estimates by decreasing score, the top n per object (n = its valid instances in the image),
// each to the unmatched instance with the smallest error below the threshold.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>

#include "core/error.h"
#include "eval/bop_metrics.h"
#include "eval/eval.h"
#include "io/png_io.h"

namespace evorec::eval {
namespace {

struct PairErrors {
  double mssd = 0, mspd = std::nan("");
  std::vector<double> vsd;  // empty: not available
};

class BopScorer {
 public:
  BopScorer(const Truth& truth, const Result& result, const ModelMap& models)
      : truth_(truth), result_(result), models_(models) {
    if (!truth.camera) return;
    const TruthCamera& c = *truth.camera;
    K_ = {c.K(0, 0), c.K(1, 1), c.K(0, 2), c.K(1, 2), c.width, c.height};
    if (c.depth_image) {
      if (c.depth_image->width != c.width || c.depth_image->height != c.height)
        Fail(ExitCode::kDataErr, truth.path + ": the depth image's size is not the camera's");
      test_ = *c.depth_image;
      return;
    }
    if (c.depth.empty()) return;
    namespace fs = std::filesystem;
    const fs::path p(c.depth);
    const std::string path =
        p.is_absolute() ? c.depth : (fs::path(truth.path).parent_path() / p).string();
    const io::Image16 im = io::ReadPng16(path);
    if (im.width != c.width || im.height != c.height)
      Fail(ExitCode::kDataErr, path + ": the depth image is " + std::to_string(im.width) + "x" +
                                   std::to_string(im.height) + ", but " + truth.path +
                                   "'s camera is " + std::to_string(c.width) + "x" +
                                   std::to_string(c.height));
    test_.width = im.width;
    test_.height = im.height;
    for (uint16_t d : im.pixels) test_.depth.push_back(float(d * c.depth_scale / 1000.0));
  }

  bool HasMspd() const { return truth_.camera.has_value(); }
  bool HasVsd(const EvalModel& m) const { return !test_.depth.empty() && !m.mesh.faces.empty(); }

  const PairErrors& Errors(size_t di, size_t gi) {
    const auto key = std::make_pair(di, gi);
    const auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    const Detection& d = result_.detections[di];
    const TruthObject& g = truth_.objects[gi];
    const EvalModel& m = models_.at(g.model);
    PairErrors e;
    e.mssd = Mssd(d.pose, g.pose, m.bop_points, m.symmetries);
    if (!HasMspd()) return cache_.emplace(key, e).first->second;
    // MSPD and VSD see the poses from the camera (a generated target's is not the scene frame).
    const Pose& cam = truth_.camera->world_to_camera;
    const Pose est = cam * d.pose, gt = cam * g.pose;
    e.mspd = Mspd(est, gt, truth_.camera->K, m.bop_points, m.symmetries);
    if (HasVsd(m)) {
      std::vector<double> taus;
      for (double f : BopFractions()) taus.push_back(f * m.diameter);
      e.vsd = Vsd(test_, Rendered(est_depth_, di, est, m), Rendered(gt_depth_, gi, gt, m),
                  truth_.camera->K, kVsdDelta, taus);
    }
    return cache_.emplace(key, e).first->second;
  }

 private:
  const render::DepthImage& Rendered(std::map<size_t, render::DepthImage>& cache, size_t i,
                                     const Pose& pose, const EvalModel& m) {
    auto it = cache.find(i);
    if (it == cache.end()) it = cache.emplace(i, render::RenderDepth(m.mesh, pose, K_)).first;
    return it->second;
  }

  const Truth& truth_;
  const Result& result_;
  const ModelMap& models_;
  render::Intrinsics K_;
  render::DepthImage test_;
  std::map<size_t, render::DepthImage> est_depth_, gt_depth_;
  std::map<std::pair<size_t, size_t>, PairErrors> cache_;
};

// True positives of the greedy matching for one threshold; err(e, g) < th is a match.
template <typename ErrorOf>
size_t Matches(const std::vector<size_t>& ests, const std::vector<size_t>& gts, ErrorOf err) {
  std::set<size_t> taken;
  for (size_t e : ests) {
    std::optional<size_t> best;
    double best_err = 0;
    for (size_t g : gts) {
      if (taken.count(g)) continue;
      const auto x = err(e, g);  // (below the threshold, error)
      if (x.first && (!best || x.second < best_err)) best = g, best_err = x.second;
    }
    if (best) taken.insert(*best);
  }
  return taken.size();
}

}  // namespace

BopCounts& BopCounts::operator+=(const BopCounts& o) {
  targets += o.targets;
  for (size_t i = 0; i < mssd_tp.size(); ++i) mssd_tp[i] += o.mssd_tp[i];
  for (size_t i = 0; i < mspd_tp.size(); ++i) mspd_tp[i] += o.mspd_tp[i];
  for (size_t i = 0; i < vsd_tp.size(); ++i) vsd_tp[i] += o.vsd_tp[i];
  has_mspd = has_mspd && o.has_mspd;
  has_vsd = has_vsd && o.has_vsd;
  return *this;
}

void ScoreBop(const Truth& truth, const Result& result, const ModelMap& models,
              const EvalOptions& options, SceneEval* s) {
  BopScorer scorer(truth, result, models);
  BopCounts& c = s->bop;
  c.has_mspd = scorer.HasMspd();
  const std::vector<double> fractions = BopFractions();
  const std::vector<double> px = MspdThresholdsPx(truth.camera ? truth.camera->width : 640);
  std::set<std::string> names;
  for (const TruthObject& g : truth.objects) names.insert(g.model);
  for (const std::string& name : names) {
    const EvalModel& m = models.at(name);
    c.has_vsd = c.has_vsd && scorer.HasVsd(m);
    std::vector<size_t> gts, ests;
    for (size_t gi = 0; gi < truth.objects.size(); ++gi)
      if (truth.objects[gi].model == name &&
          truth.objects[gi].visible_fraction >= options.min_visible)
        gts.push_back(gi);
    for (size_t di = 0; di < result.detections.size(); ++di)
      if (result.detections[di].model == name) ests.push_back(di);
    std::stable_sort(ests.begin(), ests.end(), [&](size_t a, size_t b) {
      return result.detections[a].score > result.detections[b].score;
    });
    if (ests.size() > gts.size()) ests.resize(gts.size());
    c.targets += gts.size();
    for (size_t k = 0; k < fractions.size(); ++k) {
      const double th = fractions[k] * m.diameter;
      c.mssd_tp[k] += Matches(ests, gts, [&](size_t e, size_t g) {
        const double x = scorer.Errors(e, g).mssd;
        return std::make_pair(x < th, x);
      });
      if (c.has_mspd)
        c.mspd_tp[k] += Matches(ests, gts, [&](size_t e, size_t g) {
          const double x = scorer.Errors(e, g).mspd;
          return std::make_pair(x < px[k], x);
        });
      if (!scorer.HasVsd(m)) continue;
      for (size_t t = 0; t < fractions.size(); ++t)
        c.vsd_tp[t * 10 + k] += Matches(ests, gts, [&](size_t e, size_t g) {
          const double x = scorer.Errors(e, g).vsd[t];
          return std::make_pair(x < fractions[k], x);
        });
    }
  }
  for (ObjectEval& o : s->objects) {
    if (!o.detection || !o.correct_model) continue;
    const PairErrors& e = scorer.Errors(*o.detection, o.instance);
    o.mssd = e.mssd;
    if (c.has_mspd) o.mspd = e.mspd;
    o.vsd = e.vsd;
  }
}

nlohmann::ordered_json ArJson(const BopCounts& c) {
  auto mean_recall = [&](const std::vector<size_t>& tp) {
    double sum = 0;
    for (size_t x : tp) sum += c.targets ? double(x) / double(c.targets) : 0.0;
    return sum / double(tp.size());
  };
  nlohmann::ordered_json j;
  j["bop_targets"] = c.targets;
  const double mssd = mean_recall(c.mssd_tp), mspd = mean_recall(c.mspd_tp),
               vsd = mean_recall(c.vsd_tp);
  j["ar_vsd"] = c.has_vsd ? nlohmann::ordered_json(vsd) : nlohmann::ordered_json();
  j["ar_mssd"] = mssd;
  j["ar_mspd"] = c.has_mspd ? nlohmann::ordered_json(mspd) : nlohmann::ordered_json();
  j["ar"] = c.has_vsd && c.has_mspd ? nlohmann::ordered_json((vsd + mssd + mspd) / 3.0)
                                    : nlohmann::ordered_json();
  return j;
}

}  // namespace evorec::eval
