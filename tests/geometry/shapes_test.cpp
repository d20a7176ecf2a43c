// Normals, voxel downsampling, pose comparison, principal axes and the closest-point grid.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "geometry/closest_grid.h"
#include "geometry/normals.h"
#include "geometry/pose_compare.h"
#include "geometry/principal_axes.h"
#include "geometry/voxel.h"

namespace evorec::geometry {
namespace {

Cloud Sphere(size_t n, double r, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Cloud c;
  for (size_t i = 0; i < n; ++i)
    c.points.push_back((Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * r).cast<float>());
  return c;
}

class NormalsTest : public ::testing::TestWithParam<SearchKind> {};

// Against a brute-force k-NN PCA normal, on a sphere, with duplicates and a viewpoint.
TEST_P(NormalsTest, MatchBruteForcePcaAndOrientation) {
  Cloud c = Sphere(1500, 0.1, 1);
  c.points.push_back(c.points[7]);  // a duplicate shares its twin's normal
  NormalOptions o;
  o.k = 10;
  o.search = GetParam();
  const NormalStats s = EstimateNormals(c, o);
  EXPECT_EQ(s.duplicates, 1u);
  EXPECT_EQ(s.degenerate, 0u);
  EXPECT_EQ(c.normals.back(), c.normals[7]);
  for (size_t i = 0; i < 1500; i += 37) {
    const Eigen::Vector3d p = c.points[i].cast<double>();
    std::vector<std::pair<double, size_t>> d;
    for (size_t j = 0; j < 1500; ++j)
      d.push_back({(c.points[j].cast<double>() - p).squaredNorm(), j});
    std::partial_sort(d.begin(), d.begin() + 10, d.end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j = 0; j < 10; ++j) mean += c.points[d[size_t(j)].second].cast<double>();
    mean /= 10.0;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector3d e = c.points[d[size_t(j)].second].cast<double>() - mean;
      cov += e * e.transpose();
    }
    Eigen::Vector3d want =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    if (want.dot(p) < 0) want = -want;  // away from the centre
    EXPECT_GT(c.normals[i].cast<double>().dot(want), 1.0 - 1e-6) << i;
    EXPECT_GT(c.normals[i].cast<double>().dot(p.normalized()), 0.9) << i;  // roughly radial
  }
  o.viewpoint = Eigen::Vector3d::Zero();  // from inside: every normal turns inwards
  EstimateNormals(c, o);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_LT(c.normals[i].dot(c.points[i]), 0.0f) << i;
}

TEST_P(NormalsTest, DegenerateNeighbourhoodsFaceTheOrientation) {
  Cloud line;
  for (int i = 0; i < 20; ++i) line.points.push_back(Point(0.01f * float(i), 0, 0));
  NormalOptions o;
  o.search = GetParam();
  o.away_from = Eigen::Vector3d(0.05, -1, 0);
  const NormalStats s = EstimateNormals(line, o);
  EXPECT_EQ(s.degenerate, 20u);
  for (const Point& n : line.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-6f);
  EXPECT_GT(line.normals[5].y(), 0.9f);
  Cloud same;
  same.points.assign(500, Point(1, 2, 3));
  const NormalStats t = EstimateNormals(same, o);
  EXPECT_EQ(t.duplicates, 499u);
  EXPECT_EQ(t.degenerate, 1u);
  for (const Point& n : same.normals) EXPECT_TRUE(n.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Searches, NormalsTest,
                         ::testing::Values(SearchKind::kKdTree, SearchKind::kGrid));

TEST(Voxel, GroupsInCoordinateOrderAndAveragesInIndexOrder) {
  const std::vector<Eigen::Vector3d> pts = {
      {0.015, 0, 0}, {0.001, 0.001, 0}, {-0.001, 0, 0}, {0.003, 0.002, 0.0}, {0.012, 0.0, 0.0}};
  const auto groups = VoxelGroups(pts, 0.01);
  ASSERT_EQ(groups.size(), 3u);  // voxels x = -1, 0, 1
  EXPECT_EQ(groups[0], std::vector<uint32_t>({2}));
  EXPECT_EQ(groups[1], std::vector<uint32_t>({1, 3}));
  EXPECT_EQ(groups[2], std::vector<uint32_t>({0, 4}));
  const auto down = VoxelDownsample(pts, 0.01);
  ASSERT_EQ(down.size(), 3u);
  EXPECT_EQ(down[1], (pts[1] + pts[3]) / 2.0);
  EXPECT_EQ(VoxelDownsample(pts, 0.01, Eigen::Vector3d(0.0005, 0, 0)).size(), 3u);
}

TEST(Voxel, CloudsKeepNormalsAndGrowTheVoxelForFarOutliers) {
  Cloud c;
  c.points = {{0, 0, 0}, {0.001f, 0, 0}, {0.02f, 0, 0}};
  c.normals = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}};
  c.origin = Eigen::Vector3d(5, 0, 0);
  const Cloud v = VoxelDownsample(c, 0.01);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v.origin, c.origin);
  EXPECT_NEAR(v.points[0].x(), 0.0005f, 1e-7f);
  EXPECT_NEAR(v.normals[0].norm(), 1.0f, 1e-6f);
  EXPECT_NEAR(v.normals[0].y(), std::sqrt(0.5f), 1e-6f);
  c.points.push_back({1e7f, 0, 0});
  c.normals.push_back({0, 0, 1});
  std::string warning;
  EXPECT_EQ(VoxelDownsample(c, 0.01, &warning).size(), 2u);
  EXPECT_NE(warning.find("2^20"), std::string::npos);
  EXPECT_EQ(VoxelDownsample(c, 0.0).size(), c.size());
}

