// The device loop's scene objective (fitness::SceneObjective, the detector's reference-centric
// one) against the CPU backend's: every evaluated particle's value on random clouds (references
// with normals of one to two chunks, a scene holding posed copies among clutter, a random
// viewpoint), for each launch shape, on OpenCL (PoCL in CI) and CUDA (skipped without a GPU);
// and a whole search landing where the host loop's does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/error.h"
#include "fitness/backend.h"
#include "optim/encoding.h"
#include "resident/resident.h"

namespace evorec::resident {
namespace {

constexpr float kFieldVoxel = 0.002f;

// n points with outward normals on a lumpy ellipsoid about `size` m across.
Cloud Lumpy(std::mt19937& rng, int n, double size) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0.5, 1.0);
  const Eigen::Vector3d axes(u(rng), u(rng), u(rng));
  Cloud c;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double bump = 1 + 0.3 * std::max(0.0, d.x() + 0.5 * d.y());
    c.points.push_back((0.5 * size * bump * axes.cwiseProduct(d)).cast<float>());
    c.normals.push_back(axes.cwiseInverse().cwiseProduct(d).normalized().cast<float>());
  }
  return c;
}

struct Scene {
  std::vector<Cloud> refs;
  std::vector<Pose> truth;  // where each reference lies in the scene
  Cloud scene;
  float viewpoint[3];
};

Scene MakeScene(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Scene s;
  // 200 points (the detector's search sample), 700 (two chunks of EVOREC_CHUNK, the second
  // partial).
  s.refs = {Lumpy(rng, 200, 0.08), Lumpy(rng, 700, 0.1)};
  for (size_t r = 0; r < s.refs.size(); ++r) {
    const Pose p = optim::DecodeRigid({u(rng) * M_PI, std::acos(u(rng)), u(rng) * M_PI,
                                       0.1 * u(rng), 0.1 * u(rng), 0.5 + 0.05 * u(rng)});
    s.truth.push_back(p);
    for (const Point& q :
         Lumpy(rng, 900, r == 0 ? 0.08 : 0.1).points)  // other samples, other shape
      s.scene.points.push_back((p * q.cast<double>()).cast<float>());
    for (const Point& q : s.refs[r].points)  // half of the reference itself, with 1 mm noise
      if (u(rng) > 0)
        s.scene.points.push_back(
            (p * q.cast<double>() + 0.001 * Eigen::Vector3d(u(rng), u(rng), u(rng))).cast<float>());
  }
  for (int i = 0; i < 1500; ++i)  // clutter
    s.scene.points.push_back(
        Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.5 + 0.1 * u(rng)).cast<float>());
  for (int a = 0; a < 3; ++a) s.viewpoint[a] = float(0.3 * u(rng));
  return s;
}

// Boxes around each reference's true position (rotation free), `per_ref` swarms each.
void Boxes(const Scene& s, int per_ref, std::vector<optim::Box>& boxes, std::vector<int>& ref) {
  for (size_t r = 0; r < s.refs.size(); ++r)
    for (int k = 0; k < per_ref; ++k) {
      optim::Box b = optim::RigidBox(1.0);
      for (int a = 0; a < 3; ++a)
        b.lower[3 + a] = s.truth[r].t[a] - 0.03, b.upper[3 + a] = s.truth[r].t[a] + 0.03;
      boxes.push_back(b);
      ref.push_back(int(r));
    }
}

fitness::SceneObjective Objective(const Scene& s, bool visibility) {
  fitness::SceneObjective o;
  o.options.tau = 0.006f;
  o.options.visibility = visibility;
  for (int a = 0; a < 3; ++a) o.options.viewpoint[a] = s.viewpoint[a];
  o.divisor = 0.006 * 0.006;  // as the detector: tau^2 in double
  return o;
}

