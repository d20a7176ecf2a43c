// evorec recognize on real scans (../shared/data, skipped when absent): a Stanford bunny range
// scan (bun045, one side of the bunny only) among the bunny and the five other Stanford
// Retrieval models, and Tombari's Scene0 (the bunny under noise) among the six models, each
// with its published ground truth. The recognizer runs at the `evorec recognize` defaults.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/metrics.h"
#include "fitness/backend.h"
#include "geometry/neighbours.h"
#include "io/cloud_io.h"
#include "recognize/multistart.h"
#include "recognize/recognizer.h"

namespace evorec::recognize {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(EVOREC_DATA_DIR);
const fs::path kBunny = kData / "stanford-bunny";
const fs::path kRetrieval = kData / "tombari-retrieval";

io::Model LoadModel(const std::string& name, const fs::path& file) {
  io::Model m;
  m.name = name;
  m.file = file.string();
  m.cloud = io::ReadCloud(file.string());
  m.cloud.normals.clear();
  m.centroid = Centroid(m.cloud.points);
  m.diameter = Diameter(recognize::Subsample(m.cloud.points, 4000));
  return m;
}

/// The five Stanford Retrieval models other than the bunny, plus `bunny`.
io::ModelDatabase SixModels(const fs::path& bunny_file) {
  io::ModelDatabase db;
  db.folder = kRetrieval.string();
  db.models.push_back(LoadModel("bunny", bunny_file));
  for (const char* name : {"dragon", "chinese_dragon", "armadillo", "buddha", "statuette"})
    for (const auto& f : fs::directory_iterator(kRetrieval / "models" / name))
      if (f.path().extension() == ".ply") db.models.push_back(LoadModel(name, f.path()));
  return db;
}

/// `evorec recognize`'s defaults (src/cli/cmd_recognize.cpp), on the CPU backend.
RecognizeResult RecognizeAtDefaults(const io::ModelDatabase& db, const Cloud& target) {
  fitness::BackendOptions bo;
  bo.kind = fitness::BackendKind::kCpu;
  bo.strategy = fitness::Strategy::kField;
  bo.field_samples = 64;
  std::unique_ptr<fitness::Backend> backend = fitness::CreateBackend(bo);
  RecognizerOptions opt;
  opt.search = optim::Params::Defaults(optim::Method::kPsoGlobal);
  opt.search.population = 24;
  opt.search.generations = 90;
  opt.search.seed = 1;
  opt.swarms = 4;
  opt.max_reference_points = 4000;
  opt.max_target_points = 2000;
  opt.search_target_points = 500;
  Recognizer recognizer(db, *backend, opt);
  return recognizer.Recognize(target);
}

void Print(const RecognizeResult& r, const Pose& truth, const io::Model& model) {
  for (const Candidate& c : r.candidates)
    std::printf("  %-15s fitness %.3g inliers %.2f%s\n", c.model.c_str(), c.fitness,
                c.inlier_fraction, c.refined ? " (refined)" : "");
  const Pose& p = r.candidates.front().pose;
  std::printf("  RE %.2f deg TE %.2f mm; search %.0f ms, refine %.0f ms\n",
              RotationErrorDeg(p, truth), TranslationError(p, truth, model.centroid) * 1e3,
              r.timing.search, r.timing.refine);
}

// bun.conf: `bmesh FILE tx ty tz qx qy qz qw`, scan -> world (= bun_zipper's frame) as
// p_world = R(q)^T p + t (../shared/data/README.md); the model -> scan pose is its inverse.
Pose BunnyScanTruth(const std::string& scan) {
  std::ifstream in(kBunny / "bun.conf");
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    std::string kind, file;
    double tx, ty, tz, qx, qy, qz, qw;
    if (!(ss >> kind >> file >> tx >> ty >> tz >> qx >> qy >> qz >> qw) || file != scan) continue;
    const Eigen::Matrix3d R = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    Pose p;
    p.R = R;
    p.t = -R * Eigen::Vector3d(tx, ty, tz);
    return p;
  }
  ADD_FAILURE() << scan << " is not in bun.conf";
  return Pose();
}

TEST(RecognizeRealScans, StanfordBunnyPartialScanAmongSixModels) {
  if (!fs::exists(kBunny) || !fs::exists(kRetrieval)) GTEST_SKIP() << kData << " is absent";
  const io::ModelDatabase db = SixModels(kBunny / "bun_zipper.ply");
  const Cloud scan = io::ReadCloud((kBunny / "bun045.ply").string());
  const Pose truth = BunnyScanTruth("bun045.ply");
  // The ground truth itself: most scan points lie on the posed model.
  const geometry::KdTree index(db.models[0].cloud.points);
  const std::vector<Point> probe = Subsample(scan.points, 2000);
  EXPECT_GT(InlierFraction(index, probe, truth, 0.002), 0.8);

  const RecognizeResult r = RecognizeAtDefaults(db, scan);
  Print(r, truth, db.models[0]);
  ASSERT_EQ(r.candidates.front().model, "bunny");
  // The scan is one side of the bunny with real sensor noise: a few degrees, a few mm.
  EXPECT_LT(RotationErrorDeg(r.candidates.front().pose, truth), 5.0);
  EXPECT_LT(TranslationError(r.candidates.front().pose, truth, db.models[0].centroid), 0.005);
}

Pose LoadXf(const fs::path& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> T(r, c);
  EXPECT_TRUE(in) << "cannot read 16 numbers from " << path;
  return Pose::FromMatrix(T);
}

TEST(RecognizeRealScans, TombariScene0AmongSixModels) {
  if (!fs::exists(kRetrieval)) GTEST_SKIP() << kRetrieval << " is absent";
  const io::ModelDatabase db = SixModels(kRetrieval / "models/bunny/bun_zipper_0.ply");
  const Cloud scene = io::ReadCloud((kRetrieval / "scenes/Scene0_0.3.ply").string());
  const Pose truth = LoadXf(kRetrieval / "scenes/Scene0-rs0.xf");
  const RecognizeResult r = RecognizeAtDefaults(db, scene);
  Print(r, truth, db.models[0]);
  ASSERT_EQ(r.candidates.front().model, "bunny");
  // The whole bunny under noise of 0.3 mesh resolutions: the pose is tight.
  EXPECT_LT(RotationErrorDeg(r.candidates.front().pose, truth), 2.0);
  EXPECT_LT(TranslationError(r.candidates.front().pose, truth, db.models[0].centroid), 0.002);
  // The runner-up is clearly worse.
  EXPECT_LT(r.candidates[0].fitness * 3, r.candidates[1].fitness);
}

}  // namespace
}  // namespace evorec::recognize
