// The device loop against the host loop (optim::Optimize over the CPU field backend) with the same
// seed, on OpenCL (PoCL in CI) and CUDA (skipped without a GPU): the initial population exactly,
// the first generations to 1e-9 (double state) / 1e-4 (float state), the final bests closely;
// bounds, stopping rules, fused = split launches, graph replays, and a recognized pose.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "core/metrics.h"
#include "fitness/backend.h"
#include "optim/encoding.h"
#include "resident/resident.h"

namespace evorec::resident {
namespace {

constexpr float kVoxel = 0.002f;  // coarse fields keep the CPU field builds short

// A closed bumpy surface of n points, about `size` m across (asymmetric, so one pose is best).
Cloud Object(uint32_t seed, int n, double size) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d axes(1.0, 0.7, 0.45);
  Cloud c;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    // a knob towards (+x, +y, +z) and a ridge break every symmetry of the ellipsoid
    const double knob = std::max(0.0, d.dot(Eigen::Vector3d(1, 1, 1).normalized()) - 0.6);
    const double bump = 1 + 2.0 * knob + 0.1 * std::sin(5 * d.z() + 2 * d.x());
    c.points.push_back((0.5 * size * bump * axes.cwiseProduct(d)).cast<float>());
  }
  return c;
}

Cloud Transformed(const Cloud& c, const Pose& pose) {
  Cloud out;
  for (const Point& p : c.points) out.points.push_back((pose * p.cast<double>()).cast<float>());
  return out;
}

fitness::PoseQuery ToQuery(int reference, const optim::Vec& x) {
  const Pose pose = optim::DecodeRigid(x);
  fitness::PoseQuery q;
  q.reference = reference;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) q.R[3 * r + c] = float(pose.R(r, c));
    q.t[r] = float(pose.t[r]);
  }
  return q;
}

struct Scenario {
  std::vector<Cloud> refs;
  Cloud target;
  Pose truth;
};

Scenario MakeScenario() {
  Scenario s;
  s.refs = {Object(1, 800, 0.1), Object(2, 800, 0.08)};
  s.truth = optim::DecodeRigid({0.3, 0.7, 0.15, 0.02, -0.03, 0.01});
  s.target = Transformed(Object(3, 600, 0.1), s.truth);  // other samples of reference 0's surface
  // Object(3) and Object(1) share the surface formula, not the points.
  return s;
}

class ResidentTest : public ::testing::TestWithParam<DeviceKind> {
 protected:
  void SetUp() override {
    std::string why;
    if (!EngineAvailable(GetParam(), &why)) GTEST_SKIP() << "no device for the device loop: " << why;
    scenario_ = MakeScenario();
    engine_ = Make(EngineOptions::Launch::kAuto);
    fitness::BackendOptions bo;
    bo.kind = fitness::BackendKind::kCpu;
    bo.strategy = fitness::Strategy::kField;
    bo.field_voxel = kVoxel;
    host_ = fitness::CreateBackend(bo);
    for (const Cloud& r : scenario_.refs) host_->AddReference(r);
    host_->SetTarget(scenario_.target);
    double_state_ = engine_->device().find("float state") == std::string::npos;
  }
  std::unique_ptr<Engine> Make(EngineOptions::Launch launch, EngineOptions::Rows rows = EngineOptions::Rows::kAuto) {
    EngineOptions o;
    o.kind = GetParam();
    o.field_voxel = kVoxel;
    o.launch = launch;
    o.rows = rows;
    auto e = CreateEngine(o);
    for (const Cloud& r : scenario_.refs) e->AddReference(r);
    e->SetTarget(scenario_.target);
    return e;
  }
  // Boxes: `per_ref` swarms for each reference, box-major as the recognizer lays them out.
  void Boxes(int per_ref, std::vector<optim::Box>& boxes, std::vector<int>& ref) const {
    boxes.clear();
    ref.clear();
    for (int r = 0; r < 2; ++r) {
      for (int k = 0; k < per_ref; ++k) {
        boxes.push_back(optim::RigidBox(0.1));
        ref.push_back(r);
      }
    }
  }
  // The host loop over the CPU field backend; `last` receives the last evaluated points/values.
  optim::RunResult Host(const optim::Params& p, const std::vector<optim::Box>& boxes, const std::vector<int>& ref,
                        std::vector<optim::Vec>* last = nullptr, std::vector<double>* last_f = nullptr) {
    std::vector<fitness::PoseQuery> q;
    std::vector<float> values;
    auto batch = [&](const std::vector<optim::Vec>& x, std::vector<double>& f) {
      q.resize(x.size());
      for (size_t i = 0; i < x.size(); ++i) q[i] = ToQuery(ref[i / size_t(p.population)], x[i]);
      host_->EvaluateTargetCentric(q, values);
      f.assign(values.begin(), values.end());
      if (last) *last = x;
      if (last_f) *last_f = f;
    };
    return optim::Optimize(p, boxes, batch);
  }
  double PositionTolerance() const { return double_state_ ? 1e-9 : 1e-4; }

