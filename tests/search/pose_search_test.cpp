// PoseSearch: the host loop is optim::Optimize over the backend (same bits as writing the loop
// by hand), custom objectives see each swarm's reference, and the factory falls back to the host
// loop with a reason, or runs the device loop where there is one (OpenCL here, CUDA on the GPU).
#include "search/pose_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "optim/encoding.h"

namespace evorec::search {
namespace {

Cloud Blob(unsigned seed, Eigen::Vector3d axes) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Cloud c;
  for (int i = 0; i < 600; ++i)
    c.points.push_back(
        Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized().cwiseProduct(axes).cast<float>());
  return c;
}

struct Fixture {
  std::unique_ptr<fitness::Backend> backend;
  std::vector<Cloud> refs = {Blob(1, {0.05, 0.03, 0.02}), Blob(2, {0.04, 0.04, 0.01})};
  Cloud target;
  SearchRequest request;
  explicit Fixture(fitness::BackendKind kind) {
    fitness::BackendOptions bo;
    bo.kind = kind;
    backend = fitness::CreateBackend(bo);
    Pose truth = Pose::FromAxisAngle({0.2, -0.1, 0.3}, {0.01, -0.02, 0.015});
    for (const Point& p : refs[0].points)
      target.points.push_back((truth * p.cast<double>()).cast<float>());
    request.params = optim::Params::Defaults(optim::Method::kPsoGlobal);
    request.params.population = 16;
    request.params.generations = 15;
    request.params.seed = 5;
    request.boxes.assign(4, optim::RigidBox(0.1));
    request.swarm_reference = {0, 0, 1, 1};
  }
};

TEST(PoseSearch, HostLoopIsOptimizeOverTheBackend) {
  Fixture f(fitness::BackendKind::kCpu);
  const std::unique_ptr<PoseSearch> s = CreateHostSearch(*f.backend);
  EXPECT_EQ(s->name(), "host");
  for (const Cloud& r : f.refs) s->AddReference(r);
  s->SetTarget(f.target);
  const SearchResult got = s->Run(f.request);
  EXPECT_FALSE(got.device_loop);
  // The loop by hand.
  std::vector<fitness::PoseQuery> q;
  std::vector<float> v;
  const optim::RunResult want = optim::Optimize(
      f.request.params, f.request.boxes,
      [&](const std::vector<optim::Vec>& x, std::vector<double>& out) {
        q.resize(x.size());
        for (size_t i = 0; i < x.size(); ++i)
          q[i] = fitness::QueryFor(f.request.swarm_reference[i / 16], optim::DecodeRigid(x[i]));
        f.backend->EvaluateTargetCentric(q, v);
        out.assign(v.begin(), v.end());
      });
  ASSERT_EQ(got.run.swarms.size(), 4u);
  ASSERT_EQ(got.best.size(), 4u);
  for (size_t s_i = 0; s_i < 4; ++s_i) {
    EXPECT_EQ(got.run.swarms[s_i].best_f, want.swarms[s_i].best_f);
    EXPECT_EQ(got.run.swarms[s_i].best_x, want.swarms[s_i].best_x);
    EXPECT_EQ(got.best[s_i].t, optim::DecodeRigid(want.swarms[s_i].best_x).t);
  }
  EXPECT_EQ(got.run.evaluations, want.evaluations);
  // Reference 0 is the one posed into the target: its swarms fit far better.
  EXPECT_LT(std::min(got.run.swarms[0].best_f, got.run.swarms[1].best_f),
            std::min(got.run.swarms[2].best_f, got.run.swarms[3].best_f));
}

TEST(PoseSearch, CustomObjectiveSeesEachSwarmsReference) {
  Fixture f(fitness::BackendKind::kCpu);
  const std::unique_ptr<PoseSearch> s = CreateHostSearch(*f.backend);
  for (const Cloud& r : f.refs) s->AddReference(r);
  s->SetTarget(f.target);
  size_t calls = 0, wrong = 0;
  // Distance of the pose's translation from a reference-specific point.
  f.request.objective = [&](const std::vector<fitness::PoseQuery>& qs,
                            const std::vector<int>& swarm, std::vector<double>& out) {
    ++calls;
    out.resize(qs.size());
    for (size_t i = 0; i < qs.size(); ++i) {
      wrong += qs[i].reference != f.request.swarm_reference[size_t(swarm[i])];
      const double goal = qs[i].reference == 0 ? 0.05 : -0.05;
      out[i] = std::pow(qs[i].t[0] - goal, 2) + std::pow(qs[i].t[1], 2) + std::pow(qs[i].t[2], 2);
    }
  };
  const SearchResult r = s->Run(f.request);
  EXPECT_GT(calls, 0u);
  EXPECT_EQ(wrong, 0u);
  EXPECT_NEAR(r.best[0].t.x(), 0.05, 0.01);
  EXPECT_NEAR(r.best[3].t.x(), -0.05, 0.01);
}

// A reference with normals (the scene objective's visibility test needs them).
Cloud WithNormals(const Cloud& c) {
  Cloud out = c;
  for (const Point& p : c.points) out.normals.push_back(p.normalized());
  return out;
}

fitness::SceneObjective SceneOf(const Eigen::Vector3f& viewpoint) {
  fitness::SceneObjective o;
  o.options.tau = 0.01f;
  o.options.visibility = true;
  for (int a = 0; a < 3; ++a) o.options.viewpoint[a] = viewpoint[a];
  o.divisor = 0.01 * 0.01;
  return o;
}

TEST(PoseSearch, SceneObjectiveOnTheHostIsTheDetectorsFormula) {
  Fixture f(fitness::BackendKind::kCpu);
  for (const Cloud& r : f.refs) f.backend->AddReference(WithNormals(r));
  f.backend->SetTarget(f.target);
  const std::unique_ptr<PoseSearch> s = CreateHostSearch(*f.backend);
  SearchRequest scene = f.request;
  scene.params.population = 32;
  scene.params.generations = 60;
  scene.scene = SceneOf({0.0f, 0.0f, -1.0f});
  const SearchResult got = s->Run(scene);
  // The same objective written out as a custom one (the detector's propose stage).
  SearchRequest custom = scene;
  custom.scene.reset();
  std::vector<float> fit;
  std::vector<uint32_t> inl;
  custom.objective = [&](const std::vector<fitness::PoseQuery>& q, const std::vector<int>&,
                         std::vector<double>& out) {
    f.backend->EvaluateReferenceCentric(q, scene.scene->options, fit, inl);
    out.resize(q.size());
    for (size_t k = 0; k < q.size(); ++k)
      out[k] = double(fit[k]) / scene.scene->divisor -
               double(inl[k]) / double(f.refs[size_t(q[k].reference)].size());
  };
  const SearchResult want = s->Run(custom);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(got.run.swarms[i].best_f, want.run.swarms[i].best_f);
    EXPECT_EQ(got.run.swarms[i].best_x, want.run.swarms[i].best_x);
  }
  EXPECT_LT(got.run.swarms[0].best_f, -0.2);  // reference 0 lies in the target: inliers
}

