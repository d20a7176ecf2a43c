// The batched grid ICP (Backend::RunGridIcp, kernels_cl/icp.cl): the step's math against
// Eigen's Umeyama, the CPU reference against geometry::Icp itself, and every device backend
// against the CPU reference on fresh random clouds and starts.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "core/error.h"
#include "fitness/backend.h"
#include "fitness/compat_host.h"

namespace evorec::fitness::test {
namespace {

Pose RandomPose(std::mt19937& rng, double max_deg, double max_shift) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  Pose p;
  p.R = Eigen::AngleAxisd(u(rng) * max_deg * M_PI / 180.0, axis).toRotationMatrix();
  p.t = max_shift * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

// A lumpy closed surface of about `size` metres: a sphere with bumps, so ICP has one basin.
std::vector<Point> Blob(std::mt19937& rng, int n, double size) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Point> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double r = 0.5 * size *
                     (1.0 + 0.25 * std::sin(3 * d.x()) * std::cos(2 * d.y()) +
                      0.15 * d.z() * d.z() + 0.1 * d.x());
    out.push_back((r * d).cast<float>());
  }
  return out;
}

double Displacement(const std::vector<Point>& points, const Pose& a, const Pose& b) {
  double sum = 0.0;
  for (const Point& p : points) sum += ((a * p.cast<double>()) - (b * p.cast<double>())).norm();
  return sum / double(points.size());
}

TEST(IcpMath, StepIsUmeyamasRotationAndTranslation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 0.05);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose truth = RandomPose(rng, 180.0, 0.3), at = RandomPose(rng, 180.0, 0.3);
    const int n = 3 + trial * 7;
    Eigen::Matrix3Xd src(3, n), dst(3, n);
    float s[EVOREC_ICP_SUMS] = {0};
    const float t0[3] = {float(at.t.x()), float(at.t.y()), float(at.t.z())};
    for (int i = 0; i < n; ++i) {
      src.col(i) = Eigen::Vector3d(g(rng), g(rng), g(rng)) + Eigen::Vector3d(0.02, -0.01, 0.0);
      dst.col(i) = truth * Eigen::Vector3d(src.col(i)) + 1e-3 * Eigen::Vector3d::Random();
      const Eigen::Vector3d d = dst.col(i) - at.t;
      evorec_icp_add(s, float(src(0, i)), float(src(1, i)), float(src(2, i)), float(d.x()),
                     float(d.y()), float(d.z()), 0.0f);
    }
    float m[12];
    evorec_icp_step(s, t0, m);
    const Pose want = Pose::FromMatrix(Eigen::umeyama(src, dst, false));
    Eigen::Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = m[3 * a + b];
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-5);
    EXPECT_GT(R.determinant(), 0.0);
    EXPECT_LT(Eigen::AngleAxisd(R.transpose() * want.R).angle(), 2e-3) << "trial " << trial;
    EXPECT_LT((Eigen::Vector3d(m[9], m[10], m[11]) - want.t).norm(), 2e-4) << "trial " << trial;
  }
}

TEST(IcpMath, GridCellRoundsLikeTheClosestPointGrid) {
  const float origin[3] = {-0.1f, -0.2f, 0.05f};
  const int dims[3] = {5, 7, 3};
  EXPECT_EQ(evorec_grid_cell(-0.1f, -0.2f, 0.05f, origin, 10.0f, dims), 0);
  EXPECT_EQ(evorec_grid_cell(-5.0f, 9.0f, 0.07f, origin, 10.0f, dims), 6 * 5);  // clamped
  EXPECT_EQ(evorec_grid_cell(0.25f, 0.55f, 0.9f, origin, 10.0f, dims), (2 * 7 + 6) * 5 + 3);
  EXPECT_EQ(evorec_grid_cell(NAN, 0.0f, 0.0f, origin, 10.0f, dims), 2 * 5);  // NaN: cell 0
}

struct Problem {
  std::vector<std::vector<Point>> refs;
  std::vector<Point> target;
  Pose truth;  // of reference 0
  std::vector<IcpStart> starts;
};

Problem RandomProblem(uint32_t seed) {
  std::mt19937 rng(seed);
  Problem p;
  for (int r = 0; r < 3; ++r) p.refs.push_back(Blob(rng, 1500 + 300 * r, 0.08 + 0.04 * r));
  p.truth = RandomPose(rng, 180.0, 0.05);
  std::normal_distribution<double> noise(0.0, 5e-4);
  for (size_t i = 0; i < p.refs[0].size(); i += 3)  // a third of the points, 0.5 mm noise
    p.target.push_back((p.truth * p.refs[0][i].cast<double>() +
                        Eigen::Vector3d(noise(rng), noise(rng), noise(rng)))
                           .cast<float>());
  for (int k = 0; k < 24; ++k) {  // near the truth, then anywhere, on every reference
    const Pose off = RandomPose(rng, k < 12 ? 20.0 : 180.0, k < 12 ? 0.01 : 0.05);
    p.starts.push_back({k % 3 == 2 ? 1 : 0, Pose{off.R * p.truth.R, p.truth.t + off.t}});
  }
  p.starts.push_back({2, Pose()});
  return p;
}

