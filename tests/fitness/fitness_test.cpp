// Every backend x strategy against the double-precision oracle (oracle.h): exact within 1e-5
// relative, field within the derived per-point bound; inliers, visibility, edge cases, and the
// fitness landscape (minimum at the true pose, correlation with pose error).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numeric>

#include "core/error.h"
#include "fitness/backend.h"
#include "fitness/backends.h"
#include "oracle.h"

namespace evorec::fitness::test {
namespace {

struct Param {
  BackendKind kind;
  Strategy strategy;
  FieldBuild build = FieldBuild::kAuto;
  bool texture = false;  // CUDA field lookups through 3-D textures
};

std::string ParamName(const ::testing::TestParamInfo<Param>& info) {
  const char* k = info.param.kind == BackendKind::kCpu      ? "cpu"
                  : info.param.kind == BackendKind::kOpenCL ? "opencl"
                                                            : "cuda";
  return std::string(k) + (info.param.strategy == Strategy::kExact ? "_exact" : "_field") +
         (info.param.build == FieldBuild::kDevice ? "_devicebuilt" : "") +
         (info.param.texture ? "_texture" : "");
}

class FitnessTest : public ::testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    options_.kind = GetParam().kind;
    options_.strategy = GetParam().strategy;
    options_.field_build = GetParam().build;
    options_.texture = GetParam().texture;
    try {
      backend_ = CreateBackend(options_);
    } catch (const Error& e) {
      if (e.code() == ExitCode::kUnavailable) GTEST_SKIP() << "backend unavailable: " << e.what();
      throw;
    }
    seed_ = std::random_device{}();
    rng_.seed(seed_);
    std::cout << "[ seed     ] " << seed_ << " on " << backend_->name() << " / "
              << backend_->device() << "\n";
  }
  bool field() const { return GetParam().strategy == Strategy::kField; }

  // Object-like reference and a target that is a noisy, transformed part of it plus clutter.
  void MakeScene(int n_ref, int n_target, int clutter) {
    std::uniform_int_distribution<int> jitter(-37, 37);
    reference_ = RandomObject(rng_, n_ref + jitter(rng_), 0.2);
    other_ = RandomObject(rng_, n_ref / 2 + jitter(rng_), 0.15);
    truth_ = RandomRigid(rng_, 3.0, 0.1);
    Cloud moved = Transform(reference_, truth_);
    std::normal_distribution<double> noise(0, 0.001);
    std::uniform_real_distribution<double> box(-0.25, 0.25);
    target_ = Cloud{};
    for (int i = 0; i < n_target; ++i) {
      size_t k = std::uniform_int_distribution<size_t>(0, moved.size() - 1)(rng_);
      Eigen::Vector3f p = moved.points[k] + Eigen::Vector3f(noise(rng_), noise(rng_), noise(rng_));
      target_.points.push_back(p);
    }
    for (int i = 0; i < clutter; ++i) {
      target_.points.push_back(
          (truth_.t + Eigen::Vector3d(box(rng_), box(rng_), box(rng_))).cast<float>());
    }
    ASSERT_EQ(backend_->AddReference(reference_), 0);
    ASSERT_EQ(backend_->AddReference(other_), 1);
    backend_->SetTarget(target_);
  }
  // Poses near the truth (of reference 0) and anywhere (of reference 1).
  std::vector<PoseQuery> MakeQueries(int n) {
    std::vector<PoseQuery> q;
    for (int i = 0; i < n; ++i) {
      if (i % 3 == 2) {
        q.push_back(ToQuery(Compose(truth_, RandomRigid(rng_, 3.0, 0.05)), 1));
      } else {
        q.push_back(ToQuery(Compose(RandomRigid(rng_, 0.3, 0.02), truth_), 0));
      }
    }
    return q;
  }
  const Cloud& Ref(int i) const { return i == 0 ? reference_ : other_; }