std::unique_ptr<fitness::Backend> Backend(fitness::BackendKind kind, const Scene& s) {
  fitness::BackendOptions bo;
  bo.kind = kind;
  bo.strategy = fitness::Strategy::kField;
  bo.field_voxel = kFieldVoxel;
  std::unique_ptr<fitness::Backend> b = fitness::CreateBackend(bo);
  for (const Cloud& r : s.refs) b->AddReference(r);
  b->SetTarget(s.scene);
  return b;
}

// The objective on the CPU backend, as the host loop computes it.
std::vector<double> CpuObjective(fitness::Backend& cpu, const fitness::SceneObjective& o,
                                 const std::vector<optim::Vec>& x, const std::vector<int>& ref,
                                 int population) {
  std::vector<fitness::PoseQuery> q;
  for (size_t k = 0; k < x.size(); ++k)
    q.push_back(fitness::QueryFor(ref[k / size_t(population)], optim::DecodeRigid(x[k])));
  std::vector<float> f;
  std::vector<uint32_t> in;
  cpu.EvaluateReferenceCentric(q, o.options, f, in);
  std::vector<double> out(x.size());
  for (size_t k = 0; k < x.size(); ++k)
    out[k] = double(f[k]) / o.divisor - double(in[k]) / double(cpu.ReferencePoints(q[k].reference));
  return out;
}

class SceneObjectiveTest : public ::testing::TestWithParam<DeviceKind> {
 protected:
  void SetUp() override {
    std::string why;
    if (!EngineAvailable(GetParam(), &why))
      GTEST_SKIP() << "no device for the device loop: " << why;
  }
};

// Tolerance: float sums in another order (|d| <= 1e-5 in f, whose terms are O(1)); a point whose
// visibility or inlier test sits on the boundary may flip between the CPU's and the device's
// rounding of the posed point, moving f by at most 2 / N_R (one inlier, and F by one point's
// share): at most 1 % of particles may do so.
void ExpectClose(const std::vector<double>& dev, const std::vector<double>& cpu,
                 const std::vector<int>& ref, int population, const fitness::Backend& backend,
                 const std::string& what) {
  ASSERT_EQ(dev.size(), cpu.size()) << what;
  size_t flips = 0;
  double worst = 0;
  for (size_t k = 0; k < dev.size(); ++k) {
    ASSERT_TRUE(std::isfinite(dev[k])) << what << " particle " << k;
    const double d = std::abs(dev[k] - cpu[k]);
    worst = std::max(worst, d);
    if (d <= 1e-5) continue;
    ++flips;
    EXPECT_LE(d, 2.0 / double(backend.ReferencePoints(ref[k / size_t(population)])) + 1e-5)
        << what << " particle " << k << ": device " << dev[k] << ", cpu " << cpu[k];
  }
  EXPECT_LE(flips, dev.size() / 100)
      << what << ": " << flips << " of " << dev.size() << " beyond 1e-5";
  std::printf("%s: worst |device - cpu| %.3g, %zu of %zu beyond 1e-5\n", what.c_str(), worst, flips,
              dev.size());
}

TEST_P(SceneObjectiveTest, EveryParticleMatchesTheCpuObjective) {
  for (uint32_t seed : {11u, 12u, 13u}) {
    const Scene s = MakeScene(seed);
    std::unique_ptr<fitness::Backend> cpu = Backend(fitness::BackendKind::kCpu, s);
    std::unique_ptr<fitness::Backend> dev = Backend(GetParam(), s);
    std::vector<optim::Box> boxes;
    std::vector<int> ref;
    Boxes(s, 3, boxes, ref);
    const std::vector<std::pair<EngineOptions::Launch, EngineOptions::Rows>> shapes = {
        {EngineOptions::Launch::kFused, EngineOptions::Rows::kOff},
        {EngineOptions::Launch::kSplit, EngineOptions::Rows::kOff},
        {EngineOptions::Launch::kSplit, EngineOptions::Rows::kOn}};  // CUDA ignores rows
    for (const auto& [launch, rows] : shapes) {
      EngineOptions eo;
      eo.launch = launch;
      eo.rows = rows;
      eo.texture = true;  // CUDA: the scene objective samples the buffer even so
      std::unique_ptr<Engine> engine = CreateEngine(*dev, eo);
      for (bool visibility : {false, true}) {
        const fitness::SceneObjective o = Objective(s, visibility);
        for (int gens : {0, 3}) {
          optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
          p.population = 40;
          p.generations = gens;
          p.seed = seed;

          const ResidentResult r = engine->Run(p, boxes, ref, true, &o);
          const std::string what =
              "seed " + std::to_string(seed) + " launch " + std::to_string(int(launch)) + " rows " +
              std::to_string(int(rows)) + " visibility " + std::to_string(visibility) +
              " generations " + std::to_string(gens);
          ExpectClose(r.population_f, CpuObjective(*cpu, o, r.population, ref, p.population), ref,
                      p.population, *dev, what);
          // The swarm bests are values the objective took.
          for (const optim::SwarmResult& sw : r.swarms)
            EXPECT_TRUE(std::isfinite(sw.best_f)) << what;
        }
      }
    }
  }
}

