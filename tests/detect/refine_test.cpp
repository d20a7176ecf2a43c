// The refine stage on a generated pile (CPU backend): a mug proposed at its true centroid with
// the handle turned about its axis comes out at the right turn with refine.symmetry_turns and
// wide_spin_candidates, or with seen_turn_candidates; a second turn pass; the sparse-score
// screen; the near-symmetry axis of a mug is its body's axis.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "clutter_fixture.h"
#include "detect/preprocess.h"
#include "detect/stages.h"
#include "fitness/backend.h"
#include "geometry/principal_axes.h"
#include "scene/pile.h"

namespace evorec::detect {
namespace {

struct MugPile {
  scene::Scene scene;
  testing::TruthObject mug;
};

DetectResult DetectTurnedMug(const MugPile& p, double degrees, const DetectOptions& base);

// Piles need Bullet; a build without it (the GPU machines' image) skips the tests that use one.
scene::Scene RefinePile(const scene::PileOptions& po) {
#if EVOREC_HAVE_BULLET
  return scene::MakePile(testing::SceneModels(), po);
#else
  (void)po;
  throw std::logic_error("built without Bullet: no piles");
#endif
}
#if EVOREC_HAVE_BULLET
#define SKIP_WITHOUT_BULLET() (void)0
#else
#define SKIP_WITHOUT_BULLET() GTEST_SKIP() << "piles need Bullet (libbullet-dev)"
#endif

// The first seeded laser pile of the built-in models whose mug is at least half visible and
// accepted at its true pose (what verification rejects there is not the refine stage's).
MugPile FindMugPile() {
  const io::Model& mug = *testing::BuiltinDatabase().Find("mug");
  for (uint64_t seed = 1;; ++seed) {
    scene::PileOptions po;
    po.seed = seed;
    po.objects = 5;
    po.sensor = scene::PileSensor::kLaser;
    MugPile p;
    p.scene = RefinePile(po);
    for (const auto& t : testing::TruthObjects(p.scene.truth))
      if (t.model == "mug" && t.visible_fraction >= 0.5) {
        p.mug = t;
        const DetectResult r = DetectTurnedMug(p, 0.0, DetectOptions());
        if (r.detections.size() == 1 &&
            testing::PoseError(mug, r.detections[0].pose, t.pose) < 0.1 * mug.diameter)
          return p;
      }
  }
}

// The mug as the only proposal, turned by `degrees` about its axis (model z) through its
// centroid: the true centroid, the handle elsewhere.
DetectResult DetectTurnedMug(const MugPile& p, double degrees, const DetectOptions& base) {
  const auto& db = testing::BuiltinDatabase();
  const int k = int(db.Find("mug") - db.models.data());
  DetectOptions o = base;
  o.scene.remove_plane = true;
  o.select.max_rounds = 1;
  o.propose.generator = [&](const GeneratorInput& in) {
    PoseHypothesis h;
    h.model = k;
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    h.pose.R = p.mug.pose.R * turn;
    h.pose.t = p.mug.pose.R * in.centroids[size_t(k)] + p.mug.pose.t - in.offset;
    return std::vector<PoseHypothesis>{h};
  };
  auto backend = testing::CpuBackend();
  return Detect(db, p.scene.cloud, o, *backend);
}

// Turned by 30 .. 330 degrees, with the turns about the near-symmetry axis and the wide turns
// (both off by default): with the defaults (three turns ranked by the search objective about
// the principal axes only) 3 of the 11 come out right and 3 were accepted at a wrong turn (score
// 0.77-0.84, the true pose's 0.90); the wide turns alone get 4 right. The mug's principal axes
// are nearly isotropic, so none of them is its body's axis.
TEST(Refine, MugProposedWithTheHandleTurnedComesOutAtTheRightTurn) {
  SKIP_WITHOUT_BULLET();
  const MugPile p = FindMugPile();
  const io::Model& mug = *testing::BuiltinDatabase().Find("mug");
  int right = 0;
  for (int degrees = 30; degrees < 360; degrees += 30) {
    SCOPED_TRACE("turned " + std::to_string(degrees) + " degrees");
    DetectOptions o;
    o.refine.symmetry_turns = true;
    o.refine.wide_spin_candidates = 11;
    const DetectResult r = DetectTurnedMug(p, degrees, o);
    ASSERT_LE(r.detections.size(), 1u);
    if (r.detections.empty()) continue;
    const double err = testing::PoseError(mug, r.detections[0].pose, p.mug.pose);
    EXPECT_LT(err, 0.1 * mug.diameter)
        << "accepted at a wrong turn, score " << r.detections[0].score;
    right += err < 0.1 * mug.diameter;
  }
  EXPECT_GE(right, 10);
}

// With keep_rejected the turns that were refined and verified but lost to the pose kept are
// reported (rejected "turn"), for the proposal recall's diagnostics, and change no detection.
TEST(Refine, LostTurnsAreReportedWithKeepRejectedAndChangeNothing) {
  SKIP_WITHOUT_BULLET();
  const MugPile p = FindMugPile();
  const io::Model& mug = *testing::BuiltinDatabase().Find("mug");
  DetectOptions quiet, keep;
  keep.keep_rejected = true;
  const DetectResult a = DetectTurnedMug(p, 90.0, quiet), b = DetectTurnedMug(p, 90.0, keep);
  auto turns = [](const DetectResult& r) {
    return std::count_if(r.rejected.begin(), r.rejected.end(),
                         [](const Detection& d) { return d.rejected == "turn"; });
  };
  EXPECT_EQ(turns(a), 0);
  EXPECT_GT(turns(b), 0);
  ASSERT_EQ(a.detections.size(), b.detections.size());
  for (size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].pose.R, b.detections[i].pose.R);
    EXPECT_EQ(a.detections[i].pose.t, b.detections[i].pose.t);
    EXPECT_EQ(a.detections[i].score, b.detections[i].score);
  }
  EXPECT_LE(testing::ClosestHypothesis(testing::BuiltinDatabase(), p.mug, b, true),
            testing::ClosestHypothesis(testing::BuiltinDatabase(), p.mug, b, false));
  for (const Detection& d : b.rejected)
    EXPECT_TRUE(d.rejected != "turn" || d.model == mug.name) << d.model;
}