  BackendOptions options_;
  std::unique_ptr<Backend> backend_;
  unsigned seed_ = 0;
  std::mt19937 rng_;
  Cloud reference_, other_, target_;
  Rigid truth_;
};

TEST_P(FitnessTest, TargetCentricMatchesOracle) {
  MakeScene(700, 500, 40);
  std::vector<PoseQuery> queries = MakeQueries(12);
  std::vector<float> fitness;
  backend_->EvaluateTargetCentric(queries, fitness);
  ASSERT_EQ(fitness.size(), queries.size());
  for (size_t j = 0; j < queries.size(); ++j) {
    const Cloud& ref = Ref(queries[j].reference);
    if (!field()) {
      double want = TargetCentric(ref, target_, queries[j]);
      EXPECT_NEAR(fitness[j], want, 1e-5 * want) << "query " << j;
      continue;
    }
    // Field: the mean of the per-point bounds, in the reference's frame (x = M^-1 p).
    FieldInfo info = backend_->ReferenceField(queries[j].reference);
    ASSERT_GT(info.voxel, 0.0f);
    Rigid m = FromQuery(queries[j]);
    std::vector<Eigen::Vector3d> cloud = Widen(ref);
    double lo = 0, hi = 0, exact = 0;
    for (const auto& p : target_.points) {
      Eigen::Vector3d x = m.R.transpose() * (p.cast<double>() - m.t);
      Slack s = FieldSlack(x, cloud, info, GetParam().texture);
      lo += s.lower;
      hi += s.upper;
      exact += s.exact;
    }
    double n = static_cast<double>(target_.size());
    EXPECT_GE(fitness[j], (exact + lo) / n) << "query " << j;
    EXPECT_LE(fitness[j], (exact + hi) / n) << "query " << j;
  }
}

TEST_P(FitnessTest, ExactTargetCentricMatchesOracleWhateverTheStrategy) {
  MakeScene(700, 500, 40);
  std::vector<PoseQuery> queries = MakeQueries(12);
  std::vector<float> fitness;
  backend_->EvaluateTargetCentric(queries,
                                  fitness);  // a field call first: fields built, textures made
  std::vector<float> distance(queries.size());
  for (size_t j = 0; j < queries.size(); ++j)
    distance[j] = queries[j].reference == 0 ? 0.004f : 0.01f;
  std::vector<uint32_t> inliers;
  backend_->EvaluateTargetCentricExact(queries, fitness, &distance, &inliers);
  ASSERT_EQ(fitness.size(), queries.size());
  ASSERT_EQ(inliers.size(), queries.size());
  for (size_t j = 0; j < queries.size(); ++j) {
    const double want = TargetCentric(Ref(queries[j].reference), target_, queries[j]);
    EXPECT_NEAR(fitness[j], want, 1e-5 * want) << "query " << j;
    // Inliers: target points within the distance of the posed reference (float rounding may
    // move a point lying on the boundary).
    const Rigid m = FromQuery(queries[j]);
    const std::vector<Eigen::Vector3d> ref = Widen(Ref(queries[j].reference));
    int count = 0;
    for (const auto& p : target_.points) {
      count += NearestD2(m.R.transpose() * (p.cast<double>() - m.t), ref) <=
               double(distance[j]) * distance[j];
    }
    EXPECT_NEAR(double(inliers[j]), count, 1.0) << "query " << j;
  }
}

