// Partial views (issue 6): the paper's occlusion cuts everything above a height away, so the
// target-centric fitness ties a pose with a pose that puts the model's surface where the view
// shows none. The view check (UnexplainedFraction) breaks such ties, and covering starts
// (rotations spread over SO(3), each placed on the visible slab) reach poses the search misses.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/metrics.h"
#include "fitness/backend.h"
#include "geometry/closest_grid.h"
#include "geometry/neighbours.h"
#include "mug_like.h"
#include "recognize/multistart.h"
#include "recognize/recognizer.h"

namespace evorec::recognize {
namespace {

using test::MugLike;  // the default shape: 10 cm tall, a 2 x 1.2 x 5 cm handle
using test::Transformed;

// The paper's occlusion: every point above the `keep` quantile of z removed.
std::vector<Point> CutTop(const std::vector<Point>& pts, double keep) {
  std::vector<float> z;
  for (const Point& p : pts) z.push_back(p.z());
  std::nth_element(z.begin(), z.begin() + long(keep * double(z.size())), z.end());
  const float limit = z[size_t(keep * double(z.size()))];
  std::vector<Point> out;
  for (const Point& p : pts)
    if (p.z() <= limit) out.push_back(p);
  return out;
}

// The mug lies on its side (its axis along x, tilted a little), the handle up: a 60 % cut
// takes the handle away. Turned half a turn about its axis, the handle points down, where the
// view shows the bottom of the wall and nothing below it.
Pose LyingHandleUp() {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  Pose p;
  p.R = R;  // model +x (the handle) -> scene +z
  p.t = Eigen::Vector3d(0.01, -0.02, 0.03);
  return p;
}

Pose TurnedAboutAxis(const Pose& pose, double angle) {
  Pose p = pose;
  p.R = pose.R * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

TEST(UnexplainedFraction, BreaksTheTieOfATurnedHandleUnderACut) {
  const std::vector<Point> ref = MugLike(3000, 1);
  const Pose truth = LyingHandleUp();
  ASSERT_GT((truth.R * Eigen::Vector3d::UnitX()).z(), 0.99) << "the handle should point up";
  const std::vector<Point> target = CutTop(Transformed(MugLike(3000, 2), truth), 0.4);
  const Pose wrong = TurnedAboutAxis(truth, M_PI);
  const geometry::KdTree ref_index(ref), target_index(target);
  // The objective cannot tell them apart: both poses explain every visible point.
  const double f_truth = TargetCentricFitness(ref_index, target, truth);
  const double f_wrong = TargetCentricFitness(ref_index, target, wrong);
  EXPECT_NEAR(f_wrong / f_truth, 1.0, 0.1);
  // The view can: the wrong pose puts its handle below the cut, where nothing was seen.
  const double tau = 0.005;
  const double u_truth = UnexplainedFraction(target_index, target, ref, truth, tau);
  const double u_wrong = UnexplainedFraction(target_index, target, ref, wrong, tau);
  EXPECT_LT(u_truth, 0.02);
  EXPECT_GT(u_wrong, 0.05);
  // A whole view explains the whole truth (no cut needed).
  const std::vector<Point> whole = Transformed(MugLike(3000, 2), truth);
  const geometry::KdTree whole_index(whole);
  EXPECT_LT(UnexplainedFraction(whole_index, whole, ref, truth, tau), 0.02);
}

TEST(SpreadRotations, DeterministicAndCoverTheRotations) {
  const std::vector<Eigen::Matrix3d> a = SpreadRotations(128), b = SpreadRotations(128);
  ASSERT_EQ(a.size(), 128u);
  EXPECT_TRUE(a[0].isApprox(Eigen::Matrix3d::Identity()));
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i] == b[i]);
    EXPECT_NEAR(a[i].determinant(), 1.0, 1e-9);
  }
  // Every one of 200 random rotations lies within 50 degrees of one of the 128.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    Pose p;
    p.R = q.toRotationMatrix();
    double nearest = 180;
    for (const Eigen::Matrix3d& R : a) {
      Pose s;
      s.R = R;
      nearest = std::min(nearest, RotationErrorDeg(p, s));
    }
    worst = std::max(worst, nearest);
  }
  EXPECT_LT(worst, 50.0);
}

