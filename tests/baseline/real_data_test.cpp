// FPFH baseline on real data: Tombari et al.'s Stanford Retrieval Scene0 (the bunny, noise σ = 0.3
// mesh resolutions) against the six models, with the ground truth of Scene0-rs0.xf.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "baseline/fpfh.h"
#include "core/metrics.h"
#include "io/cloud_io.h"

namespace evorec::baseline {
namespace {

const std::filesystem::path kRetrieval =
    std::filesystem::path(EVOREC_DATA_DIR) / "tombari-retrieval";

Cloud LoadPly(const std::filesystem::path& path) { return io::ReadCloud(path.string()); }

Pose LoadXf(const std::filesystem::path& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> T(r, c);
  EXPECT_TRUE(in) << "cannot read 16 numbers from " << path;
  return Pose::FromMatrix(T);
}

TEST(FpfhRealData, TombariScene0BunnyPose) {
  if (!std::filesystem::exists(kRetrieval)) GTEST_SKIP() << kRetrieval << " is absent";
  const Cloud bunny = LoadPly(kRetrieval / "models/bunny/bun_zipper_0.ply");
  const Cloud scene = LoadPly(kRetrieval / "scenes/Scene0_0.3.ply");
  const Pose truth = LoadXf(kRetrieval / "scenes/Scene0-rs0.xf");
  const Eigen::Vector3d c = Centroid(bunny.points);
  for (FpfhVariant v : {FpfhVariant::kSacIa, FpfhVariant::kPrerejective}) {
    FpfhOptions opt;  // default scales (voxel = diameter / 40); fewer hypotheses keep it quick
    opt.variant = v;
    opt.iterations = 300;
    const FpfhResult r = AlignFpfh(bunny, scene, opt);
    ASSERT_TRUE(r.found) << FpfhVariantName(v);
    const double re = RotationErrorDeg(r.pose, truth), te = TranslationError(r.pose, truth, c);
    std::printf(
        "%s: RE %.3f deg TE %.3f mm fitness %.3g, %zu/%zu keypoints, %.0f ms "
        "(features %.0f, consensus %.0f, icp %.0f)\n",
        FpfhVariantName(v).c_str(), re, te * 1e3, r.fitness, r.model_keypoints, r.target_keypoints,
        r.timing_ms.total, r.timing_ms.features, r.timing_ms.consensus, r.timing_ms.icp);
    EXPECT_LT(re, 2.0) << FpfhVariantName(v);
    EXPECT_LT(te, 0.002) << FpfhVariantName(v);
  }
}

TEST(FpfhRealData, TombariScene0RecognizedAmongSixModels) {
  if (!std::filesystem::exists(kRetrieval)) GTEST_SKIP() << kRetrieval << " is absent";
  std::vector<NamedCloud> models;
  for (const auto& dir : std::filesystem::directory_iterator(kRetrieval / "models"))
    for (const auto& file : std::filesystem::directory_iterator(dir.path()))
      if (file.path().extension() == ".ply")
        models.push_back({dir.path().filename().string(), LoadPly(file.path())});
  ASSERT_EQ(models.size(), 6u);
  FpfhOptions opt;
  opt.variant = FpfhVariant::kPrerejective;
  opt.iterations = 300;
  opt.voxel = 0.008;  // about diameter / 25 for the bunny: coarser keeps six models quick
  const auto ranked = RecognizeFpfh(models, LoadPly(kRetrieval / "scenes/Scene0_0.3.ply"), opt);
  for (const auto& c : ranked)
    std::printf("  %-15s found %d fitness %.3g inliers %.2f %.0f ms\n", c.name.c_str(),
                c.result.found, c.result.fitness, c.result.inlier_fraction,
                c.result.timing_ms.total);
  EXPECT_EQ(ranked.front().name, "bunny");
  for (size_t i = 1; i < ranked.size(); ++i) {  // found first, then by fitness
    EXPECT_GE(ranked[i - 1].result.found, ranked[i].result.found);
    if (ranked[i].result.found) {
      EXPECT_LE(ranked[i - 1].result.fitness, ranked[i].result.fitness);
    }
  }
  // The runner-up must be clearly worse, not a near tie.
  EXPECT_LT(ranked[0].result.fitness * 10, ranked[1].result.fitness);
}

}  // namespace
}  // namespace evorec::baseline