  Scenario scenario_;
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<fitness::Backend> host_;
  bool double_state_ = true;
};

const optim::Method kMethods[] = {optim::Method::kPsoGlobal, optim::Method::kPsoRing, optim::Method::kDe};

TEST_P(ResidentTest, InitialPopulationAndFirstGenerationsMatchTheHostLoop) {
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(2, boxes, ref);
  for (optim::Method m : kMethods) {
    for (int gens : {0, 1, 4}) {
      optim::Params p = optim::Params::Defaults(m);
      p.seed = 77;
      p.generations = gens;
      p.adaptive = gens == 4;  // jDE / inertia schedule too
      std::vector<optim::Vec> hx;
      std::vector<double> hf;
      const optim::RunResult host = Host(p, boxes, ref, &hx, &hf);
      const ResidentResult dev = engine_->Run(p, boxes, ref, true);
      ASSERT_EQ(dev.population.size(), hx.size());
      const double tol = gens == 0 && double_state_ ? 0.0 : PositionTolerance();
      double worst = 0, worst_f = 0;
      for (size_t k = 0; k < hx.size(); ++k) {
        for (int d = 0; d < optim::kDim; ++d) worst = std::max(worst, std::abs(dev.population[k][d] - hx[k][d]));
        worst_f = std::max(worst_f, std::abs(dev.population_f[k] - hf[k]) / std::max(1e-12, hf[k]));
      }
      EXPECT_LE(worst, tol) << optim::MethodName(m) << " after " << gens << " generations";
      EXPECT_LE(worst_f, 1e-5) << optim::MethodName(m) << " fitness after " << gens << " generations";
      for (size_t s = 0; s < boxes.size(); ++s) {
        ASSERT_EQ(dev.swarms[s].history.size(), host.swarms[s].history.size());
        EXPECT_NEAR(dev.swarms[s].best_f, host.swarms[s].best_f, 1e-5 * host.swarms[s].best_f);
      }
    }
  }
}

TEST_P(ResidentTest, FinalBestFitnessCloseToTheHostLoop) {
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(2, boxes, ref);
  for (optim::Method m : kMethods) {
    optim::Params p = optim::Params::Defaults(m);
    p.seed = 5;
    p.generations = 40;
    const optim::RunResult host = Host(p, boxes, ref);
    const ResidentResult dev = engine_->Run(p, boxes, ref);
    for (size_t s = 0; s < boxes.size(); ++s) {
      // float fitness sums in another order may flip a near-tie and part the trajectories, so
      // the final bests must agree to 2 % (or both be below (0.5 mm)^2), not bit for bit.
      const double a = dev.swarms[s].best_f, b = host.swarms[s].best_f;
      EXPECT_TRUE(std::abs(a - b) <= 0.02 * std::max(a, b) || std::max(a, b) < 2.5e-7)
          << optim::MethodName(m) << " swarm " << s << ": device " << a << ", host " << b;
      EXPECT_EQ(dev.swarms[s].generations, 40);
    }
    EXPECT_EQ(dev.evaluations, host.evaluations);
  }
}

TEST_P(ResidentTest, PositionsStayInTheirBoxes) {
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(2, boxes, ref);
  for (size_t s = 0; s < boxes.size(); ++s) {  // narrow, shifted boxes so the bounds are hit
    for (int d = 3; d < 6; ++d) {
      boxes[s].lower[d] = 0.01 * double(s);
      boxes[s].upper[d] = 0.01 * double(s) + 0.004;
    }
  }
  for (optim::Method m : kMethods) {
    optim::Params p = optim::Params::Defaults(m);
    p.generations = 12;
    const ResidentResult dev = engine_->Run(p, boxes, ref, true);
    for (size_t k = 0; k < dev.population.size(); ++k) {
      const optim::Box& b = boxes[k / size_t(p.population)];
      for (int d = 0; d < optim::kDim; ++d) {
        const double x = dev.population[k][d];
        EXPECT_GE(x, b.lower[d]);
        if (b.periodic[d]) {
          EXPECT_LT(x, b.upper[d]);
        } else {
          EXPECT_LE(x, b.upper[d]);
        }
      }
    }
  }
}

