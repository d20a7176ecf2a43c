// Experiment (not a test): recall and precision of the detector on seeded clutter scenes of
// 3-8 built-in objects, and its time. Usage: detect_experiment [scenes] [backend] [points]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "clutter_fixture.h"
#include "fitness/backend.h"

using namespace evorec;

int main(int argc, char** argv) {
  const int scenes = argc > 1 ? std::atoi(argv[1]) : 10;
  const std::string backend_name = argc > 2 ? argv[2] : "cpu";
  const size_t points = argc > 3 ? size_t(std::atol(argv[3])) : 4000;
  const int min_objects = argc > 4 ? std::atoi(argv[4]) : 3;
  const int max_objects = argc > 5 ? std::atoi(argv[5]) : 8;
  fitness::BackendOptions bo;
  bo.kind = backend_name == "cuda" ? fitness::BackendKind::kCuda
            : backend_name == "opencl" ? fitness::BackendKind::kOpenCL
            : backend_name == "auto" ? fitness::BackendKind::kAuto : fitness::BackendKind::kCpu;
  const auto& db = detect::testing::BuiltinDatabase();
  const auto models = detect::testing::SceneModels();
  int relevant = 0, found = 0, dets = 0, fps = 0, ignored = 0;
  double total_ms = 0;
  const int first = std::getenv("FIRST") ? std::atoi(std::getenv("FIRST")) : 0;
  for (int s = first; s < first + scenes; ++s) {
    scene::ClutterOptions co;
    co.seed = uint64_t(1000 + s);
    co.objects = size_t(min_objects + s % (max_objects - min_objects + 1));
    co.points = points;
    co.plane = true;
    co.noise = 0.001;
    const scene::Scene sc = scene::MakeClutter(models, co);
    auto backend = fitness::CreateBackend(bo);
    detect::DetectOptions o;
    o.remove_plane = true;
    o.seed = 1;
    if (std::getenv("POP")) o.search.population = std::atoi(std::getenv("POP"));
    if (std::getenv("GEN")) o.search.generations = std::atoi(std::getenv("GEN"));
    if (std::getenv("SWARMS")) o.swarms_per_seed = std::atoi(std::getenv("SWARMS"));
    if (std::getenv("SEARCHPTS")) o.search_points = size_t(std::atoi(std::getenv("SEARCHPTS")));
    if (std::getenv("CLUTTERW")) o.clutter_weight = std::atof(std::getenv("CLUTTERW"));
    if (std::getenv("MINSCORE")) o.min_score = std::atof(std::getenv("MINSCORE"));
    if (std::getenv("STAU")) o.search_tau_factor = std::atof(std::getenv("STAU"));
    if (std::getenv("STAG")) o.search.stagnation_generations = std::atoi(std::getenv("STAG"));
    if (std::getenv("METHOD")) o.search.method = optim::ParseMethod(std::getenv("METHOD"));
    const auto t0 = std::chrono::steady_clock::now();
    const detect::DetectResult r = detect::Detect(db, sc.cloud, o, *backend);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    total_ms += ms;
    const auto t = detect::testing::Evaluate(db, detect::testing::TruthObjects(sc.truth), r.detections);
    relevant += t.relevant, found += t.found, dets += t.detections, fps += t.false_positives, ignored += t.ignored;
    std::printf("scene %d: %zu objects, %zu points, relevant %d found %d, detections %d, FP %d, %.0f ms "
                "(prepare %.0f search %.0f refine %.0f, %d swarms, %d rounds) on %s\n",
                s, co.objects, sc.cloud.size(), t.relevant, t.found, t.detections, t.false_positives, ms,
                r.timing.prepare, r.timing.search, r.timing.refine, r.swarms, r.rounds, backend->name().c_str());
    const auto truth = detect::testing::TruthObjects(sc.truth);
    if (std::getenv("VERBOSE")) {
      for (const auto& o : truth) { const Eigen::Vector3d c = o.pose * db.Find(o.model)->centroid; std::printf("   truth %s visible %.2f centroid %.3f %.3f %.3f\n", o.model.c_str(), o.visible_fraction, c.x(), c.y(), c.z()); }
      for (const auto& d : r.detections) {
        double best = 1e9;
        for (const auto& o : truth)
          if (o.model == d.model) best = std::min(best, detect::testing::PoseError(*db.Find(o.model), d.pose, o.pose) / db.Find(o.model)->diameter);
        std::printf("   det %s score %.3f clutter %.3f inl %.3f free %.3f err/d %.3f t %.3f %.3f %.3f\n", d.model.c_str(), d.score, d.clutter_fraction, d.inlier_fraction, d.free_space * d.inlier_fraction / std::max<double>(1, d.inliers), best, d.pose.t.x(), d.pose.t.y(), d.pose.t.z());
      }
      for (const auto& d : r.candidates) std::printf("   cand %s score %.3f clutter %.3f inl %.3f free %zu n %zu t %.3f %.3f %.3f\n", d.model.c_str(), d.score, d.clutter_fraction, d.inlier_fraction, d.free_space, d.scene_points.size(), d.pose.t.x(), d.pose.t.y(), d.pose.t.z());
    }
    for (const auto& m : t.misses) std::printf("   miss %s\n", m.c_str());
    for (const auto& f : t.false_alarms) std::printf("   false %s\n", f.c_str());
    std::fflush(stdout);
  }
  const int counted = dets - ignored;
  std::printf("TOTAL recall %.3f (%d/%d) precision %.3f (%d/%d; %d wrong-pose detections of instances "
              "under 40%% visible not counted; strict %.3f) mean time %.0f ms\n",
              relevant ? double(found) / relevant : 1.0, found, relevant,
              counted ? double(counted - fps) / counted : 1.0, counted - fps, counted, ignored,
              dets ? double(dets - fps - ignored) / dets : 1.0, total_ms / std::max(1, scenes));
  return 0;
}
