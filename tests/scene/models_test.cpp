// The built-in model set: ten distinct, closed-looking, real-sized, deterministic meshes.
#include <gtest/gtest.h>

#include <set>

#include "core/cloud.h"
#include "scene/mesh_builder.h"
#include "scene/models.h"

namespace evorec::scene {
namespace {

TEST(Models, TenNamedModelsAtRealWorldSizes) {
  const auto models = BuiltinModels();
  ASSERT_EQ(models.size(), 10u);
  std::set<std::string> names;
  for (const auto& m : models) {
    names.insert(m.name);
    const Bounds b = ComputeBounds(m.mesh.vertices);
    const double largest = b.Extent().maxCoeff();
    EXPECT_GE(largest, 0.05) << m.name;
    EXPECT_LE(largest, 0.30) << m.name;
    EXPECT_NEAR(b.min.z(), 0.0, 1e-6) << m.name << " rests on z = 0";
    EXPECT_GT(SignedVolume(m.mesh), 0.0) << m.name << " faces point outward";
    for (const auto& f : m.mesh.faces)
      for (uint32_t i : f) ASSERT_LT(i, m.mesh.vertices.size());
  }
  EXPECT_EQ(names.size(), 10u);
}

TEST(Models, GenerationIsDeterministic) {
  const auto a = BuiltinModels(), b = BuiltinModels();
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].mesh.vertices.size(), b[i].mesh.vertices.size());
    EXPECT_EQ(0, std::memcmp(a[i].mesh.vertices.data(), b[i].mesh.vertices.data(),
                             a[i].mesh.vertices.size() * sizeof(Point)));
    EXPECT_EQ(a[i].mesh.faces, b[i].mesh.faces);
  }
  EXPECT_EQ(ModelsJson(a), ModelsJson(b));
}

TEST(Models, BoxesHaveDistinctAspectRatiosAndAreSymmetric) {
  std::vector<Eigen::Vector3d> shapes;
  for (const auto& m : BuiltinModels()) {
    if (m.name.rfind("box_", 0) != 0) continue;
    EXPECT_TRUE(m.symmetric) << m.name;
    Eigen::Vector3d e = ComputeBounds(m.mesh.vertices).Extent();
    std::sort(e.data(), e.data() + 3);
    for (const auto& other : shapes) EXPECT_GT((e - other).norm(), 0.01) << m.name;
    shapes.push_back(e);
    // A box's surface area is 2(ab + bc + ca).
    EXPECT_NEAR(SurfaceArea(m.mesh), 2 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]), 1e-6);
  }
  EXPECT_EQ(shapes.size(), 5u);
}

TEST(Models, RevolutionOfACylinderProfileHasTheRightAreaAndVolume) {
  // r = 0.05, h = 0.1 with 256 segments: area and volume within the polygon error (< 0.1 %).
  const Mesh m = Revolution({{0, 0}, {0.05, 0}, {0.05, 0.1}, {0, 0.1}}, 256);
  EXPECT_NEAR(SurfaceArea(m), 2 * M_PI * 0.05 * 0.05 + 2 * M_PI * 0.05 * 0.1, 1e-3 * 0.047);
  EXPECT_NEAR(SignedVolume(m), M_PI * 0.05 * 0.05 * 0.1, 1e-3 * 7.9e-4);
}

}  // namespace
}  // namespace evorec::scene