TEST_P(ResidentTest, StoppingRulesMatchTheHostLoop) {
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(2, boxes, ref);
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.generations = 30;
  p.stagnation_generations = 3;
  const optim::RunResult plain = Host(p, boxes, ref);
  p.fitness_threshold = plain.swarms[0].history[8];  // swarm 0 stops at generation 8 or before
  const optim::RunResult host = Host(p, boxes, ref);
  const ResidentResult dev = engine_->Run(p, boxes, ref);
  EXPECT_EQ(dev.generations, host.generations);
  for (size_t s = 0; s < boxes.size(); ++s) {
    EXPECT_EQ(dev.swarms[s].generations, host.swarms[s].generations) << "swarm " << s;
    ASSERT_EQ(dev.swarms[s].history.size(), host.swarms[s].history.size());
  }
  EXPECT_LE(dev.swarms[0].generations, 8);
}

TEST_P(ResidentTest, ANewTargetPerRunKeepsTheDeviceBuffers) {
  // As the recognizer does: a new target before every run. The clouds and fields buffer has
  // headroom, so it must not be reallocated (and everything re-uploaded) each time.
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(1, boxes, ref);
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.generations = 3;
  engine_->Run(p, boxes, ref);
  const size_t bytes = engine_->DeviceBytes();
  for (int i = 0; i < 6; ++i) {
    engine_->SetTarget(Transformed(Object(10 + i, 600, 0.1), scenario_.truth));
    const ResidentResult r = engine_->Run(p, boxes, ref);
    EXPECT_TRUE(std::isfinite(r.swarms[0].best_f));
    EXPECT_EQ(engine_->DeviceBytes(), bytes) << "run " << i;
  }
}

TEST_P(ResidentTest, LaunchShapesAndReplaysAgree) {
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(2, boxes, ref);
  auto fused = Make(EngineOptions::Launch::kFused, EngineOptions::Rows::kOff);
  auto split = Make(EngineOptions::Launch::kSplit, EngineOptions::Rows::kOff);
  for (optim::Method m : kMethods) {
    optim::Params p = optim::Params::Defaults(m);
    p.generations = 10;
    p.seed = 9;
    const ResidentResult a = fused->Run(p, boxes, ref);
    const ResidentResult b = split->Run(p, boxes, ref);
    const ResidentResult again = fused->Run(p, boxes, ref);  // a CUDA graph replay
    const ResidentResult dflt = engine_->Run(p, boxes, ref);  // OpenCL on a CPU: per-particle eval
    p.seed = 10;
    const ResidentResult other = fused->Run(p, boxes, ref);  // replay with new inputs
    bool differs = false;
    for (size_t s = 0; s < boxes.size(); ++s) {
      // same partial sums in the same order: bit for bit
      EXPECT_EQ(a.swarms[s].best_f, b.swarms[s].best_f);
      EXPECT_EQ(a.swarms[s].best_x, b.swarms[s].best_x);
      EXPECT_EQ(a.swarms[s].history, again.swarms[s].history);
      // another summation order: float rounding only
      EXPECT_NEAR(dflt.swarms[s].best_f, a.swarms[s].best_f, 1e-5 * a.swarms[s].best_f);
      differs = differs || other.swarms[s].best_x != a.swarms[s].best_x;
    }
    EXPECT_TRUE(differs) << "another seed must give another run";
  }
}

TEST_P(ResidentTest, RecognizesTheTransformedCopy) {
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(4, boxes, ref);
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.population = 32;
  p.generations = 90;
  const ResidentResult dev = engine_->Run(p, boxes, ref);
  double best[2] = {1e30, 1e30};
  optim::Vec best_x[2];
  for (size_t s = 0; s < boxes.size(); ++s) {
    if (dev.swarms[s].best_f < best[ref[s]]) {
      best[ref[s]] = dev.swarms[s].best_f;
      best_x[ref[s]] = dev.swarms[s].best_x;
    }
  }
  EXPECT_LT(best[0], best[1]) << "the transformed reference must fit best";
  const Pose found = optim::DecodeRigid(best_x[0]);
  EXPECT_LT(RotationErrorDeg(found, scenario_.truth), 5.0);
  EXPECT_LT((found.t - scenario_.truth.t).norm(), 0.004);
}

