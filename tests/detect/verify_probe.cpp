// Experiment (not a test): the verification of every truth pose of make_piles.sh scans, as is
// (no ICP, no turns), with where its clutter points come from (its own surface, another
// instance, neither) and how they lie (incidence of their normal to the ray).
// Usage: verify_probe PILES_DIR FIRST [COUNT]   (scan rows of manifest.csv, 0-based), or
//        verify_probe clutter FIRST [COUNT]     (detect_experiment's scene indices without PILES)
#include <cstdio>
#include <fstream>
#include <sstream>

#include "clutter_fixture.h"
#include "detect/stages.h"
#include "fitness/backend.h"
#include "geometry/normals.h"
#include "io/cloud_io.h"

using namespace evorec;
using namespace evorec::detect;

int main(int argc, char** argv) {
  if (argc < 3) return 64;
  const std::string piles = argv[1];
  const int first = std::atoi(argv[2]), count = argc > 3 ? std::atoi(argv[3]) : 1;
  const bool clutter = piles == "clutter";
  std::vector<std::string> rows;
  if (!clutter) {
    std::ifstream in(piles + "/manifest.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) rows.push_back(line);
  }
  const io::ModelDatabase pile_db =
      clutter ? io::ModelDatabase() : io::LoadModelDatabase(piles + "/models");
  const io::ModelDatabase& db = clutter ? testing::BuiltinDatabase() : pile_db;
  const int total = clutter ? first + count : int(rows.size());
  for (int s = first; s < first + count && s < total; ++s) {
    std::vector<std::string> f = {"clutter", "clutter"};
    Cloud cloud;
    nlohmann::ordered_json truth_json;
    if (clutter) {
      // detect_experiment's scene s without PILES (issue 8's 48 scenes).
      scene::Scene sc = testing::ClutterScene(uint64_t(1000 + s), size_t(3 + s % 6), 4000);
      cloud = std::move(sc.cloud), truth_json = sc.truth;
    } else {
      std::stringstream ls(rows[size_t(s)]);
      f.clear();
      for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
      cloud = io::ReadCloud(piles + "/" + f[4]);
      std::ifstream tin(piles + "/" + f[5]);
      truth_json = nlohmann::ordered_json::parse(tin);
    }
    const auto truth = testing::TruthObjects(truth_json);
    DetectOptions o;
    o.scene.remove_plane = true;
    if (std::getenv("SEGANGLE")) o.verify.segment_angle = std::atof(std::getenv("SEGANGLE"));
    if (std::getenv("CONTANGLE")) o.verify.continuation_angle = std::atof(std::getenv("CONTANGLE"));
    if (std::getenv("UNOBS")) o.verify.unobserved_incidence = std::atof(std::getenv("UNOBS"));
    if (std::getenv("VEIL")) o.verify.veil_incidence = std::atof(std::getenv("VEIL"));
    if (std::getenv("MINSCORE")) o.verify.min_score = std::atof(std::getenv("MINSCORE"));
    if (std::getenv("CONTTOL")) o.verify.continuation_tol_tau = std::atof(std::getenv("CONTTOL"));
    if (std::getenv("CONTRADIUS"))
      o.verify.continuation_radius_tau = std::atof(std::getenv("CONTRADIUS"));
    if (std::getenv("CONTSTEPTOL"))
      o.verify.continuation_step_tol_tau = std::atof(std::getenv("CONTSTEPTOL"));
    if (std::getenv("MAXCLUTTER"))
      o.verify.max_clutter_fraction = std::atof(std::getenv("MAXCLUTTER"));
    fitness::BackendOptions bo;
    bo.kind = fitness::BackendKind::kCpu;
    auto backend = fitness::CreateBackend(bo);
    DetectResult res;
    stages::Run run{o, *backend, res, stages::Clock::now(), {}};
    Eigen::Vector3d vp;
    if (!stages::FilterScene(cloud, o.scene, res, &vp)) continue;
    const auto diameters = stages::ModelDiameters(db);
    stages::WorkingScene ws;
    stages::PrepareScene(vp, diameters, run, ws);
    const auto slots = stages::PrepareModels(db, diameters, o, *backend);
    Cloud oriented = ws.objects;
    geometry::NormalOptions no;
    no.k = 12;
    no.viewpoint = ws.viewpoint;
    geometry::EstimateNormals(oriented, no);
    // Owner of each object point: the truth instance whose posed model is nearest (within tau).
    std::vector<Point> posed;
    std::vector<int> posed_owner;
    for (size_t t = 0; t < truth.size(); ++t) {
      const int k = int(db.Find(truth[t].model) - db.models.data());
      for (const Point& p : db.models[size_t(k)].cloud.points)
        posed.push_back((truth[t].pose * p.cast<double>() - ws.offset).cast<float>()),
            posed_owner.push_back(int(t));
    }
    const GridIndex owner_grid(posed, ws.tau);
    std::vector<int> owner(ws.objects.size(), -1);
    for (size_t i = 0; i < ws.objects.size(); ++i) {
      double d2;
      const int j = owner_grid.Nearest(ws.objects.points[i].cast<double>(), 0.5 * ws.tau, &d2);
      if (j >= 0) owner[i] = posed_owner[size_t(j)];
    }
    std::printf("scan %d (%s %s) tau %.4f points %zu\n", s, f[0].c_str(), f[1].c_str(), ws.tau,
                ws.objects.size());
    // The hypotheses to probe: every truth pose, then (DUMPLOG=detect_experiment DUMP=1 output)
    // the scan's detections, each marked with whether it matches a truth instance.
    struct Probe {
      std::string model, tag;
      double vis = 0;
      Pose pose;  // model file -> scene
    };
    std::vector<Probe> probes;
    for (const auto& to : truth)
      probes.push_back({to.model, "truth", to.visible_fraction, to.pose});
    if (const char* dump = std::getenv("DUMPLOG")) {
      std::ifstream in(dump);
      bool mine_scan = false;
      for (std::string line; std::getline(in, line);) {
        if (line.rfind("scene ", 0) == 0) mine_scan = std::atoi(line.c_str() + 6) == s;
        if (!mine_scan || line.find("   dump ") != 0) continue;
        std::stringstream ds(line);
        std::string w, model;
        ds >> w >> model;
        Probe pr;
        pr.model = model;
        while (ds >> w && w != "R") {
        }
        for (int q = 0; q < 9; ++q) ds >> pr.pose.R(q / 3, q % 3);
        ds >> w >> pr.pose.t.x() >> pr.pose.t.y() >> pr.pose.t.z();
        pr.tag = "FALSE";
        const io::Model& m = *db.Find(model);
        for (const auto& to : truth)
          if (to.model == model && testing::PoseError(m, pr.pose, to.pose) < 0.1 * m.diameter)
            pr.tag = "det", pr.vis = to.visible_fraction;
        probes.push_back(pr);
      }
    }
    for (const Probe& pr : probes) {
      const int k = int(db.Find(pr.model) - db.models.data());
      const stages::Slot& slot = slots[size_t(k)];
      Pose pw;
      pw.R = pr.pose.R;
      pw.t = pr.pose.R * slot.centroid + pr.pose.t - ws.offset;
      const Evidence e = Verify(slot.verify, pw, ws.ctx, &slot.search);
      stages::Hypothesis h;
      h.evidence = e;
      stages::Judge(h, o.verify);
      // Re-derive the clutter points (as Verify does, without segment weights).
      std::vector<char> expl(ws.objects.size(), 0), seen(ws.objects.size(), 0);
      for (int j : e.explained) expl[size_t(j)] = 1;
      std::vector<int> mine;
      for (int j : e.explained) mine.push_back(ws.labels[size_t(j)]);
      std::sort(mine.begin(), mine.end());
      int self = 0, other = 0, none = 0, grazing = 0, faced_model = 0;
      for (const Point& p : slot.search.points)
        ws.grid->ForEachWithin(pw * p.cast<double>(), ws.ctx.clutter_radius, [&](int j, double) {
          if (seen[size_t(j)] || expl[size_t(j)]) return;
          seen[size_t(j)] = 1;
          if (!std::binary_search(mine.begin(), mine.end(), ws.labels[size_t(j)])) return;
          const int ow = owner[size_t(j)];
          (ow >= 0 && truth[size_t(ow)].model == pr.model ? self : ow >= 0 ? other : none)++;
          const Eigen::Vector3d q = ws.objects.points[size_t(j)].cast<double>();
          const Eigen::Vector3d ray = (ws.viewpoint - q).normalized();
          if (std::abs(oriented.normals[size_t(j)].cast<double>().dot(ray)) <
              std::cos(75 * M_PI / 180))
            ++grazing;
          (void)faced_model;
        });
      // The expected model points without an inlier: what the range image says of them, and
      // their incidence (degrees between the normal and the ray).
      int ray_state[4] = {0, 0, 0, 0}, inc_bins[4] = {0, 0, 0, 0};
      for (size_t i = 0; i < slot.verify.size(); ++i) {
        const Eigen::Vector3d q = pw * slot.verify.points[i].cast<double>();
        const Eigen::Vector3d n = pw.R * slot.verify.normals[i].cast<double>();
        const Eigen::Vector3d ray = ws.viewpoint - q;
        if (n.dot(ray) <= ws.ctx.min_facing * ray.norm()) continue;
        if (ws.grid->Nearest(q, ws.tau) >= 0) continue;
        const RayState rs = ws.range->Classify(q, ws.tau);
        if (rs == RayState::kOccluded) continue;
        ++ray_state[int(rs)];
        const double inc = std::acos(n.dot(ray) / ray.norm()) * 180 / M_PI;
        ++inc_bins[inc < 45 ? 0 : inc < 60 ? 1 : inc < 75 ? 2 : 3];
      }
      std::printf(
          "  missing: unknown %d consistent %d free %d | incidence <45 %d <60 %d <75 %d >=75 %d\n",
          ray_state[0], ray_state[1], ray_state[3], inc_bins[0], inc_bins[1], inc_bins[2],
          inc_bins[3]);
      std::printf(
          "  %-5s %-15s vis %.2f %s score %.3f inl %.3f clutter %.3f (%zu expl) vis %zu occ %zu "
          "unobs %zu free %zu "
          "| clutter pts self %d other %d none %d grazing>75 %d\n",
          pr.tag.c_str(), pr.model.c_str(), pr.vis, h.passes ? "PASS" : "fail", e.score,
          e.inlier_fraction, e.clutter_fraction, e.explained.size(), e.visible, e.occluded,
          e.unobserved, e.free_space, self, other, none, grazing);
    }
    std::fflush(stdout);
  }
  return 0;
}