TEST(SamePose, UsesBothTolerancesStrictly) {
  Pose a;
  Pose b;
  b.t = Eigen::Vector3d(0.001, 0, 0);
  EXPECT_TRUE(SamePose(a, b, {2.0, 2e-3}));
  EXPECT_FALSE(SamePose(a, b, {2.0, 1e-3}));
  b.R = Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_FALSE(SamePose(a, b, {2.0, 2e-3}));
  EXPECT_TRUE(SamePose(a, b, {3.5, 2e-3}));
  EXPECT_FALSE(SamePose(a, a, {0.0, 1.0}));
}

TEST(PrincipalAxes, LargestSpreadFirst) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  std::vector<Point> pts;
  for (int i = 0; i < 4000; ++i)
    pts.push_back(
        (R * Eigen::Vector3d(0.3 * g(rng), 0.1 * g(rng), 0.02 * g(rng)) + Eigen::Vector3d(1, 2, 3))
            .cast<float>());
  const PrincipalFrame f = PrincipalAxesOf(pts);
  for (int a = 0; a < 3; ++a) EXPECT_GT(std::abs(f.axes.col(a).dot(R.col(a))), 0.99) << a;
  EXPECT_GT(f.spread[0], f.spread[1]);
  EXPECT_GT(f.spread[1], f.spread[2]);
  EXPECT_NEAR(f.centroid.x(), 1.0, 0.02);
  EXPECT_EQ(PrincipalAxes(pts), f.axes);
  const Eigen::Matrix3d none = PrincipalAxes({});  // no spread: still an orthonormal basis
  EXPECT_TRUE((none.transpose() * none).isIdentity(0.0));
}

TEST(ClosestPointGrid, NearlyExactInsideThePad) {
  const Cloud c = Sphere(3000, 0.1, 4);
  const ClosestPointGrid grid(c.points, 0.004, 0.02);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.11, 0.11);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    double best = 1e300;
    for (const Point& p : c.points) best = std::min(best, (p.cast<double>() - q).norm());
    const double got = (c.points[size_t(grid.Nearest(q))].cast<double>() - q).norm();
    EXPECT_LE(got, best + 0.004 * std::sqrt(3.0)) << i;  // within a cell diagonal
  }
  EXPECT_EQ(ClosestPointGrid().Nearest({0, 0, 0}), -1);
}

}  // namespace
}  // namespace evorec::geometry
