// The recognizer's device_loop option: with an OpenCL / CUDA field backend the search runs on the
// device (src/resident) and still picks the right model and pose of a transformed copy.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "core/metrics.h"
#include "fitness/backend.h"
#include "optim/encoding.h"
#include "recognize/recognizer.h"
#include "resident/resident.h"

namespace evorec::recognize {
namespace {

io::Model Blob(const std::string& name, uint32_t seed, const Eigen::Vector3d& axes) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  io::Model m;
  m.name = name;
  for (int i = 0; i < 1500; ++i) {
    Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double knob = std::max(0.0, d.dot(Eigen::Vector3d(1, 1, 1).normalized()) - 0.6);
    m.cloud.points.push_back((0.05 * (1 + 2.0 * knob) * axes.cwiseProduct(d) + Eigen::Vector3d(0.3, 0, 0)).cast<float>());
  }
  m.centroid = Centroid(m.cloud.points);
  m.diameter = Diameter(m.cloud.points);
  return m;
}

TEST(RecognizerDeviceLoop, FindsTheTransformedCopy) {
  for (fitness::BackendKind kind : {fitness::BackendKind::kOpenCL, fitness::BackendKind::kCuda}) {
    const resident::DeviceKind dk =
        kind == fitness::BackendKind::kCuda ? resident::DeviceKind::kCuda : resident::DeviceKind::kOpenCL;
    if (!resident::EngineAvailable(dk)) continue;
    io::ModelDatabase db;
    db.folder = "synthetic";
    db.models.push_back(Blob("long", 1, {1.0, 0.6, 0.4}));
    db.models.push_back(Blob("round", 2, {0.8, 0.8, 0.7}));
    fitness::BackendOptions bo;
    bo.kind = kind;
    bo.strategy = fitness::Strategy::kField;
    std::unique_ptr<fitness::Backend> backend = fitness::CreateBackend(bo);
    RecognizerOptions options;
    options.device_loop = true;
    options.swarms = 3;
    options.search.population = 32;
    Recognizer recognizer(db, *backend, options);
    Pose truth = optim::DecodeRigid({0.6, 0.2, 0.9, 0, 0, 0});
    truth.t = db.models[0].centroid - truth.R * db.models[0].centroid + Eigen::Vector3d(0.02, -0.01, 0.5);
    Cloud target;
    for (const Point& p : db.models[0].cloud.points) target.points.push_back((truth * p.cast<double>()).cast<float>());
    const RecognizeResult r = recognizer.Recognize(target);
    ASSERT_EQ(r.candidates.size(), 2u);
    EXPECT_TRUE(r.device_loop) << backend->name();
    EXPECT_EQ(r.candidates[0].model, "long") << backend->name();
    EXPECT_LT(RotationErrorDeg(r.candidates[0].pose, truth), 2.0) << backend->name();
    EXPECT_LT((r.candidates[0].pose.t - truth.t).norm(), 0.002) << backend->name();
    EXPECT_EQ(r.generations, options.search.generations);
  }
}

}  // namespace
}  // namespace evorec::recognize