TEST_P(FitnessTest, ReferenceCentricMatchesOracleWithInliersAndVisibility) {
  MakeScene(600, 900, 300);
  std::vector<PoseQuery> queries = MakeQueries(12);
  for (bool visibility : {false, true}) {
    ReferenceCentricOptions o;
    o.tau = 0.004f;
    o.visibility = visibility;
    // A viewpoint 1 m from the object, so about half of each posed reference faces it.
    for (int i = 0; i < 3; ++i)
      o.viewpoint[i] = static_cast<float>(truth_.t[i] + (i == 2 ? 1.0 : 0.0));
    std::vector<float> fitness;
    std::vector<uint32_t> inliers;
    backend_->EvaluateReferenceCentric(queries, o, fitness, inliers);
    ASSERT_EQ(fitness.size(), queries.size());
    ASSERT_EQ(inliers.size(), queries.size());
    int compared = 0;
    for (size_t j = 0; j < queries.size(); ++j) {
      const Cloud& ref = Ref(queries[j].reference);
      RefResult want = ReferenceCentric(ref, target_, queries[j], o);
      if (!field()) {
        if (want.ambiguous) continue;  // a point on the visibility or tau edge
        ++compared;
        EXPECT_NEAR(fitness[j], want.fitness, 1e-5 * want.fitness)
            << "query " << j << " vis " << visibility;
        EXPECT_EQ(inliers[j], want.inliers) << "query " << j << " vis " << visibility;
        continue;
      }
      // Field: rho is monotone and 1-Lipschitz, so the per-point bounds carry over; an inlier
      // can flip only where the bound straddles tau^2.
      FieldInfo info = backend_->TargetField();
      ASSERT_GT(info.voxel, 0.0f);
      Rigid m = FromQuery(queries[j]);
      std::vector<Eigen::Vector3d> scene = Widen(target_);
      Eigen::Vector3d v(o.viewpoint[0], o.viewpoint[1], o.viewpoint[2]);
      double tau2 = double(o.tau) * o.tau, lo = 0, hi = 0, sum = 0;
      int visible = 0, sure_in = 0, maybe_in = 0;
      bool edge = false;
      for (size_t i = 0; i < ref.size(); ++i) {
        Eigen::Vector3d x = m.R * ref.points[i].cast<double>() + m.t;
        if (visibility) {
          double dot = (m.R * ref.normals[i].cast<double>()).dot(v - x);
          if (std::abs(dot) < 1e-4 * (v - x).norm()) edge = true;
          if (dot <= 0) continue;
        }
        Slack s = FieldSlack(x, scene, info, GetParam().texture);
        ++visible;
        sum += std::min(s.exact, tau2);
        lo += s.lower;
        hi += s.upper;
        sure_in += s.exact + s.upper <= tau2;
        maybe_in += s.exact + s.lower <= tau2;
      }
      if (edge) continue;
      ++compared;
      ASSERT_GT(visible, 0);
      EXPECT_GE(fitness[j], (sum + lo) / visible) << "query " << j;
      EXPECT_LE(fitness[j], (sum + hi) / visible) << "query " << j;
      EXPECT_GE(static_cast<int>(inliers[j]), sure_in) << "query " << j;
      EXPECT_LE(static_cast<int>(inliers[j]), maybe_in) << "query " << j;
    }
    EXPECT_GE(compared, 8) << "too many poses on a visibility/tau edge";
  }
}

