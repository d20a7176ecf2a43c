// Experiment (not a test): recall and precision of the detector on seeded clutter scenes of
// 3-8 built-in objects, and its time; the swarms and the FPFH baseline on the same scenes.
// Usage: detect_experiment [scenes] [backend] [points] [min objects] [max objects]
// Environment: METHODS=pso,fpfh,both,oracle (default pso; both = swarms + FPFH, FPFH_*
// overrides its options), FIRST=scene index to start at, SCANS=i,j,... (only these), DIAG=1 (why each
// miss and false positive happened), SPLIT=odd|even (only odd / even scene indices: held-out
// halves for calibration), THREADS=n (refinement threads, default all cores), DUMP=1 (every
// detection in full precision), and the option overrides read below. PILES=DIR (a
// tools/scene/make_piles.sh folder): its scans instead (scene index = manifest row, seed 2 rows
// per pile), the models from DIR/models, MINVIS the visibility that makes an instance relevant.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <fstream>
#include <map>

#include "clutter_fixture.h"
#include "io/cloud_io.h"
#include "fitness/backend.h"
#ifdef EVOREC_HAVE_FPFH_DETECT
#include "baseline/fpfh_detect.h"
#endif

using namespace evorec;

namespace {

// Proposal recall per (sensor, visibility bin): instances with some refined hypothesis within
// 0.1 d of the truth (testing::ClosestHypothesis), whatever verification made of it.
struct Reach {
  int relevant = 0, reached = 0, found = 0;
  int tried = 0;  ///< reached, or a verified turn that lost to a worse-placed pose was within 0.1 d
};
const char* const kVisBins[] = {"< 0.3", "0.3-0.6", ">= 0.6"};
int VisBin(double v) { return v < 0.3 ? 0 : v < 0.6 ? 1 : 2; }

struct Totals {
  int relevant = 0, found = 0, dets = 0, fps = 0, ignored = 0, scenes = 0, reached = 0;
  std::map<std::pair<std::string, int>, Reach> reach;
  double total_ms = 0, max_ms = 0, cpu_ms = 0, max_cpu_ms = 0, generator_cpu_ms = 0, compete_cpu_ms = 0;
};

double Env(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

// The hypothesis of the truth's model closest to the truth pose (ADD(-S) / d), among the
// detections and every rejected hypothesis.
void DiagnoseMiss(const io::ModelDatabase& db, const detect::testing::TruthObject& o,
                  const detect::DetectResult& r) {
  const io::Model& m = *db.Find(o.model);
  const detect::Detection* best = nullptr;
  double best_e = 1e9;
  for (const auto* list : {&r.detections, &r.rejected})
    for (const auto& d : *list) {
      if (d.model != o.model || d.rejected == "turn") continue;  // as before the lost turns were kept
      const double e = detect::testing::PoseError(m, d.pose, o.pose) / m.diameter;
      if (e < best_e) best_e = e, best = &d;
    }
  if (!best) {
    std::printf("     diag miss %s vis %.2f: no hypothesis of this model at all\n", o.model.c_str(), o.visible_fraction);
    return;
  }
  {
    // The closest hypothesis relative to the truth, in the model frame at its centroid.
    const Pose rel = o.pose.Inverse() * best->pose;
    const Eigen::AngleAxisd aa(rel.R);
    const Eigen::Vector3d dc = rel * m.centroid - m.centroid;
    std::printf("     diag rel: turn %.1f deg about (%.2f %.2f %.2f), centroid shift (%.3f %.3f %.3f) model frame\n",
                aa.angle() * 180 / M_PI, aa.axis().x(), aa.axis().y(), aa.axis().z(), dc.x(), dc.y(), dc.z());
  }
  std::printf("     diag miss %s vis %.2f: closest hypothesis err/d %.3f (%s) score %.3f inl %.3f clutter %.3f "
              "inliers %zu free %zu explained %zu round %d\n",
              o.model.c_str(), o.visible_fraction, best_e, best->rejected.empty() ? "accepted" : best->rejected.c_str(),
              best->score, best->inlier_fraction, best->clutter_fraction, best->inliers, best->free_space,
              best->scene_points.size(), best->round);
}

void DiagnoseFalse(const io::ModelDatabase& db, const std::vector<detect::testing::TruthObject>& truth,
                   const detect::Detection& d) {
  const io::Model& m = *db.Find(d.model);
  const Eigen::Vector3d c = d.pose * m.centroid;
  std::string near = "nothing";
  double nd = 1e9;
  for (const auto& o : truth) {
    const io::Model& om = *db.Find(o.model);
    const double dist = (o.pose * om.centroid - c).norm();
    if (dist < nd) {
      nd = dist;
      std::ostringstream s;
      s << o.model << " (vis " << o.visible_fraction << ", centroid " << dist << " m away";
      if (o.model == d.model) s << ", err/d " << detect::testing::PoseError(m, d.pose, o.pose) / m.diameter;
      s << ")";
      near = s.str();
    }
  }
  std::printf("     diag false %s score %.3f inl %.3f clutter %.3f inliers %zu free %zu explained %zu round %d, nearest truth %s\n",
              d.model.c_str(), d.score, d.inlier_fraction, d.clutter_fraction, d.inliers, d.free_space,
              d.scene_points.size(), d.round, near.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const int scenes = argc > 1 ? std::atoi(argv[1]) : 10;
  const std::string backend_name = argc > 2 ? argv[2] : "cpu";
  const size_t points = argc > 3 ? size_t(std::atol(argv[3])) : 4000;
  const int min_objects = argc > 4 ? std::atoi(argv[4]) : 3;
  const int max_objects = argc > 5 ? std::atoi(argv[5]) : 8;
  std::vector<std::string> methods;
  {
    std::stringstream in(std::getenv("METHODS") ? std::getenv("METHODS") : "pso");
    for (std::string m; std::getline(in, m, ',');) methods.push_back(m);
  }
  const std::string split = std::getenv("SPLIT") ? std::getenv("SPLIT") : "";
  const bool diag = std::getenv("DIAG") != nullptr;
  fitness::BackendOptions bo;
  bo.kind = backend_name == "cuda" ? fitness::BackendKind::kCuda
            : backend_name == "opencl" ? fitness::BackendKind::kOpenCL
            : backend_name == "auto" ? fitness::BackendKind::kAuto : fitness::BackendKind::kCpu;
  const char* piles = std::getenv("PILES");
  std::vector<std::string> scans;  // "cloud,truth" relative to PILES
  std::vector<std::string> sensors;  // of each scan
  if (piles) {
    std::ifstream in(std::string(piles) + "/manifest.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
      if (f.size() >= 6) scans.push_back(f[4] + "," + f[5]), sensors.push_back(f[1]);
    }
  }
  const io::ModelDatabase pile_db =
      piles ? io::LoadModelDatabase(std::string(piles) + "/models") : io::ModelDatabase();
  const auto& db = piles ? pile_db : detect::testing::BuiltinDatabase();
  const auto models = detect::testing::SceneModels();
  std::vector<Totals> totals(methods.size());
  const int first = std::getenv("FIRST") ? std::atoi(std::getenv("FIRST")) : 0;
  std::vector<int> only;  // SCANS=i,j,...: just these scene indices (in FIRST's range)
  if (const char* list = std::getenv("SCANS")) {
    std::stringstream in(list);
    for (std::string x; std::getline(in, x, ',');) only.push_back(std::atoi(x.c_str()));
  }
  for (int s = first; s < first + scenes; ++s) {
    if (!only.empty() && std::find(only.begin(), only.end(), s) == only.end()) continue;
    const int key = piles ? s / 2 + 1 : s;  // piles: split by seed (two scans per pile)
    if ((split == "odd" && key % 2 == 0) || (split == "even" && key % 2 == 1)) continue;
    scene::ClutterOptions co;
    co.seed = uint64_t(1000 + s);
    co.objects = size_t(min_objects + s % (max_objects - min_objects + 1));
    co.points = points;
    co.plane = true;
    co.noise = 0.001;
    scene::Scene sc;
    size_t image_width = 0, image_height = 0;  // an organized scan's grid
    if (piles) {
      if (size_t(s) >= scans.size()) break;
      const std::string cloud = scans[size_t(s)].substr(0, scans[size_t(s)].find(','));
      const std::string gt = scans[size_t(s)].substr(cloud.size() + 1);
      io::FileInfo info;
      sc.cloud = io::ReadCloud(std::string(piles) + "/" + cloud, &info);
      if (detect::IsImageGrid(info.width, info.height, sc.cloud.size()))
        image_width = info.width, image_height = info.height;
      std::ifstream tin(std::string(piles) + "/" + gt);
      sc.truth = nlohmann::ordered_json::parse(tin);
      co.objects = sc.truth["objects"].size();
    } else {
      sc = scene::MakeClutter(models, co);
    }
    const auto truth = detect::testing::TruthObjects(sc.truth);
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      const std::string& method = methods[mi];
      auto backend = fitness::CreateBackend(bo);
      detect::DetectOptions o;
      o.scene.remove_plane = true;
      o.scene.image_width = image_width, o.scene.image_height = image_height;
      // DEPTHFILTER=0: neither depth-camera filter (on by default; FLYING, SMOOTH: each)
      if (std::getenv("DEPTHFILTER")) {
        const bool on = std::atoi(std::getenv("DEPTHFILTER")) != 0;
        o.scene.flying_pixel_angle = on ? detect::SceneOptions::kFlyingPixelAngle : 0.0;
        o.scene.depth_smoothing = on ? detect::SceneOptions::kDepthSmoothing : 0;
      }
      o.scene.flying_pixel_angle = Env("FLYING", o.scene.flying_pixel_angle);
      if (std::getenv("SMOOTH")) o.scene.depth_smoothing = std::atoi(std::getenv("SMOOTH"));
      o.scene.depth_smoothing_tolerance = Env("SMOOTHTOL", o.scene.depth_smoothing_tolerance);
      o.seed = 1;
      o.keep_rejected = true;  // the proposal recall looks at every refined hypothesis
      if (std::getenv("POP")) o.propose.search.population = std::atoi(std::getenv("POP"));
      if (std::getenv("GEN")) o.propose.search.generations = std::atoi(std::getenv("GEN"));
      if (std::getenv("SWARMS")) o.propose.swarms_per_seed = std::atoi(std::getenv("SWARMS"));
      if (std::getenv("SEARCHPTS")) o.models.search_points = size_t(std::atoi(std::getenv("SEARCHPTS")));
      o.verify.clutter_weight = Env("CLUTTERW", o.verify.clutter_weight);
      o.verify.min_score = Env("MINSCORE", o.verify.min_score);
      o.verify.max_clutter_fraction = Env("MAXCLUTTER", o.verify.max_clutter_fraction);
      o.verify.min_inlier_fraction = Env("MININL", o.verify.min_inlier_fraction);
      o.propose.search_tau_factor = Env("STAU", o.propose.search_tau_factor);
      o.select.max_overlap = Env("OVERLAP", o.select.max_overlap);
      o.verify.segment_angle = Env("SEGANGLE", o.verify.segment_angle);
      o.verify.max_incidence = Env("INCIDENCE", o.verify.max_incidence);
      o.verify.continuation_angle = Env("CONTANGLE", o.verify.continuation_angle);
      o.verify.unobserved_incidence = Env("UNOBS", o.verify.unobserved_incidence);
      o.verify.continuation_tol_tau = Env("CONTTOL", o.verify.continuation_tol_tau);
      o.verify.veil_incidence = Env("VEIL", o.verify.veil_incidence);
      o.verify.continuation_radius_tau = Env("CONTRADIUS", o.verify.continuation_radius_tau);
      o.verify.continuation_step_tol_tau = Env("CONTSTEPTOL", o.verify.continuation_step_tol_tau);
      if (std::getenv("ROUNDS")) o.select.max_rounds = std::atoi(std::getenv("ROUNDS"));
      if (std::getenv("SPINK")) o.refine.spin_candidates = std::atoi(std::getenv("SPINK"));
      if (std::getenv("SPIN")) o.refine.spin_steps = std::atoi(std::getenv("SPIN"));
      if (std::getenv("AXES")) o.propose.axis_proposals = std::atoi(std::getenv("AXES")) != 0;
      if (std::getenv("SLIDE")) o.refine.slide_steps = std::atoi(std::getenv("SLIDE"));
      o.refine.spin_margin = Env("SPINM", o.refine.spin_margin);
      o.refine.wide_spin_score = Env("WIDESCORE", o.refine.wide_spin_score);
      if (std::getenv("WIDEK")) o.refine.wide_spin_candidates = std::atoi(std::getenv("WIDEK"));
      if (std::getenv("SEENK")) o.refine.seen_turn_candidates = std::atoi(std::getenv("SEENK"));
      o.refine.seen_turn_score = Env("SEENSCORE", o.refine.seen_turn_score);
      if (std::getenv("PASSES")) o.refine.turn_passes = std::atoi(std::getenv("PASSES"));
      if (std::getenv("SYMTURN")) o.refine.symmetry_turns = std::atoi(std::getenv("SYMTURN")) != 0;
      if (std::getenv("SCREEN")) o.refine.screen_score = std::atof(std::getenv("SCREEN"));
      if (std::getenv("DEDUPE")) o.refine.dedupe_refined = std::atoi(std::getenv("DEDUPE")) != 0;
      if (std::getenv("POLISH")) o.refine.polish = std::atoi(std::getenv("POLISH")) != 0;
      if (std::getenv("STAG")) o.propose.search.stagnation_generations = std::atoi(std::getenv("STAG"));
      if (std::getenv("METHOD")) o.propose.search.method = optim::ParseMethod(std::getenv("METHOD"));
      if (std::getenv("THREADS")) o.threads = std::atoi(std::getenv("THREADS"));
      if (std::getenv("COMPETE")) o.compete.enabled = std::atoi(std::getenv("COMPETE")) != 0;
      if (std::getenv("COMPETE_SWARMS")) o.compete.swarms = std::atoi(std::getenv("COMPETE_SWARMS"));
      o.compete.generator_reach = Env("COMPETE_REACH", o.compete.generator_reach);
      if (std::getenv("COMPETE_GEN")) o.compete.generator = std::atoi(std::getenv("COMPETE_GEN")) != 0;
      if (method == "oracle") {
        // The truth poses as the only hypotheses: what verification makes of the right answer.
        o.propose.generator = [&truth, &db](const detect::GeneratorInput& in) {
          std::vector<detect::PoseHypothesis> out;
          if (in.round > 0) return out;
          for (const auto& to : truth) {
            const int k = int(db.Find(to.model) - db.models.data());
            detect::PoseHypothesis h;
            h.model = k;
            // centred model -> working frame: p_w = R (q + c) + t - offset.
            h.pose.R = to.pose.R;
            h.pose.t = to.pose.R * in.centroids[size_t(k)] + to.pose.t - in.offset;
            out.push_back(h);
          }
          return out;
        };
      }
      if (method == "fpfh" || method == "both") {
#ifdef EVOREC_HAVE_FPFH_DETECT
        baseline::FpfhDetectOptions fo;
        fo.voxel = Env("FPFH_VOXEL", fo.voxel);
        fo.feature_radius = Env("FPFH_FEATURE", fo.feature_radius);
        fo.gc_size = Env("FPFH_GCSIZE", fo.gc_size);
        if (std::getenv("FPFH_HYP")) fo.max_hypotheses = std::atoi(std::getenv("FPFH_HYP"));
        if (std::getenv("FPFH_CORR")) fo.max_correspondences = std::atoi(std::getenv("FPFH_CORR"));
        if (std::getenv("FPFH_GC")) fo.gc_threshold = std::atoi(std::getenv("FPFH_GC"));
        o.propose.generator = baseline::MakeFpfhGcGenerator(fo);
        o.propose.generator_name = "fpfh-gc";
        if (method == "both") o.propose.generator_mode = detect::GeneratorMode::kUnion;
#else
        std::fprintf(stderr, "fpfh: this build has no PCL baseline\n");
        return 1;
#endif
      }
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      const detect::DetectResult r = detect::Detect(db, sc.cloud, o, *backend);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const double cpu_ms = 1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC;
      const auto t = detect::testing::Evaluate(db, truth, r.detections, Env("MINVIS", 0.4));
      Totals& T = totals[mi];
      T.cpu_ms += cpu_ms, T.max_cpu_ms = std::max(T.max_cpu_ms, cpu_ms);
      ++T.scenes, T.total_ms += ms, T.max_ms = std::max(T.max_ms, ms);
      T.relevant += t.relevant, T.found += t.found, T.dets += t.detections, T.fps += t.false_positives,
          T.ignored += t.ignored;
      T.generator_cpu_ms += r.timing.generator_cpu;
      T.compete_cpu_ms += r.timing.compete_cpu;
      int reached = 0;
      {
        const std::string sensor = piles ? sensors[size_t(s)] : "clutter";
        for (const auto& to : truth) {
          if (to.visible_fraction < Env("MINVIS", 0.4)) continue;
          Reach& b = T.reach[{sensor, VisBin(to.visible_fraction)}];
          ++b.relevant;
          const bool hit = detect::testing::ClosestHypothesis(db, to, r) < 0.1;
          b.reached += hit, reached += hit;
          b.tried += hit || detect::testing::ClosestHypothesis(db, to, r, true) < 0.1;
          const io::Model& m = *db.Find(to.model);
          for (const auto& d : r.detections)
            if (d.model == to.model && detect::testing::PoseError(m, d.pose, to.pose) < 0.1 * m.diameter) {
              ++b.found;
              break;
            }
        }
        T.reached += reached;
      }
      std::printf("scene %d [%s]: %zu objects, %zu points, relevant %d found %d, detections %d, FP %d, reached %d, %.0f ms (cpu %.0f ms) "
                  "(prepare %.0f search %.0f refine %.0f, refine cpu %.0f, generator cpu %.0f, compete cpu %.0f, %d swarms, %d rounds, %zu flying pixels dropped) on %s\n",
                  s, method.c_str(), co.objects, sc.cloud.size(), t.relevant, t.found, t.detections,
                  t.false_positives, reached, ms, cpu_ms, r.timing.prepare, r.timing.search, r.timing.refine, r.timing.refine_cpu,
                  r.timing.generator_cpu, r.timing.compete_cpu, r.swarms, r.rounds, r.dropped_flying,
                  backend->name().c_str());
      if (std::getenv("VERBOSE")) {
        for (const auto& to : truth) {
          const Eigen::Vector3d c = to.pose * db.Find(to.model)->centroid;
          std::printf("   truth %s visible %.2f centroid %.3f %.3f %.3f\n", to.model.c_str(), to.visible_fraction, c.x(), c.y(), c.z());
        }
        for (const auto& d : r.detections) {
          double best = 1e9;
          for (const auto& to : truth)
            if (to.model == d.model)
              best = std::min(best, detect::testing::PoseError(*db.Find(to.model), d.pose, to.pose) / db.Find(to.model)->diameter);
          std::printf("   det %s score %.3f clutter %.3f inl %.3f err/d %.3f\n", d.model.c_str(), d.score,
                      d.clutter_fraction, d.inlier_fraction, best);
        }
      }
      if (std::getenv("DUMP")) {
        // Every detection in full precision (THREADS=1 vs THREADS=n must print the same).
        for (const auto& d : r.detections) {
          std::printf("   dump %s score %.17g inl %zu expl %zu R", d.model.c_str(), d.score, d.inliers, d.scene_points.size());
          for (int k = 0; k < 9; ++k) std::printf(" %.17g", d.pose.R(k / 3, k % 3));
          std::printf(" t %.17g %.17g %.17g\n", d.pose.t.x(), d.pose.t.y(), d.pose.t.z());
        }
      }
      for (const auto& m : t.misses) std::printf("   miss %s\n", m.c_str());
      for (const auto& f : t.false_alarms) std::printf("   false %s\n", f.c_str());
      if (diag) {
        // Re-derive which truth objects were missed and which detections were false.
        std::vector<bool> used(r.detections.size(), false);
        for (const auto& to : truth) {
          bool hit = false;
          const io::Model& m = *db.Find(to.model);
          for (size_t i = 0; i < r.detections.size(); ++i)
            if (!used[i] && r.detections[i].model == to.model &&
                detect::testing::PoseError(m, r.detections[i].pose, to.pose) < 0.1 * m.diameter)
              used[i] = hit = true;
          if (!hit && to.visible_fraction >= Env("MINVIS", 0.4)) DiagnoseMiss(db, to, r);
        }
        for (size_t i = 0; i < r.detections.size(); ++i)
          if (!used[i]) DiagnoseFalse(db, truth, r.detections[i]);
      }
      std::fflush(stdout);
    }
  }
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    const Totals& T = totals[mi];
    const int counted = T.dets - T.ignored;
    std::printf("TOTAL [%s] %d scenes: recall %.3f (%d/%d) precision %.3f (%d/%d; %d wrong-pose detections of "
                "instances under 40%% visible not counted; strict %.3f) mean time %.0f ms, max %.0f ms; process CPU time mean %.0f ms, max %.0f ms; "
                "generator CPU mean %.0f ms, compete CPU mean %.0f ms\n",
                methods[mi].c_str(), T.scenes, T.relevant ? double(T.found) / T.relevant : 1.0, T.found, T.relevant,
                counted ? double(counted - T.fps) / counted : 1.0, counted - T.fps, counted, T.ignored,
                T.dets ? double(T.dets - T.fps - T.ignored) / T.dets : 1.0, T.total_ms / std::max(1, T.scenes), T.max_ms,
                T.cpu_ms / std::max(1, T.scenes), T.max_cpu_ms, T.generator_cpu_ms / std::max(1, T.scenes),
                T.compete_cpu_ms / std::max(1, T.scenes));
    std::printf("PROPOSAL RECALL [%s]: %d/%d (%.1f %%) of the relevant instances have a refined hypothesis within "
                "0.1 d (found %d)\n", methods[mi].c_str(), T.reached, T.relevant,
                T.relevant ? 100.0 * T.reached / T.relevant : 0.0, T.found);
    for (const auto& [key, b] : T.reach)
      std::printf("  reach [%s] %-12s visible %-7s: reached %3d/%3d (%5.1f %%), found %3d (%5.1f %%); "
                  "with the turns that lost %3d\n",
                  methods[mi].c_str(), key.first.c_str(), kVisBins[key.second], b.reached, b.relevant,
                  100.0 * b.reached / std::max(1, b.relevant), b.found, 100.0 * b.found / std::max(1, b.relevant),
                  b.tried);
  }
  return 0;
}