TEST(CoveringStarts, PutsTheVisibleSlabOnTheTarget) {
  const std::vector<Point> ref = MugLike(2000, 3);
  Pose truth = LyingHandleUp();
  truth.R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() * truth.R;
  const std::vector<Point> target = CutTop(Transformed(MugLike(2000, 4), truth), 0.4);
  const std::vector<Pose> starts = CoveringStarts(ref, target, {truth.R});
  ASSERT_EQ(starts.size(), 3u) << "the centroid and, the cut axis being z, both ends of z";
  double best = 1e9;
  for (const Pose& s : starts) {
    EXPECT_TRUE(s.R == truth.R);
    best = std::min(best, (s.t - truth.t).norm());
  }
  // The slab at the bottom end is what is left: its centroid lands near the truth.
  EXPECT_LT(best, 0.01);
  EXPECT_GT((starts[0].t - truth.t).norm(), 0.01) << "the centroid start alone is off";
}

io::ModelDatabase MugDb(const test::MugShape& shape = {}) {
  io::ModelDatabase db;
  db.folder = "synthetic";
  io::Model m;
  m.name = "mug";
  m.cloud.points = MugLike(4000, 11, shape);
  m.centroid = Centroid(m.cloud.points);
  m.diameter = Diameter(m.cloud.points);
  db.models.push_back(m);
  return db;
}

// Where a posed mug's handle points and how far its axis is from the truth's (degrees).
double HandleUp(const Pose& p) { return (p.R * Eigen::Vector3d::UnitX()).z(); }
double AxisErrorDeg(const Pose& p, const Pose& truth) {
  const double c =
      std::abs((p.R * Eigen::Vector3d::UnitZ()).dot(truth.R * Eigen::Vector3d::UnitZ()));
  return std::acos(std::min(1.0, c)) * 180.0 / M_PI;
}

// A seeded recognition of `target` among `db` on the CPU backend.
RecognizeResult Recognize(
    const io::ModelDatabase& db, const Cloud& target, double view_margin, int covering,
    int threads = 1, RecognizerOptions::RefineOn refine_on = RecognizerOptions::RefineOn::kAuto,
    fitness::BackendKind kind = fitness::BackendKind::kCpu) {
  fitness::BackendOptions bopt;
  bopt.kind = kind;
  bopt.threads = threads;
  auto backend = fitness::CreateBackend(bopt);
  RecognizerOptions opt;
  opt.swarms = 2;
  opt.search.generations = 40;
  opt.search.seed = 3;
  opt.threads = threads;
  opt.view_margin = view_margin;
  opt.covering_rotations = covering;
  opt.refine_on = refine_on;
  Recognizer recognizer(db, *backend, opt);
  return recognizer.Recognize(target);
}