TEST_P(FitnessTest, NoVisiblePointGivesWorstFitness) {
  Cloud ref;
  for (int i = 0; i < 50; ++i) {
    ref.points.emplace_back(0.001f * i, 0.0005f * i, 0.0f);
    ref.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  Cloud scene = ref;
  backend_->AddReference(ref);
  backend_->SetTarget(scene);
  ReferenceCentricOptions o;
  o.tau = 0.01f;
  o.visibility = true;
  o.viewpoint[2] = -1.0f;  // behind every normal
  std::vector<float> fitness;
  std::vector<uint32_t> inliers;
  backend_->EvaluateReferenceCentric({PoseQuery{}}, o, fitness, inliers);
  EXPECT_FLOAT_EQ(fitness[0], o.tau * o.tau);
  EXPECT_EQ(inliers[0], 0u);
  o.viewpoint[2] = 1.0f;  // in front: all visible, all inliers, fitness ~0
  backend_->EvaluateReferenceCentric({PoseQuery{}}, o, fitness, inliers);
  EXPECT_EQ(inliers[0], 50u);
  EXPECT_LT(fitness[0], 0.1f * o.tau * o.tau);
}

double Pearson(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = std::accumulate(a.begin(), a.end(), 0.0) / a.size();
  double mb = std::accumulate(b.begin(), b.end(), 0.0) / b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST_P(FitnessTest, MinimumAtTruePoseAndGrowsWithPoseError) {
  reference_ = RandomObject(rng_, 800, 0.2);
  truth_ = RandomRigid(rng_, 3.0, 0.2);
  backend_->AddReference(reference_);
  backend_->SetTarget(Transform(reference_, truth_));
  std::vector<PoseQuery> queries = {ToQuery(truth_, 0)};
  std::vector<double> add;
  for (int i = 0; i < 80; ++i) {
    Rigid p = Compose(truth_, RandomRigid(rng_, 0.6, 0.05));
    double e = 0;
    for (const auto& q : reference_.points)
      e += (p.R * q.cast<double>() + p.t - (truth_.R * q.cast<double>() + truth_.t)).norm();
    add.push_back(e / reference_.size());
    queries.push_back(ToQuery(p, 0));
  }
  std::vector<float> fitness;
  backend_->EvaluateTargetCentric(queries, fitness);
  std::vector<double> f(fitness.begin() + 1, fitness.end());
  for (size_t i = 0; i < f.size(); ++i) {
    if (add[i] > 0.005) {
      EXPECT_LT(fitness[0], f[i]) << "perturbation " << i << " (ADD " << add[i]
                                  << " m) beats the true pose";
    }
  }
  double r = Pearson(f, add);
  std::vector<double> add2(add.size());
  for (size_t i = 0; i < add.size(); ++i) add2[i] = add[i] * add[i];
  double r2 = Pearson(f, add2);
  std::cout << "[ pearson  ] fitness vs ADD r = " << r << ", fitness vs ADD^2 r = " << r2
            << ", F(true) = " << fitness[0] << "\n";
  EXPECT_GT(r, 0.5);
}

TEST_P(FitnessTest, EdgeCases) {
  Cloud one;
  one.points.emplace_back(0.01f, 0.02f, 0.03f);
  one.normals.emplace_back(0.0f, 0.0f, 1.0f);
  Cloud target;
  target.points.emplace_back(0.04f, 0.02f, 0.03f);
  EXPECT_EQ(backend_->AddReference(one), 0);
  backend_->SetTarget(target);
  std::vector<float> fitness;
  backend_->EvaluateTargetCentric({}, fitness);
  EXPECT_TRUE(fitness.empty());
  backend_->EvaluateTargetCentric({PoseQuery{}}, fitness);
  ASSERT_EQ(fitness.size(), 1u);
  // One point each, 3 cm apart (far outside the reference's tiny field box): exact is 9e-4.
  auto expect = [&](const Cloud& t, double want) {
    if (!field()) {
      EXPECT_NEAR(fitness[0], want, 1e-5 * want + 1e-12);
      return;
    }
    Slack s = FieldSlack(t.points[0].cast<double>(), Widen(one), backend_->ReferenceField(0),
                         GetParam().texture);
    EXPECT_GE(fitness[0], s.exact + s.lower);
    EXPECT_LE(fitness[0], s.exact + s.upper);
  };
  expect(target, 9e-4);
  PoseQuery bad;
  bad.reference = 3;
  try {
    backend_->EvaluateTargetCentric({bad}, fitness);
    FAIL() << "a query naming a missing reference must throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kSoftware);
  }
  EXPECT_THROW(backend_->AddReference(Cloud{}), Error);
  // Replacing the target many times must keep results right (the buffer compacts).
  for (int i = 0; i < 5; ++i) {
    Cloud t;
    t.points.emplace_back(0.01f, 0.02f + 0.01f * i, 0.03f);
    backend_->SetTarget(t);
    backend_->EvaluateTargetCentric({PoseQuery{}}, fitness);
    expect(t, 1e-4 * i * i);
  }
  EXPECT_GT(backend_->DeviceBytes(), 0u);
}

std::vector<Param> AllParams() {
  std::vector<Param> p;
  for (BackendKind k : {BackendKind::kCpu, BackendKind::kOpenCL, BackendKind::kCuda}) {
    for (Strategy s : {Strategy::kExact, Strategy::kField}) p.push_back({k, s});
  }
  // Fields computed by the kernel instead of the host's kd-tree (a GPU's default; forced on PoCL).
  p.push_back({BackendKind::kOpenCL, Strategy::kField, FieldBuild::kDevice});
  p.push_back({BackendKind::kCuda, Strategy::kField, FieldBuild::kAuto, true});
  return p;
}

// The recognizer ranks on the card only where on_gpu() says so.
TEST_P(FitnessTest, SaysWhetherItRunsOnAGpu) {
  if (GetParam().kind == BackendKind::kOpenCL)
    GTEST_SKIP() << "OpenCL: the driver's device type decides";
  EXPECT_EQ(backend_->on_gpu(), GetParam().kind == BackendKind::kCuda);
}

INSTANTIATE_TEST_SUITE_P(Backends, FitnessTest, ::testing::ValuesIn(AllParams()), ParamName);

TEST(FitnessFactory, AutoPicksAndSaysWhich) {
  std::string note;
  BackendOptions o;
  auto b = CreateBackend(o, &note);
  ASSERT_TRUE(b);
  EXPECT_NE(note.find("backend auto: " + b->name()), std::string::npos) << note;
  std::cout << "[ auto     ] " << note << "\n";
  // The pick must work: a cloud matched against itself. (Also lets PoCL's worker threads come
  // up before the process exits: LeakSanitizer's tracer crashed on threads still starting.)
  std::mt19937 rng(5);
  const Cloud c = RandomObject(rng, 300, 0.1);
  b->AddReference(c);
  b->SetTarget(c);
  std::vector<float> f;
  b->EvaluateTargetCentric({PoseQuery{}}, f);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_LT(f[0], 1e-4f);
  std::string pick;
  auto devices = ListDevices(&pick);
  EXPECT_FALSE(devices.empty());
  EXPECT_NE(pick.find(b->name()), std::string::npos) << pick;
  for (const auto& d : devices)
    std::cout << "[ device   ] " << d.backend << ": " << d.name << " — " << d.detail << "\n";
}

// Issue 18 item 3: an OpenCL device on the host's own cores (PoCL) is slower than the cpu backend
// on the same cores (evorec-bench recognize-cpu --opencl: 2.3x the CPU), so auto passes over it
// and its log line says why; where no CUDA GPU outranks both.
TEST(FitnessFactory, AutoPassesOverAnOpenClDeviceOnTheHost) {
#ifndef EVOREC_HAVE_OPENCL
  GTEST_SKIP() << "this build has no OpenCL";
#else
  std::string why;
  const std::vector<DeviceInfo> cl = ListOpenClDevices(&why);
  if (cl.empty() || !cl[0].on_host) GTEST_SKIP() << "no OpenCL device on the host's cores";
#ifdef EVOREC_HAVE_CUDA
  if (!ListCudaDevices(&why).empty()) GTEST_SKIP() << "a CUDA GPU: auto picks it first";
#endif
  std::string note;
  const std::unique_ptr<Backend> b = CreateBackend(BackendOptions{}, &note);
  EXPECT_EQ(b->kind(), BackendKind::kCpu) << note;
  EXPECT_EQ(note.rfind("backend auto: cpu (", 0), 0u) << note;
  EXPECT_NE(note.find("opencl: " + cl[0].name +
                      " runs on the host's cores, where the cpu backend is faster"),
            std::string::npos)
      << note;
  std::string pick;
  ListDevices(&pick);
  EXPECT_EQ(pick, "cpu");
#endif
}

}  // namespace
}  // namespace evorec::fitness::test