std::unique_ptr<Backend> Make(BackendKind kind, const Problem& p) {
  BackendOptions o;
  o.kind = kind;
  std::unique_ptr<Backend> b = CreateBackend(o);
  for (const auto& ref : p.refs) {
    Cloud c;
    c.points = ref;
    const int r = b->AddReference(c);
    b->SetReferenceGrid(r, ref,
                        std::make_shared<const geometry::ClosestPointGrid>(ref, 0.1 / 50, 0.015));
  }
  return b;
}

TEST(GridIcp, TheCpuBackendRunsGeometryIcpItself) {
  const Problem p = RandomProblem(11);
  const auto b = Make(BackendKind::kCpu, p);
  GridIcpOptions o;
  const auto got = b->RunGridIcp(p.target, p.starts, o);
  ASSERT_EQ(got.size(), p.starts.size());
  geometry::IcpOptions io;
  io.max_iterations = o.max_iterations;
  io.min_improvement = o.min_improvement;
  for (size_t i = 0; i < p.starts.size(); ++i) {
    const auto& ref = p.refs[size_t(p.starts[i].reference)];
    const geometry::ClosestPointGrid grid(ref, 0.1 / 50, 0.015);
    io.grid = &grid;
    const geometry::IcpResult want = geometry::Icp({ref, p.target, nullptr}, p.starts[i].pose, io);
    EXPECT_EQ(got[i].fitness, want.fitness) << i;
    EXPECT_EQ(got[i].iterations, want.iterations) << i;
    EXPECT_EQ(got[i].pose.t, want.pose.t) << i;
  }
}

TEST(GridIcp, ARunWithoutAGridOrWithNoStartsIsRefusedOrEmpty) {
  Problem p = RandomProblem(3);
  BackendOptions o;
  o.kind = BackendKind::kCpu;
  auto b = CreateBackend(o);
  Cloud c;
  c.points = p.refs[0];
  b->AddReference(c);
  EXPECT_TRUE(b->RunGridIcp(p.target, {}, GridIcpOptions{}).empty());
  EXPECT_THROW(b->RunGridIcp(p.target, {{0, Pose()}}, GridIcpOptions{}), std::invalid_argument);
  EXPECT_THROW(b->RunGridIcp(p.target, {{5, Pose()}}, GridIcpOptions{}), std::invalid_argument);
  EXPECT_THROW(b->SetReferenceGrid(-1, p.refs[0], nullptr), std::invalid_argument);
}

class DeviceGridIcp : public ::testing::TestWithParam<BackendKind> {};

// Float on the device, double on the CPU: a lookup near a cell face can pick another pair and
// a run can then take another path. Stated tolerance: in at least 90 % of the runs the two
// agree (grid fitness within 1 %, the reference's points within 0.5 mm on average), and every
// run the CPU brings to the truth (fitness under 2e-6 m^2: the noise's) ends there on the device
// too (within 1 mm).
TEST_P(DeviceGridIcp, AgreesWithTheCpuReferenceOnFreshRandomClouds) {
  for (uint32_t seed : {21u, 22u, 23u}) {
    const Problem p = RandomProblem(seed);
    std::unique_ptr<Backend> dev;
    try {
      dev = Make(GetParam(), p);
    } catch (const Error& e) {
      if (e.code() == ExitCode::kUnavailable) GTEST_SKIP() << "backend unavailable: " << e.what();
      throw;
    }
    const auto cpu = Make(BackendKind::kCpu, p);
    GridIcpOptions o;
    o.max_iterations = 30;
    o.min_improvement = 1e-4;
    const auto want = cpu->RunGridIcp(p.target, p.starts, o);
    const auto got = dev->RunGridIcp(p.target, p.starts, o);
    ASSERT_EQ(got.size(), want.size());
    int close = 0;
    for (size_t i = 0; i < got.size(); ++i) {
      const auto& ref = p.refs[size_t(p.starts[i].reference)];
      const double f = want[i].fitness, g = got[i].fitness;
      const double moved = Displacement(ref, want[i].pose, got[i].pose);
      if (std::abs(g - f) <= 0.01 * f && moved < 5e-4) ++close;
      if (p.starts[i].reference == 0 && f < 2e-6) {
        EXPECT_LT(Displacement(ref, got[i].pose, p.truth), 1e-3) << "seed " << seed << " run " << i;
      }
      EXPECT_GT(got[i].pairs, 0u);
    }
    EXPECT_GE(close, int(0.9 * double(got.size()))) << "seed " << seed;
    // Same inputs, same answers: the kernel is deterministic on a given device.
    const auto again = dev->RunGridIcp(p.target, p.starts, o);
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(again[i].fitness, got[i].fitness);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, DeviceGridIcp,
                         ::testing::Values(BackendKind::kOpenCL, BackendKind::kCuda),
                         [](const auto& info) {
                           return std::string(info.param == BackendKind::kOpenCL ? "opencl"
                                                                                 : "cuda");
                         });

}  // namespace
}  // namespace evorec::fitness::test
