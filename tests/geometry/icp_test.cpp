// The one ICP: both metrics, both pairing directions, visibility, the radius schedule and grid
// pairs, on a known surface posed by a known transform.
#include "geometry/icp.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "core/metrics.h"
#include "geometry/normals.h"

namespace evorec::geometry {
namespace {

// An asymmetric closed surface (a bumpy ellipsoid) with outward normals.
Cloud Bumpy(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Cloud c;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double r = 1.0 + 0.2 * std::sin(3 * d.x()) * std::cos(2 * d.y()) + 0.1 * d.z() * d.z();
    c.points.push_back((d.cwiseProduct(Eigen::Vector3d(0.08, 0.05, 0.03)) * r).cast<float>());
  }
  NormalOptions o;
  o.k = 12;
  EstimateNormals(c, o);  // away from the centre (the origin)
  return c;
}

Pose Truth() {
  Pose p;
  p.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.t = Eigen::Vector3d(0.1, -0.2, 0.05);
  return p;
}

Pose Perturbed(const Pose& p) {
  Pose q;
  q.R = Eigen::AngleAxisd(0.06, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix() * p.R;
  q.t = p.t + Eigen::Vector3d(0.004, -0.003, 0.002);
  return q;
}

std::vector<Point> Posed(const std::vector<Point>& pts, const Pose& p, bool rotate_only = false) {
  std::vector<Point> out;
  for (const Point& x : pts)
    out.push_back((rotate_only ? Eigen::Vector3d(p.R * x.cast<double>()) : p * x.cast<double>())
                      .cast<float>());
  return out;
}

TEST(Icp, PointToPointTargetToModelRecoversThePoseAndDescends) {
  const Cloud model = Bumpy(3000, 1);
  const std::vector<Point> target =
      Posed({model.points.begin(), model.points.begin() + 1500}, Truth());
  const KdTree index(model.points);
  const Pose start = Perturbed(Truth());
  IcpOptions o;
  o.max_iterations = 100;
  o.min_improvement = 1e-9;
  const IcpResult r = Icp({model.points, target, &index}, start, o);
  EXPECT_LT(RotationErrorDeg(r.pose, Truth()), 0.01);
  EXPECT_LT((r.pose.t - Truth().t).norm(), 1e-5);
  EXPECT_LT(r.fitness, 1e-10);
  EXPECT_GT(r.iterations, 0);
  EXPECT_EQ(r.pairs, target.size());
  // One more run from the answer keeps it (no step lowers the fitness further).
  const IcpResult again = Icp({model.points, target, &index}, r.pose, o);
  EXPECT_LE(again.fitness, r.fitness);
}

TEST(Icp, PointToPlaneModelToTargetConvergesFasterThanPointToPoint) {
  const Cloud model = Bumpy(3000, 2);
  Cloud scene = Bumpy(3000, 3);  // the same surface, other samples
  scene.points = Posed(scene.points, Truth());
  scene.normals = Posed(scene.normals, Truth(), true);
  const KdTree index(scene.points);
  IcpOptions o;
  o.pairing = Pairing::kModelToTarget;
  o.max_iterations = 8;
  o.min_improvement = 0;
  const IcpInput in{model.points, scene.points, &index, &model.normals, &scene.normals};
  const IcpResult point = Icp(in, Perturbed(Truth()), o);
  o.metric = IcpMetric::kPointToPlane;
  const IcpResult plane = Icp(in, Perturbed(Truth()), o);
  EXPECT_LT(RotationErrorDeg(plane.pose, Truth()), 0.3);
  EXPECT_LT((plane.pose.t - Truth().t).norm(), 1e-3);
  EXPECT_LT(plane.fitness, point.fitness);
  EXPECT_THROW(Icp({model.points, scene.points, &index, &model.normals, nullptr}, Truth(), o),
               std::invalid_argument);
}

TEST(Icp, VisibilityPairsOnlyModelPointsFacingTheViewpoint) {
  const Cloud model = Bumpy(2000, 4);
  const std::vector<Point> scene = Posed(model.points, Truth());
  const KdTree index(scene);
  IcpOptions o;
  o.pairing = Pairing::kModelToTarget;
  o.max_iterations = 1;
  o.viewpoint = Truth().t + Eigen::Vector3d(0, 0, 1.0);
  size_t facing = 0;
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d q = Truth() * model.points[i].cast<double>();
    facing += (Truth().R * model.normals[i].cast<double>()).dot(*o.viewpoint - q) > 0;
  }
  const IcpResult r = Icp({model.points, scene, &index, &model.normals}, Truth(), o);
  EXPECT_EQ(r.pairs, facing);
  EXPECT_LT(facing, model.size() * 3 / 4);
  EXPECT_GT(facing, model.size() / 4);
}

TEST(Icp, RadiusScheduleIgnoresFarClutter) {
  const Cloud model = Bumpy(2000, 5);
  std::vector<Point> scene = Posed(model.points, Truth());
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int i = 0; i < 600; ++i)  // clutter 5+ cm outside the object
    scene.push_back(
        (Truth().t + Eigen::Vector3d(0.2 + std::abs(u(rng)), u(rng), u(rng))).cast<float>());
  const KdTree index(scene);
  IcpOptions o;
  o.pairing = Pairing::kModelToTarget;
  o.monotone = false;
  o.max_iterations = 40;
  o.radius_start = 0.02;
  o.radius_end = 0.005;
  o.min_step = 1e-7;
  const IcpResult r = Icp({model.points, scene, &index}, Perturbed(Truth()), o);
  EXPECT_LT(RotationErrorDeg(r.pose, Truth()), 0.05);
  EXPECT_LT((r.pose.t - Truth().t).norm(), 1e-4);
  EXPECT_EQ(r.pairs, model.size());      // every model point, no clutter point, within the radius
  o.radius_start = o.radius_end = 1e-6;  // nothing within it: the pose stays
  const IcpResult none = Icp({model.points, scene, &index}, Perturbed(Truth()), o);
  EXPECT_EQ(none.iterations, 0);
  EXPECT_EQ(none.pairs, 0u);
}