namespace evorec::fitness::test {
namespace {

TEST(FitnessField, CpuSimdLookupsEqualThePortableLoop) {
  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  std::cout << "[ seed     ] " << seed << "\n";
  Cloud ref = RandomObject(rng, 1500, 0.2), target;
  const Rigid truth = RandomRigid(rng, 3.0, 0.1);
  for (const auto& p : Transform(ref, truth).points)
    if (target.size() < 997)
      target.points.push_back(p);  // not a multiple of 8: a partial last group
  std::vector<PoseQuery> queries;
  for (int i = 0; i < 40; ++i) {  // near the truth, and far off (outside the field's box)
    queries.push_back(
        ToQuery(Compose(RandomRigid(rng, i < 30 ? 0.3 : 3.0, i < 30 ? 0.02 : 0.5), truth), 0));
  }
  // Reference-centric with the visibility test too (detect's swarms): the hidden points of a
  // pose count neither in the mean nor as inliers, in both loops.
  std::vector<float> f[2], g[2], gv[2];
  std::vector<uint32_t> in[2], inv[2];
  for (int simd = 0; simd < 2; ++simd) {
    BackendOptions o;
    o.kind = BackendKind::kCpu;
    o.simd = simd == 1;
    auto b = CreateBackend(o);
    b->AddReference(ref);
    b->SetTarget(target);
    b->EvaluateTargetCentric(queries, f[simd]);
    ReferenceCentricOptions rc;
    rc.tau = 0.01f;
    b->EvaluateReferenceCentric(queries, rc, g[simd], in[simd]);
    rc.visibility = true;
    rc.viewpoint[2] = 5.0f;
    b->EvaluateReferenceCentric(queries, rc, gv[simd], inv[simd]);
  }
  size_t partly_hidden = 0;
  for (size_t j = 0; j < queries.size(); ++j) {
    EXPECT_NEAR(f[1][j], f[0][j], 1e-6 * f[0][j]) << "query " << j;
    EXPECT_NEAR(g[1][j], g[0][j], 1e-6 * g[0][j]) << "query " << j;
    EXPECT_EQ(in[1][j], in[0][j]) << "query " << j;
    EXPECT_NEAR(gv[1][j], gv[0][j], 1e-6 * gv[0][j]) << "query " << j;
    EXPECT_EQ(inv[1][j], inv[0][j]) << "query " << j;
    partly_hidden += inv[0][j] < in[0][j];
  }
  EXPECT_GT(partly_hidden, 0u);  // the visibility test did hide points
}

// The CPU builds the scene's field for a reference-centric evaluation only out to the
// truncation's reach: the fitness and inliers are bit for bit those of a field exact everywhere
// (here: one first built for tau = 1 m, wider than the box), with and without visibility and
// SIMD, for poses near the truth and far off; a larger tau afterwards rebuilds it.
TEST(FitnessField, CpuSceneFieldOutToTheTruncationGivesTheExactFieldsAnswers) {
  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  std::cout << "[ seed     ] " << seed << "\n";
  Cloud ref = RandomObject(rng, 800, 0.2), target;
  const Rigid truth = RandomRigid(rng, 3.0, 0.1);
  target = Transform(ref, truth);
  target.normals.clear();
  Cloud other = RandomObject(rng, 600, 0.3);  // clutter beside the object
  for (const auto& p : other.points) target.points.push_back(p + Eigen::Vector3f(0.35f, 0, 0));
  std::vector<PoseQuery> queries;
  for (int i = 0; i < 60; ++i)
    queries.push_back(
        ToQuery(Compose(RandomRigid(rng, i < 40 ? 0.3 : 3.0, i < 40 ? 0.03 : 0.5), truth), 0));
  for (bool simd : {false, true})
    for (bool visibility : {false, true}) {
      SCOPED_TRACE(std::string(simd ? "simd" : "portable") + (visibility ? " visibility" : ""));
      ReferenceCentricOptions wide, narrow;
      wide.tau = 1.0f;
      narrow.tau = 0.01f;
      for (ReferenceCentricOptions* rc : {&wide, &narrow}) {
        rc->visibility = visibility;
        rc->viewpoint[2] = 2.0f;
      }
      BackendOptions o;
      o.kind = BackendKind::kCpu;
      o.simd = simd;
      auto exact = CreateBackend(o), reach = CreateBackend(o);
      for (auto* b : {&exact, &reach}) (*b)->AddReference(ref), (*b)->SetTarget(target);
      std::vector<float> fw, fe, fr, fr_wide;
      std::vector<uint32_t> iw, ie, ir, ir_wide;
      exact->EvaluateReferenceCentric(queries, wide, fw, iw);  // the field for 1 m: exact
      exact->EvaluateReferenceCentric(queries, narrow, fe, ie);
      reach->EvaluateReferenceCentric(queries, narrow, fr, ir);          // the field for 1 cm
      reach->EvaluateReferenceCentric(queries, wide, fr_wide, ir_wide);  // rebuilt
      for (size_t j = 0; j < queries.size(); ++j) {
        EXPECT_EQ(fr[j], fe[j]) << "query " << j;
        EXPECT_EQ(ir[j], ie[j]) << "query " << j;
        EXPECT_EQ(fr_wide[j], fw[j]) << "query " << j;
        EXPECT_EQ(ir_wide[j], iw[j]) << "query " << j;
      }
    }
}

TEST(FitnessField, MemoryTargetsOfTheIssue) {
  // A reference (~0.25 m) at the default resolution: <= 8 MiB.
  std::mt19937 rng(3);
  Cloud ref = RandomObject(rng, 2000, 0.25);
  BackendOptions o;
  o.kind = BackendKind::kCpu;
  o.strategy = Strategy::kField;
  auto b = CreateBackend(o);
  b->AddReference(ref);
  FieldInfo r = b->ReferenceField(0);
  std::cout << "[ field    ] reference " << r.dims[0] << "x" << r.dims[1] << "x" << r.dims[2]
            << " voxel " << r.voxel * 1e3 << " mm: " << r.bytes / 1048576.0 << " MiB\n";
  EXPECT_LE(r.bytes, size_t(8) << 20);
  // A scene filling 1 m^3 at 2 mm (with the margin): <= 1 GiB. Geometry only; building it is a
  // minute of CPU, which the benchmark, not the test, pays.
  o.field_voxel = 0.002f;
  auto s = CreateBackend(o);
  Cloud scene;
  for (int i = 0; i < 8; ++i)
    scene.points.emplace_back(float(i & 1), float((i >> 1) & 1), float(i >> 2));
  s->SetTarget(scene);
  FieldInfo t = s->TargetField();
  std::cout << "[ field    ] scene " << t.dims[0] << "x" << t.dims[1] << "x" << t.dims[2] << ": "
            << t.bytes / 1048576.0 << " MiB\n";
  EXPECT_LE(t.bytes, size_t(1) << 30);
}

TEST(FitnessField, OversizedFieldIsRefusedWith75) {
  BackendOptions o;
  o.kind = BackendKind::kCpu;
  o.strategy = Strategy::kField;
  o.field_voxel = 0.002f;
  auto b = CreateBackend(o);
  Cloud ref;
  ref.points.emplace_back(0.0f, 0.0f, 0.0f);
  Cloud scene;
  scene.points.emplace_back(0.0f, 0.0f, 0.0f);
  scene.points.emplace_back(3.0f, 3.0f, 3.0f);  // 27+ m^3 at 2 mm: ~16 GB
  b->AddReference(ref);
  b->SetTarget(scene);
  std::vector<float> f;
  std::vector<uint32_t> in;
  try {
    b->EvaluateReferenceCentric({PoseQuery{}}, ReferenceCentricOptions{}, f, in);
    FAIL() << "an oversized field must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kTempFail);
    EXPECT_NE(std::string(e.what()).find("bytes"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace evorec::fitness::test
