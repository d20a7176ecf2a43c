// Small seeded recognitions on synthetic shapes: the right model wins and its pose is accurate;
// ICP lowers the exact fitness; poses are reported in model-file coordinates.
#include "recognize/recognizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "core/metrics.h"
#include "fitness/backend.h"
#include "optim/encoding.h"
#include "recognize/multistart.h"

namespace evorec::recognize {
namespace {

// Points on the surface of an axis-aligned box of half-extents h, centred at c.
void AddBox(std::vector<Point>& pts, Eigen::Vector3f h, Eigen::Vector3f c, int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  const float areas[3] = {h.y() * h.z(), h.x() * h.z(), h.x() * h.y()};
  const float total = areas[0] + areas[1] + areas[2];
  for (int i = 0; i < n; ++i) {
    float r = (u(rng) + 1.f) * 0.5f * total;
    const int axis = r < areas[0] ? 0 : (r < areas[0] + areas[1] ? 1 : 2);
    Eigen::Vector3f p(u(rng) * h.x(), u(rng) * h.y(), u(rng) * h.z());
    p[axis] = (u(rng) < 0 ? -1.f : 1.f) * h[axis];
    pts.push_back(p + c);
  }
}

io::Model MakeModel(const std::string& name, int kind, const Eigen::Vector3f& origin_offset) {
  std::mt19937 rng(100 + kind);
  io::Model m;
  m.name = name;
  std::vector<Point>& pts = m.cloud.points;
  if (kind == 0) {  // an L of two boxes
    AddBox(pts, {0.06f, 0.02f, 0.02f}, {0, 0, 0}, 1500, rng);
    AddBox(pts, {0.02f, 0.04f, 0.02f}, {0.04f, 0.06f, 0}, 1000, rng);
  } else if (kind == 1) {  // a long flat plate with a knob
    AddBox(pts, {0.08f, 0.05f, 0.005f}, {0, 0, 0}, 2000, rng);
    AddBox(pts, {0.01f, 0.01f, 0.02f}, {0.05f, 0.02f, 0.025f}, 500, rng);
  } else {  // a T
    AddBox(pts, {0.07f, 0.015f, 0.015f}, {0, 0.05f, 0}, 1200, rng);
    AddBox(pts, {0.015f, 0.05f, 0.015f}, {0, -0.015f, 0}, 1200, rng);
  }
  for (Point& p : pts) p += origin_offset;  // file origin away from the object
  m.centroid = Centroid(pts);
  m.diameter = Diameter(pts);
  return m;
}

io::ModelDatabase MakeDb() {
  io::ModelDatabase db;
  db.folder = "synthetic";
  db.models.push_back(MakeModel("ell", 0, {0.5f, 0.0f, 0.0f}));
  db.models.push_back(MakeModel("plate", 1, {0.0f, -0.3f, 0.2f}));
  db.models.push_back(MakeModel("tee", 2, {0.0f, 0.0f, 0.0f}));
  return db;
}

Cloud Posed(const io::Model& m, const Pose& pose) {
  Cloud c;
  for (const Point& p : m.cloud.points) c.points.push_back((pose * p.cast<double>()).cast<float>());
  return c;
}

Pose RandomTruth(const io::Model& m, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1), t(-0.08, 0.08);
  const Pose rot = optim::DecodeRigid({u(rng), u(rng), u(rng), 0, 0, 0});
  Pose truth;
  truth.R = rot.R;
  // Rotate about the centroid, then shift: the target's centroid moves by at most 8 cm.
  truth.t = m.centroid - rot.R * m.centroid + Eigen::Vector3d(t(rng), t(rng), 1.0 + t(rng));
  return truth;
}

TEST(Recognizer, FindsTheRightModelAndPoseOnMostSeeds) {
  const io::ModelDatabase db = MakeDb();
  fitness::BackendOptions bopt;
  bopt.kind = fitness::BackendKind::kCpu;
  auto backend = fitness::CreateBackend(bopt);
  RecognizerOptions opt;
  opt.swarms = 2;
  opt.search.generations = 60;
  Recognizer recognizer(db, *backend, opt);
  int correct = 0, pose_ok = 0;
  const int runs = 6;
  for (int seed = 1; seed <= runs; ++seed) {
    const int k = seed % 3;
    const Pose truth = RandomTruth(db.models[k], seed);
    const RecognizeResult r = recognizer.Recognize(Posed(db.models[k], truth));
    ASSERT_EQ(r.candidates.size(), 3u);
    EXPECT_LE(r.candidates[0].fitness, r.candidates[1].fitness);
    if (r.candidates[0].model != db.models[k].name) continue;
    ++correct;
    const double re = RotationErrorDeg(r.candidates[0].pose, truth);
    const double te = TranslationError(r.candidates[0].pose, truth, db.models[k].centroid);
    if (re < 5.0 && te < 0.005) ++pose_ok;
  }
  EXPECT_GE(correct, runs - 1);
  EXPECT_GE(pose_ok, runs - 1);
}

TEST(Recognizer, SameSeedSameResult) {
  const io::ModelDatabase db = MakeDb();
  fitness::BackendOptions bopt;
  bopt.kind = fitness::BackendKind::kCpu;
  auto backend = fitness::CreateBackend(bopt);
  RecognizerOptions opt;
  opt.search.generations = 20;
  Recognizer recognizer(db, *backend, opt);
  const Cloud target = Posed(db.models[0], RandomTruth(db.models[0], 3));
  const RecognizeResult a = recognizer.Recognize(target), b = recognizer.Recognize(target);
  EXPECT_EQ(a.candidates[0].model, b.candidates[0].model);
  EXPECT_EQ(a.candidates[0].fitness, b.candidates[0].fitness);
  EXPECT_TRUE(a.candidates[0].pose.Matrix() == b.candidates[0].pose.Matrix());
}

void ExpectSameResult(const RecognizeResult& a, const RecognizeResult& b) {
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].model, b.candidates[i].model);
    EXPECT_EQ(a.candidates[i].fitness, b.candidates[i].fitness);
    EXPECT_EQ(a.candidates[i].inlier_fraction, b.candidates[i].inlier_fraction);
    EXPECT_TRUE(a.candidates[i].pose.Matrix() == b.candidates[i].pose.Matrix());
  }
  EXPECT_EQ(a.dropped.nan, b.dropped.nan);
  EXPECT_EQ(a.warnings, b.warnings);
}