// A seeded recognition of the occluded, lying mug. Any turn about its axis that keeps the handle
// above the cut explains the view (the truth is one of them); with the view check the result is
// one of those; without it (view_margin 0 and no covering starts: the previous recognizer) the
// lowest fitness wins, which here is a pose with the handle turned down into the seen region.
TEST(Recognizer, TheViewCheckPicksAPoseThatExplainsTheOccludedView) {
  const io::ModelDatabase db = MugDb();
  const Pose truth = LyingHandleUp();
  Cloud target;
  target.points = CutTop(Transformed(MugLike(4000, 12), truth), 0.4);
  auto run = [&](double margin, int covering) {
    return Recognize(db, target, margin, covering).candidates.at(0);
  };
  const Candidate with_view =
      run(RecognizerOptions().view_margin, RecognizerOptions().covering_rotations);
  EXPECT_LT(AxisErrorDeg(with_view.pose, truth), 5.0);
  EXPECT_GT(HandleUp(with_view.pose), 0.5);
  EXPECT_GE(with_view.unexplained, 0.0);
  EXPECT_LT(with_view.unexplained, 0.02);
  const Candidate before = run(0.0, 0);
  EXPECT_LT(before.unexplained, 0.0) << "no view check ran";
  EXPECT_LT(AxisErrorDeg(before.pose, truth), 5.0);
  EXPECT_LT(HandleUp(before.pose), 0.0) << "the seeded case no longer ties";
  // Its handle lies where the view shows nothing (poses in model-file coordinates: the database
  // model's centroid is its own, so the same points are posed).
  const geometry::KdTree target_index(target.points);
  EXPECT_GT(UnexplainedFraction(target_index, target.points, db.models[0].cloud.points, before.pose,
                                0.005),
            0.05);
  EXPECT_LT(UnexplainedFraction(target_index, target.points, db.models[0].cloud.points,
                                with_view.pose, 0.005),
            0.02);
  // Same seeds, same answer.
  const Candidate again =
      run(RecognizerOptions().view_margin, RecognizerOptions().covering_rotations);
  EXPECT_TRUE(again.pose.Matrix() == with_view.pose.Matrix());
}

// With the handle cut away the kept body cannot tell the turns about the axis that keep the
// handle above the cut: the result says so, and lists such turns. A whole view of a mug whose
// handle sits off centre (no symmetry) decides the pose; of the centred one, it cannot tell the
// half turn that maps the shape onto itself.
TEST(Recognizer, ReportsPosesTheOccludedViewCannotTellApart) {
  const io::ModelDatabase db = MugDb();
  const Pose truth = LyingHandleUp();
  Cloud occluded;
  occluded.points = CutTop(Transformed(MugLike(4000, 12), truth), 0.4);
  const RecognizeResult r = Recognize(db, occluded, RecognizerOptions().view_margin,
                                      RecognizerOptions().covering_rotations);
  ASSERT_FALSE(r.ambiguous.empty());
  const Candidate& best = r.candidates.at(0);
  for (const AlternativePose& a : r.ambiguous) {
    EXPECT_GT(RotationErrorDeg(a.pose, best.pose), 5.0) << "distinct from the returned pose";
    EXPECT_LT(AxisErrorDeg(a.pose, truth), 10.0) << "a turn about the mug's axis";
    EXPECT_LE(a.fitness, best.fitness * 1.1);
    EXPECT_LE(a.unexplained, best.unexplained + 0.02);
  }
  const double margin = RecognizerOptions().view_margin;
  const int covering = RecognizerOptions().covering_rotations;
  test::MugShape off_centre;
  off_centre.handle_z = 0.025;
  Cloud whole;
  whole.points = Transformed(MugLike(4000, 12, off_centre), truth);
  const RecognizeResult w = Recognize(MugDb(off_centre), whole, margin, covering);
  EXPECT_LT(RotationErrorDeg(w.candidates.at(0).pose, truth), 5.0);
  EXPECT_TRUE(w.ambiguous.empty()) << w.ambiguous.size() << " alternatives for a whole view";
  whole.points = Transformed(MugLike(4000, 12), truth);
  const RecognizeResult s = Recognize(db, whole, margin, covering);
  ASSERT_EQ(s.ambiguous.size(), 1u) << "the half turn";
  EXPECT_NEAR(RotationErrorDeg(s.ambiguous[0].pose, s.candidates.at(0).pose), 180.0, 5.0);
}

