// The detector on the real Kinect scan of ../shared/data/pcl-kinect (skipped when absent): the
// milk carton, moved by a rigid transform, must be found where it was cropped from.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/metrics.h"
#include "detect/detector.h"
#include "fitness/backend.h"
#include "io/cloud_io.h"

namespace evorec::detect {
namespace {

TEST(DetectorRealData, FindsTheMilkCartonInTheKinectScan) {
  const std::string dir = std::string(EVOREC_DATA_DIR) + "/pcl-kinect";
  if (!std::filesystem::exists(dir + "/milk.pcd") ||
      !std::filesystem::exists(dir + "/milk_cartoon_all_small_clorox.pcd"))
    GTEST_SKIP() << "no " << dir;
  Cloud milk = io::ReadCloud(dir + "/milk.pcd");
  DropNonFinite(milk);
  // The model file's frame: the crop moved away by T; the truth pose is then T^-1.
  const Pose T = Pose::FromAxisAngle(Eigen::Vector3d(0.4, -1.1, 0.7), Eigen::Vector3d(0.3, -0.2, 0.5));
  io::Model model;
  model.name = "milk";
  for (Point& p : milk.points) p = (T * p.cast<double>()).cast<float>();
  milk.sensor_origin = T * milk.sensor_origin.value_or(Eigen::Vector3d::Zero());
  model.cloud = milk;
  model.centroid = Centroid(milk.points);
  model.diameter = Diameter(milk.points);
  io::ModelDatabase db;
  db.models.push_back(model);

  const Cloud scene = io::ReadCloud(dir + "/milk_cartoon_all_small_clorox.pcd");
  DetectOptions o;
  o.scene.voxel = 0.005;
  o.scene.remove_plane = true;
  o.scene.max_range = 2.5;
  fitness::BackendOptions bo;
  bo.kind = fitness::BackendKind::kCpu;
  auto backend = fitness::CreateBackend(bo);
  const DetectResult r = Detect(db, scene, o, *backend);
  ASSERT_FALSE(r.detections.empty());
  const Detection& d = r.detections.front();
  const double add = Add(d.pose, T.Inverse(), milk.points);
  EXPECT_LT(add, 0.1 * model.diameter) << "score " << d.score << " t " << d.pose.t.transpose();
  EXPECT_EQ(r.detections.size(), 1u);
}

}  // namespace
}  // namespace evorec::detect