// Throughput on the device (PoCL here): targets searched ahead in one batch, each prepared once
// and kept with its search, give the results of runs of their own (NaN and far points
// included); a target whose points changed after SearchAhead is prepared and searched again,
// and one with too few points fails alone.
TEST(Recognizer, SearchAheadGivesTheResultsOfRunsOfTheirOwn) {
  const io::ModelDatabase db = MakeDb();
  fitness::BackendOptions bopt;
  bopt.kind = fitness::BackendKind::kOpenCL;
  std::unique_ptr<fitness::Backend> own_backend, batch_backend;
  try {
    own_backend = fitness::CreateBackend(bopt);
    batch_backend = fitness::CreateBackend(bopt);
  } catch (const Error& e) {
    GTEST_SKIP() << "no OpenCL device: " << e.what();
  }
  RecognizerOptions opt;
  opt.search.generations = 10;
  opt.covering_rotations = 0;
  opt.device_loop = true;
  Recognizer own(db, *own_backend, opt), batch(db, *batch_backend, opt);
  ASSERT_TRUE(batch.device_loop());
  std::vector<Cloud> targets;
  for (size_t k = 0; k < 3; ++k)
    targets.push_back(Posed(db.models[k], RandomTruth(db.models[k], k)));
  targets[0].points.push_back({NAN, 0, 0});
  targets[1].points.push_back({50, 0, 0});  // beyond max_range: dropped with a warning
  Cloud few;
  few.points = {{0, 0, 0}};
  batch.SearchAhead({&targets[0], &few, &targets[1], &targets[2]});
  targets[2].points[0] += Point(0.002f, 0, 0);  // changed since
  EXPECT_THROW(batch.Recognize(few), Error);
  for (const Cloud& t : targets) ExpectSameResult(batch.Recognize(t), own.Recognize(t));
}

TEST(Recognizer, TooFewFinitePointsIsBadData) {
  const io::ModelDatabase db = MakeDb();
  auto backend = fitness::CreateBackend({fitness::BackendKind::kCpu});
  Recognizer recognizer(db, *backend, {});
  Cloud target;
  target.points = {{0, 0, 0}, {NAN, 0, 0}};
  try {
    recognizer.Recognize(target);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
  }
}

TEST(Icp, LowersTheExactFitnessFromANearbyStart) {
  const io::ModelDatabase db = MakeDb();
  const std::vector<Point>& ref = db.models[0].cloud.points;
  const geometry::KdTree index(ref);
  const Pose truth = Pose::FromAxisAngle({0.1, -0.2, 0.3}, {0.01, 0.02, -0.01});
  Cloud target = Posed(db.models[0], truth);
  const Pose start = Pose::FromAxisAngle({0.13, -0.17, 0.33}, {0.015, 0.017, -0.005}) ;
  const double f0 = TargetCentricFitness(index, target.points, start);
  const IcpResult r = RefineIcp(index, ref, target.points, start);
  EXPECT_LT(r.fitness, 0.2 * f0);
  EXPECT_LT(RotationErrorDeg(r.pose, truth), 1.0);
}

}  // namespace
}  // namespace evorec::recognize