TEST(PoseSearch, SceneObjectiveRunsOnTheDeviceLoop) {
  std::unique_ptr<Fixture> dev;
  try {
    dev = std::make_unique<Fixture>(fitness::BackendKind::kOpenCL);
  } catch (const Error& e) {
    GTEST_SKIP() << "no OpenCL device: " << e.what();
  }
  PoseSearchOptions o;
  o.params = dev->request.params;
  o.device_loop = true;
  std::string note;
  const std::unique_ptr<PoseSearch> s = CreatePoseSearch(*dev->backend, o, &note);
  if (s->name() != "device") GTEST_SKIP() << note;
  for (const Cloud& r : dev->refs) dev->backend->AddReference(WithNormals(r));
  dev->backend->SetTarget(dev->target);
  Fixture cpu(fitness::BackendKind::kCpu);
  for (const Cloud& r : cpu.refs) cpu.backend->AddReference(WithNormals(r));
  cpu.backend->SetTarget(cpu.target);
  SearchRequest r = dev->request;
  r.params.population = 32;
  r.params.generations = 60;
  r.scene = SceneOf({0.0f, 0.0f, -1.0f});
  bool host_objective_called = false;
  r.objective = [&](const std::vector<fitness::PoseQuery>&, const std::vector<int>&,
                    std::vector<double>&) {
    host_objective_called = true;  // the device loop runs `scene` instead
  };
  const SearchResult got = s->Run(r);
  EXPECT_TRUE(got.device_loop);
  EXPECT_FALSE(host_objective_called);
  r.objective = nullptr;
  const SearchResult h = CreateHostSearch(*cpu.backend)->Run(r);
  // One search on two devices (rounding steers single swarms apart): per reference, the device's
  // best swarm does as well as the host's (tests/resident checks the values themselves).
  for (int ref = 0; ref < 2; ++ref) {
    const double d = std::min(got.run.swarms[2 * ref].best_f, got.run.swarms[2 * ref + 1].best_f);
    const double w = std::min(h.run.swarms[2 * ref].best_f, h.run.swarms[2 * ref + 1].best_f);
    EXPECT_TRUE(std::isfinite(d));
    EXPECT_LE(d, w + 0.05) << "reference " << ref;
  }
}

TEST(PoseSearch, FactoryFallsBackWithAReasonOrRunsOnTheDevice) {
  Fixture cpu(fitness::BackendKind::kCpu);
  PoseSearchOptions o;
  o.params = cpu.request.params;
  std::string note = "x";
  EXPECT_EQ(CreatePoseSearch(*cpu.backend, o, &note)->name(), "host");
  EXPECT_TRUE(note.empty());  // not asked for
  o.device_loop = true;
  EXPECT_EQ(CreatePoseSearch(*cpu.backend, o, &note)->name(), "host");
  EXPECT_NE(note.find("host loop"), std::string::npos);

  std::unique_ptr<Fixture> dev;
  try {
    dev = std::make_unique<Fixture>(fitness::BackendKind::kOpenCL);
  } catch (const Error& e) {
    GTEST_SKIP() << "no OpenCL device: " << e.what();
  }
  const std::unique_ptr<PoseSearch> s = CreatePoseSearch(*dev->backend, o, &note);
  if (s->name() != "device") GTEST_SKIP() << note;
  for (const Cloud& r : dev->refs) s->AddReference(r);
  s->SetTarget(dev->target);
  const SearchResult r = s->Run(dev->request);
  EXPECT_TRUE(r.device_loop);
  ASSERT_EQ(r.best.size(), 4u);
  const std::unique_ptr<PoseSearch> host = CreateHostSearch(*cpu.backend);
  for (const Cloud& ref : cpu.refs) host->AddReference(ref);
  host->SetTarget(cpu.target);
  const SearchResult h = host->Run(cpu.request);
  for (size_t i = 0; i < 4; ++i) {  // the same search on another device: the same basin
    EXPECT_TRUE(std::isfinite(r.run.swarms[i].best_f));
    EXPECT_NEAR(r.run.swarms[i].best_f, h.run.swarms[i].best_f,
                0.2 * h.run.swarms[i].best_f + 1e-6);
  }
  // The backend holds the references too (the caller's exact ranking runs there).
  EXPECT_EQ(dev->backend->AddReference(dev->refs[0]), 2);
}

}  // namespace
}  // namespace evorec::search
