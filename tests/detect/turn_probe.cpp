// Diagnostic (not a test): how the refine stage's evidence ranks the turns of a true pose. For
// one scan of a tools/scene/make_piles.sh folder, every truth instance (of MODEL, if given) is
// proposed at its true pose and turned by k x 30 degrees about each of the model's principal
// axes; each proposal gets the detector's ICP and verification (no turn search of its own), and
// every refined hypothesis is printed with its evidence and its ADD(-S) to the truth.
// Usage: turn_probe PILES ROW [MODEL]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "clutter_fixture.h"
#include "fitness/backend.h"
#include "geometry/principal_axes.h"
#include "io/cloud_io.h"

using namespace evorec;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: turn_probe PILES ROW [MODEL]\n");
    return 2;
  }
  const std::string piles = argv[1];
  const int row = std::atoi(argv[2]);
  const std::string only = argc > 3 ? argv[3] : "";
  std::ifstream in(piles + "/manifest.csv");
  std::string line;
  std::getline(in, line);
  for (int r = 0; r <= row && std::getline(in, line); ++r) {
  }
  std::vector<std::string> f;
  std::stringstream ls(line);
  for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
  const Cloud cloud = io::ReadCloud(piles + "/" + f[4]);
  std::ifstream tin(piles + "/" + f[5]);
  const auto truth = detect::testing::TruthObjects(nlohmann::ordered_json::parse(tin));
  const io::ModelDatabase db = io::LoadModelDatabase(piles + "/models");

  detect::DetectOptions o;
  o.scene.remove_plane = true;
  o.keep_rejected = true;
  // START="degrees x y z": only the truth turned so about that model-frame axis is proposed,
  // and refine runs its own turn search (with the option overrides of detect_experiment's
  // SEENK, PASSES, SYMTURN).
  const char* start = std::getenv("START");
  if (!start) o.refine.spin_steps = 0, o.refine.slide_steps = 0;
  if (std::getenv("SEENK")) o.refine.seen_turn_candidates = std::atoi(std::getenv("SEENK"));
  if (std::getenv("PASSES")) o.refine.turn_passes = std::atoi(std::getenv("PASSES"));
  if (std::getenv("SYMTURN")) o.refine.symmetry_turns = std::atoi(std::getenv("SYMTURN")) != 0;
  o.select.max_rounds = 1;
  if (std::getenv("NOICP")) o.refine.icp = false;
  if (std::getenv("INCIDENCE")) o.verify.max_incidence = std::atof(std::getenv("INCIDENCE"));
  o.propose.generator = [&](const detect::GeneratorInput& gi) {
    std::vector<detect::PoseHypothesis> out;
    for (const auto& t : truth) {
      if (!only.empty() && t.model != only) continue;
      const int k = int(db.Find(t.model) - db.models.data());
      const Eigen::Matrix3d axes = geometry::PrincipalAxes(gi.models[size_t(k)]->points);
      detect::PoseHypothesis h;
      h.model = k;
      h.pose.R = t.pose.R;
      h.pose.t = t.pose.R * gi.centroids[size_t(k)] + t.pose.t - gi.offset;
      if (start) {
        double ang, x, y, z;
        std::sscanf(start, "%lf %lf %lf %lf", &ang, &x, &y, &z);
        h.pose.R = t.pose.R * Eigen::AngleAxisd(ang * M_PI / 180, Eigen::Vector3d(x, y, z).normalized()).toRotationMatrix();
        h.pose.t = t.pose.R * gi.centroids[size_t(k)] + t.pose.t - gi.offset;
        out.push_back(h);
        continue;
      }
      out.push_back(h);
      for (int a = 0; a < 3; ++a)
        for (int s = 1; s < 12; ++s) {
          detect::PoseHypothesis turned = h;
          turned.pose.R =
              h.pose.R * Eigen::AngleAxisd(M_PI * s / 6, axes.col(a)).toRotationMatrix();
          out.push_back(turned);
        }
    }
    return out;
  };
  fitness::BackendOptions bo;
  bo.kind = fitness::BackendKind::kCpu;
  auto backend = fitness::CreateBackend(bo);
  const detect::DetectResult r = detect::Detect(db, cloud, o, *backend);
  std::vector<detect::Detection> all = r.detections;
  all.insert(all.end(), r.rejected.begin(), r.rejected.end());
  for (const auto& t : truth) {
    if (!only.empty() && t.model != only) continue;
    const io::Model& m = *db.Find(t.model);
    std::printf("truth %s visible %.2f\n", t.model.c_str(), t.visible_fraction);
    std::vector<const detect::Detection*> mine;
    for (const auto& d : all)
      if (d.model == t.model &&
          (d.pose * m.centroid - t.pose * m.centroid).norm() < 0.3 * m.diameter)
        mine.push_back(&d);
    std::stable_sort(mine.begin(), mine.end(),
                     [](auto* a, auto* b) { return a->score > b->score; });
    for (const auto* d : mine) {
      const double err = detect::testing::PoseError(m, d->pose, t.pose) / m.diameter;
      const double expected = d->inlier_fraction > 0 ? double(d->inliers) / d->inlier_fraction : 0;
      const Eigen::AngleAxisd rel(t.pose.R.transpose() * d->pose.R);
      std::printf(
          "  err/d %.3f turn %5.1f score %.3f inl %.3f inliers %4zu expected %4.0f free %3zu "
          "clutter %.3f explained %4zu %s\n",
          err, rel.angle() * 180 / M_PI, d->score, d->inlier_fraction, d->inliers, expected,
          d->free_space, d->clutter_fraction, d->scene_points.size(),
          d->rejected.empty() ? "accepted" : d->rejected.c_str());
    }
  }
  return 0;
}