TEST(Icp, GridPairsBoundTheExactFitnessAndConverge) {
  const Cloud model = Bumpy(3000, 7);
  const std::vector<Point> target =
      Posed({model.points.begin(), model.points.begin() + 1000}, Truth());
  const KdTree index(model.points);
  const ClosestPointGrid grid(model.points, 0.002, 0.02);
  IcpOptions exact;
  IcpOptions approx;
  approx.grid = &grid;
  approx.max_iterations = 0;  // just the fitness at the start
  const Pose start = Perturbed(Truth());
  IcpOptions none;
  none.max_iterations = 0;
  const double f_exact = Icp({model.points, target, &index}, start, none).fitness;
  const double f_grid = Icp({model.points, target, nullptr}, start, approx).fitness;
  EXPECT_GE(f_grid, f_exact);
  approx.max_iterations = 50;
  const IcpResult r = Icp({model.points, target, nullptr}, start, approx);
  EXPECT_LT(RotationErrorDeg(r.pose, Truth()), 1.0);
  EXPECT_LT((r.pose.t - Truth().t).norm(), 2e-3);
  EXPECT_THROW(Icp({model.points, target, nullptr}, start, exact), std::invalid_argument);
}

// The ICP step against Eigen::umeyama (what it replaced) on fresh random pair sets: noisy
// rigid copies, a few pairs, a reflection-prone near-planar set, and far from the origin.
TEST(Icp, RigidFitAgreesWithUmeyamaOnFreshPairs) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = trial % 4 == 0 ? 3 + trial % 7 : 50 + int(rng() % 3000);
    const double scale = trial % 5 == 0 ? 1.0 : 0.1;
    Eigen::Matrix3Xd src(3, n), dst(3, n);
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    const Eigen::Vector3d t = Eigen::Vector3d(g(rng), g(rng), g(rng)) * (trial % 3 ? 0.1 : 10.0);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p(g(rng), g(rng), g(rng));
      if (trial % 6 == 1) p.z() *= 1e-3;  // almost flat
      src.col(i) = p * scale;
      dst.col(i) = R * src.col(i) + t + Eigen::Vector3d(g(rng), g(rng), g(rng)) * 0.01 * scale;
    }
    const Pose want = Pose::FromMatrix(Eigen::umeyama(src, dst, false));
    const Pose got = RigidFit(src, dst);
    EXPECT_LT((got.R - want.R).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT((got.t - want.t).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + t.norm())) << "trial " << trial;
    EXPECT_NEAR(got.R.determinant(), 1.0, 1e-12) << "trial " << trial;
  }
  EXPECT_TRUE(RigidFit(Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0)).R.isIdentity(0.0));
}

}  // namespace
}  // namespace evorec::geometry