TEST_P(SceneObjectiveTest, SearchFindsThePosesTheHostLoopFinds) {
  const Scene s = MakeScene(21);
  std::unique_ptr<fitness::Backend> cpu = Backend(fitness::BackendKind::kCpu, s);
  std::unique_ptr<fitness::Backend> dev = Backend(GetParam(), s);
  std::unique_ptr<Engine> engine = CreateEngine(*dev, EngineOptions{});
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(s, 4, boxes, ref);
  const fitness::SceneObjective o = Objective(s, true);
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.population = 48;
  p.generations = 60;
  p.seed = 3;
  const ResidentResult r = engine->Run(p, boxes, ref, false, &o);
  const optim::RunResult h =
      optim::Optimize(p, boxes, [&](const std::vector<optim::Vec>& x, std::vector<double>& f) {
        f = CpuObjective(*cpu, o, x, ref, p.population);
      });
  ASSERT_EQ(r.swarms.size(), boxes.size());
  for (size_t r_i = 0; r_i < s.refs.size(); ++r_i) {
    double best_dev = 1e9, best_host = 1e9;
    for (size_t k = 0; k < boxes.size(); ++k) {
      if (ref[k] != int(r_i)) continue;
      best_dev = std::min(best_dev, r.swarms[k].best_f);
      best_host = std::min(best_host, h.swarms[k].best_f);
    }
    // The best device value is a real value of the CPU objective at its pose ...
    size_t at = 0;
    for (size_t k = 0; k < boxes.size(); ++k)
      if (ref[k] == int(r_i) && r.swarms[k].best_f == best_dev) at = k;
    const double again = CpuObjective(*cpu, o, {r.swarms[at].best_x}, {ref[at]}, 1)[0];
    EXPECT_NEAR(again, best_dev, 2.0 / double(cpu->ReferencePoints(int(r_i))) + 1e-5)
        << "reference " << r_i;
    // ... as good as the host loop's (the same search from the same particles; rounding only
    // steers the swarms apart after a while) and about as good as the true pose's.
    const double truth =
        CpuObjective(*cpu, o, {optim::EncodeRigid(s.truth[r_i])}, {int(r_i)}, 1)[0];
    EXPECT_LE(best_dev, best_host + 0.05) << "reference " << r_i;
    EXPECT_LE(best_dev, truth + 0.05) << "reference " << r_i;
    std::printf("reference %zu: device best %.4f, host best %.4f, true pose %.4f\n", r_i, best_dev,
                best_host, truth);
  }
}

INSTANTIATE_TEST_SUITE_P(Engines, SceneObjectiveTest,
                         ::testing::Values(DeviceKind::kOpenCL, DeviceKind::kCuda),
                         [](const ::testing::TestParamInfo<DeviceKind>& i) {
                           return std::string(i.param == DeviceKind::kCuda ? "cuda" : "opencl");
                         });

}  // namespace
}  // namespace evorec::resident