size_t ScreenedCount(const DetectResult& r) {
  return size_t(std::count_if(r.rejected.begin(), r.rejected.end(),
                              [](const Detection& d) { return d.rejected == "screen"; }));
}

// The sparse-score screen (refine.screen_score, off by default): on a 5-object pile, where every
// swarm ends on some surface and the inlier screen alone drops next to nothing, 0.1 screens out
// more hypotheses and keeps the same detections; a screen above any score leaves nothing.
TEST(Refine, SparseScoreScreenDropsHypothesesAndKeepsTheDetections) {
  SKIP_WITHOUT_BULLET();
  scene::PileOptions po;
  po.seed = 3;
  po.objects = 5;
  po.sensor = scene::PileSensor::kLaser;
  const scene::Scene pile = RefinePile(po);
  auto run = [&](double screen_score) {
    DetectOptions o;
    o.scene.remove_plane = true;
    o.select.max_rounds = 1;
    o.keep_rejected = true;
    o.refine.screen_score = screen_score;
    auto backend = testing::CpuBackend();
    return Detect(testing::BuiltinDatabase(), pile.cloud, o, *backend);
  };
  const DetectResult off = run(0.0), on = run(0.1);
  EXPECT_GT(ScreenedCount(on), ScreenedCount(off));
  ASSERT_FALSE(off.detections.empty());
  ASSERT_EQ(on.detections.size(), off.detections.size());
  for (size_t i = 0; i < on.detections.size(); ++i) {
    EXPECT_EQ(on.detections[i].model, off.detections[i].model);
    EXPECT_EQ(on.detections[i].pose.t, off.detections[i].pose.t);
    EXPECT_EQ(on.detections[i].score, off.detections[i].score);
  }
  const DetectResult all = run(1.0);
  EXPECT_TRUE(all.detections.empty());
  EXPECT_EQ(ScreenedCount(all), all.rejected.size());
  EXPECT_GT(all.rejected.size(), 0u);
}

