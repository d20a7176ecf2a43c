// The detector on the real Kinect scan of ../shared/data/pcl-kinect (skipped when absent), on
// its image grid as evorec detect reads it: the milk carton, moved by a rigid transform, must be
// found where it was cropped from, and nothing else.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/metrics.h"
#include "detect/detector.h"
#include "fitness/backend.h"
#include "io/cloud_io.h"

namespace evorec::detect {
namespace {

// The model file's frame: the crop moved away by T; the truth pose is then T^-1.
const Pose kMoved =
    Pose::FromAxisAngle(Eigen::Vector3d(0.4, -1.1, 0.7), Eigen::Vector3d(0.3, -0.2, 0.5));

// Detects the moved milk carton in the Kinect scene with `o`'s verification and selection (the
// scene options are the CLI example's); expects the carton at its truth and nothing else.
void ExpectOnlyTheCarton(DetectOptions o) {
  const std::string dir = std::string(EVOREC_DATA_DIR) + "/pcl-kinect";
  if (!std::filesystem::exists(dir + "/milk.pcd") ||
      !std::filesystem::exists(dir + "/milk_cartoon_all_small_clorox.pcd"))
    GTEST_SKIP() << "no " << dir;
  Cloud milk = io::ReadCloud(dir + "/milk.pcd");
  DropNonFinite(milk);
  io::Model model;
  model.name = "milk";
  for (Point& p : milk.points) p = (kMoved * p.cast<double>()).cast<float>();
  milk.sensor_origin = kMoved * milk.sensor_origin.value_or(Eigen::Vector3d::Zero());
  model.cloud = milk;
  model.centroid = Centroid(milk.points);
  model.diameter = Diameter(milk.points);
  io::ModelDatabase db;
  db.models.push_back(model);

  io::FileInfo info;
  const Cloud scene = io::ReadCloud(dir + "/milk_cartoon_all_small_clorox.pcd", &info);
  // The Kinect's organized 640 x 480 grid, as evorec detect reads it: the depth-camera filters
  // (on by default) run on it.
  ASSERT_TRUE(IsImageGrid(info.width, info.height, scene.size()));
  o.scene.image_width = info.width, o.scene.image_height = info.height;
  o.scene.voxel = 0.005;
  o.scene.remove_plane = true;
  o.scene.max_range = 2.5;
  fitness::BackendOptions bo;
  bo.kind = fitness::BackendKind::kCpu;
  auto backend = fitness::CreateBackend(bo);
  const DetectResult r = Detect(db, scene, o, *backend);
  EXPECT_GT(r.dropped_flying, 0u);
  ASSERT_FALSE(r.detections.empty());
  const Detection& d = r.detections.front();
  const double add = Add(d.pose, kMoved.Inverse(), milk.points);
  EXPECT_LT(add, 0.1 * model.diameter) << "score " << d.score << " t " << d.pose.t.transpose();
  for (size_t i = 1; i < r.detections.size(); ++i)
    ADD_FAILURE() << "a second carton: score " << r.detections[i].score << " clutter "
                  << r.detections[i].clutter_fraction << " t "
                  << r.detections[i].pose.t.transpose();
}

TEST(DetectorRealData, FindsTheMilkCartonInTheKinectScan) { ExpectOnlyTheCarton(DetectOptions()); }

// The continuation terms (clutter only where the scene continues the explained surface) with
// the competition: the far table and floor, seen edge-on and partly removed with the support
// plane, once let four more cartons through (scores 0.76-0.83); their continuation past the
// cartons' outlines is clutter.
TEST(DetectorRealData, ContinuationTermsLetNoCartonOntoTheFarTable) {
  DetectOptions o;
  o.verify.continuation_angle = 45;
  o.verify.continuation_tol_tau = 1;
  o.verify.veil_incidence = 75;
  o.verify.unobserved_incidence = 60;
  o.verify.min_score = 0.76;
  o.compete.enabled = true;
  ExpectOnlyTheCarton(o);
}

}  // namespace
}  // namespace evorec::detect