// Every stage on threads (the CPU fitness batches and field builds, the multi-start, the exact
// ranking, the view check, the scores) computes each item on its own and keeps it in its slot,
// so the occluded mug, which reaches the covering starts, the view check and the ambiguity
// report, gets the same answer bit for bit with 1, 2 and 3 threads.
TEST(Recognizer, SameResultForAnyThreadCount) {
  const io::ModelDatabase db = MugDb();
  Cloud target;
  target.points = CutTop(Transformed(MugLike(4000, 12), LyingHandleUp()), 0.4);
  const double margin = RecognizerOptions().view_margin;
  const int covering = RecognizerOptions().covering_rotations;
  const RecognizeResult one = Recognize(db, target, margin, covering, 1);
  ASSERT_GE(one.candidates.at(0).unexplained, 0.0) << "the view check did not run";
  ASSERT_FALSE(one.ambiguous.empty());
  for (int threads : {2, 3}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    const RecognizeResult r = Recognize(db, target, margin, covering, threads);
    EXPECT_EQ(r.evaluations, one.evaluations);
    ASSERT_EQ(r.candidates.size(), one.candidates.size());
    for (size_t i = 0; i < r.candidates.size(); ++i) {
      const Candidate &a = one.candidates[i], &b = r.candidates[i];
      EXPECT_EQ(a.model, b.model);
      EXPECT_EQ(a.fitness, b.fitness);
      EXPECT_EQ(a.score, b.score);
      EXPECT_EQ(a.unexplained, b.unexplained);
      EXPECT_TRUE(a.pose.Matrix() == b.pose.Matrix());
    }
    ASSERT_EQ(r.ambiguous.size(), one.ambiguous.size());
    for (size_t i = 0; i < r.ambiguous.size(); ++i) {
      EXPECT_EQ(r.ambiguous[i].fitness, one.ambiguous[i].fitness);
      EXPECT_EQ(r.ambiguous[i].unexplained, one.ambiguous[i].unexplained);
      EXPECT_TRUE(r.ambiguous[i].pose.Matrix() == one.ambiguous[i].pose.Matrix());
    }
  }
}

// The multi-start's batches on the backend (Backend::RunGridIcp): on the CPU backend they run
// geometry::Icp, so the answer is the host's bit for bit; on an OpenCL device (float) the same
// search's multi-start ends at the host's answer within 1 degree and 1 mm.
TEST(Recognizer, MultiStartOnTheBackendGivesTheHostsAnswer) {
  const io::ModelDatabase db = MugDb();
  Cloud target;
  target.points = CutTop(Transformed(MugLike(4000, 12), LyingHandleUp()), 0.4);
  const double margin = RecognizerOptions().view_margin;
  const int covering = RecognizerOptions().covering_rotations;
  using RefineOn = RecognizerOptions::RefineOn;
  const RecognizeResult host = Recognize(db, target, margin, covering, 1, RefineOn::kHost);
  const RecognizeResult cpu = Recognize(db, target, margin, covering, 1, RefineOn::kBackend);
  EXPECT_EQ(cpu.candidates.at(0).fitness, host.candidates.at(0).fitness);
  EXPECT_TRUE(cpu.candidates.at(0).pose.Matrix() == host.candidates.at(0).pose.Matrix());
  EXPECT_EQ(cpu.ambiguous.size(), host.ambiguous.size());
  for (const fitness::DeviceInfo& d : fitness::ListDevices())
    if (d.backend == "opencl") {
      const auto kind = fitness::BackendKind::kOpenCL;
      const RecognizeResult a = Recognize(db, target, margin, covering, 1, RefineOn::kHost, kind);
      const RecognizeResult b =
          Recognize(db, target, margin, covering, 1, RefineOn::kBackend, kind);
      const Candidate &x = a.candidates.at(0), &y = b.candidates.at(0);
      EXPECT_EQ(x.model, y.model);
      EXPECT_LT(Eigen::AngleAxisd(x.pose.R.transpose() * y.pose.R).angle() * 180.0 / M_PI, 1.0);
      EXPECT_LT((x.pose.t - y.pose.t).norm(), 1e-3);
      EXPECT_NEAR(y.fitness, x.fitness, 0.01 * x.fitness);
      return;
    }
  GTEST_SKIP() << "no OpenCL device for the float batches (the CPU backend's part passed)";
}

}  // namespace
}  // namespace evorec::recognize