// The near-symmetry axis of a body of revolution with a handle is the body's axis (model z),
// which no principal axis of the mug is close to.
TEST(Refine, NearSymmetryAxisOfAMugIsItsBodysAxis) {
  const io::Model& mug = *testing::BuiltinDatabase().Find("mug");
  const Cloud sample = DownsampleTo(Translated(mug.cloud, mug.centroid), 1500);
  const Eigen::Vector3d u = stages::NearSymmetryAxis(sample, mug.diameter);
  EXPECT_GT(std::abs(u.z()), std::cos(8.0 * M_PI / 180)) << u.transpose();
  const Eigen::Matrix3d axes = geometry::PrincipalAxes(sample.points);
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(axes(2, a)), std::cos(10.0 * M_PI / 180)) << a;
}

}  // namespace
}  // namespace evorec::detect

namespace evorec::detect {
namespace {

struct TurnCount {
  int right = 0, wrong = 0, lost_turns = 0;
};

// The mug proposed turned by 30 .. 330 degrees about its axis: how many come out at the true
// pose, how many are accepted at a wrong one, and how many turns were verified in all.
TurnCount CountTurnedMugs(const MugPile& p, DetectOptions o) {
  const io::Model& mug = *testing::BuiltinDatabase().Find("mug");
  o.keep_rejected = true;
  TurnCount c;
  for (int degrees = 30; degrees < 360; degrees += 30) {
    const DetectResult r = DetectTurnedMug(p, degrees, o);
    for (const Detection& d : r.rejected) c.lost_turns += d.rejected == "turn";
    if (r.detections.empty()) continue;
    const bool right =
        testing::PoseError(mug, r.detections[0].pose, p.mug.pose) < 0.1 * mug.diameter;
    (right ? c.right : c.wrong) += 1;
  }
  return c;
}

// The search objective counts the mug's far side and its hidden handle: with the turns about
// the body's axis (symmetry_turns) but ranked by it alone, 5 of the 11 come out right and 3 are
// accepted at a wrong turn. The three turns that the sparse model's quick verification ranks
// best, refined too, get 10 right and 1 wrong.
TEST(Refine, TurnsRankedByTheirVisibleSurfaceBringTheMugToItsTrueTurn) {
  SKIP_WITHOUT_BULLET();
  const MugPile p = FindMugPile();
  DetectOptions objective_only, seen;
  objective_only.refine.symmetry_turns = seen.refine.symmetry_turns = true;
  objective_only.refine.seen_turn_candidates = 0;
  seen.refine.seen_turn_candidates = 3;
  seen.refine.seen_turn_score = 0.0;
  const TurnCount a = CountTurnedMugs(p, objective_only), b = CountTurnedMugs(p, seen);
  EXPECT_GE(b.right, 10);
  EXPECT_LE(b.wrong, 1);
  EXPECT_GT(b.right, a.right);
  EXPECT_LT(b.wrong, a.wrong);
  EXPECT_GT(b.lost_turns, a.lost_turns);  // the seen turns were verified as well
}

// A second pass searches again from a turn that won: it verifies more turns and, since a turn
// replaces the pose only when it verifies better, loses no mug that one pass gets right.
TEST(Refine, ASecondTurnPassStartsFromTheTurnThatWon) {
  SKIP_WITHOUT_BULLET();
  const MugPile p = FindMugPile();
  DetectOptions one, two;
  one.refine.turn_passes = 1;
  two.refine.turn_passes = 2;
  const TurnCount a = CountTurnedMugs(p, one), b = CountTurnedMugs(p, two);
  EXPECT_GT(b.lost_turns, a.lost_turns);
  EXPECT_GE(b.right, a.right);
}

}  // namespace
}  // namespace evorec::detect