TEST_P(ResidentTest, TextureLookupsFindThePoseToo) {
  if (GetParam() != DeviceKind::kCuda) GTEST_SKIP() << "3-D textures are the CUDA engine's option";
  // fused / split x float / half, then split half with 2 and 3 chunks per eval block
  for (int variant = 0; variant < 6; ++variant) {
  SCOPED_TRACE(variant);
  EngineOptions o;
  o.kind = DeviceKind::kCuda;
  o.field_voxel = kVoxel;
  o.texture = true;
  o.texture_half = variant >= 2;
  o.launch = variant % 2 || variant >= 4 ? EngineOptions::Launch::kSplit : EngineOptions::Launch::kFused;
  o.tex_merge = variant >= 4 ? variant - 2 : 0;
  auto e = CreateEngine(o);
  for (const Cloud& r : scenario_.refs) e->AddReference(r);
  e->SetTarget(scenario_.target);
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(4, boxes, ref);
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.population = 32;
  p.generations = 90;
  const ResidentResult dev = e->Run(p, boxes, ref);
  size_t best = 0;
  for (size_t s = 0; s < boxes.size(); ++s) {
    if (dev.swarms[s].best_f < dev.swarms[best].best_f) best = s;
  }
  EXPECT_EQ(ref[best], 0);
  const Pose found = optim::DecodeRigid(dev.swarms[best].best_x);
  EXPECT_LT(RotationErrorDeg(found, scenario_.truth), 5.0);
  EXPECT_LT((found.t - scenario_.truth.t).norm(), 0.004);
  }
}

TEST_P(ResidentTest, AnEngineOnABackendSharesItsCloudsAndAnswersTheSame) {
  fitness::BackendOptions bo;
  bo.kind = GetParam();
  bo.strategy = fitness::Strategy::kField;
  bo.field_voxel = kVoxel;
  bo.field_build = fitness::FieldBuild::kHost;  // as the stand-alone engine's own backend
  auto backend = fitness::CreateBackend(bo);
  for (const Cloud& r : scenario_.refs) backend->AddReference(r);
  backend->SetTarget(scenario_.target);
  EngineOptions o;
  o.launch = EngineOptions::Launch::kFused;
  o.rows = EngineOptions::Rows::kOff;
  auto shared = CreateEngine(*backend, o);
  auto alone = Make(EngineOptions::Launch::kFused, EngineOptions::Rows::kOff);
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(2, boxes, ref);
  optim::Params p = optim::Params::Defaults(optim::Method::kDe);
  p.generations = 8;
  const ResidentResult a = shared->Run(p, boxes, ref);
  const ResidentResult b = alone->Run(p, boxes, ref);
  for (size_t s = 0; s < boxes.size(); ++s) {
    EXPECT_EQ(a.swarms[s].best_x, b.swarms[s].best_x);
    EXPECT_EQ(a.swarms[s].history, b.swarms[s].history);
  }
  // One copy of the clouds and fields: the engine adds only its swarm state to the backend's.
  EXPECT_GT(shared->DeviceBytes(), backend->DeviceBytes());
  EXPECT_LT(shared->DeviceBytes() - backend->DeviceBytes(), backend->DeviceBytes());
  // A reference added to the backend is the engine's next one, and a target set through the
  // engine is the backend's.
  EXPECT_EQ(backend->AddReference(scenario_.refs[0]), 2);
  shared->SetTarget(scenario_.target);
  std::vector<float> f;
  backend->EvaluateTargetCentric({fitness::QueryFor(2, scenario_.truth)}, f);
  EXPECT_LT(f[0], 1e-5);
  ref.assign(boxes.size(), 2);
  const ResidentResult c = shared->Run(p, boxes, ref);
  EXPECT_TRUE(std::isfinite(c.swarms[0].best_f));
  // The CPU backend has no device loop.
  bo.kind = fitness::BackendKind::kCpu;
  auto cpu = fitness::CreateBackend(bo);
  try {
    CreateEngine(*cpu, o);
    FAIL() << "a cpu backend must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUnavailable);
  }
}

TEST_P(ResidentTest, RejectsWhatItCannotRun) {
  std::vector<optim::Box> boxes;
  std::vector<int> ref;
  Boxes(1, boxes, ref);
  optim::Params p = optim::Params::Defaults(optim::Method::kDe);
  p.polish_iterations = 10;
  try {
    engine_->Run(p, boxes, ref);
    FAIL() << "polish must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("polish"), std::string::npos) << e.what();
  }
  p.polish_iterations = 0;
  ref[1] = 7;
  EXPECT_THROW(engine_->Run(p, boxes, ref), Error);
}

INSTANTIATE_TEST_SUITE_P(Engines, ResidentTest, ::testing::Values(DeviceKind::kOpenCL, DeviceKind::kCuda),
                         [](const ::testing::TestParamInfo<DeviceKind>& i) {
                           return std::string(i.param == DeviceKind::kCuda ? "cuda" : "opencl");
                         });

}  // namespace
}  // namespace evorec::resident
