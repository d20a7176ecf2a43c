// The registrations' bounded nearest-point search against PCL's own kd-tree search on random
// clouds: the same nearest distance for every query within the bound, "none" beyond it.
#include "baseline/bounded_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace evorec::baseline::internal {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr RandomCloud(std::mt19937& rng, int n, float half) {
  std::uniform_real_distribution<float> u(-half, half);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i = 0; i < n; ++i) cloud->push_back(pcl::PointXYZ(u(rng), u(rng), u(rng)));
  return cloud;
}

TEST(BoundedNearestSearch, AgreesWithPclsSearchWithinTheBoundAndSaysNoneBeyondIt) {
  std::mt19937 rng(20261214);
  for (int trial = 0; trial < 5; ++trial) {
    const auto cloud = RandomCloud(rng, 500 + 300 * trial, 0.1f);
    const double bound = 0.01 + 0.005 * trial;
    BoundedNearestSearch bounded(bound);
    pcl::search::KdTree<pcl::PointXYZ> exact;
    bounded.setInputCloud(cloud);
    exact.setInputCloud(cloud);
    const auto queries = RandomCloud(rng, 2000, 0.15f);  // some far outside the cloud
    int within = 0, beyond = 0;
    for (const pcl::PointXYZ& q : *queries) {
      pcl::Indices bi, ei;
      std::vector<float> bd, ed;
      ASSERT_EQ(exact.nearestKSearch(q, 1, ei, ed), 1);
      const int found = bounded.nearestKSearch(q, 1, bi, bd);
      ASSERT_EQ(bi.size(), 1u);
      ASSERT_EQ(bd.size(), 1u);
      if (ed[0] <= bound * bound) {
        ++within;
        ASSERT_EQ(found, 1);
        EXPECT_NEAR(bd[0], ed[0], 1e-6f * ed[0] + 1e-12f);
        const pcl::PointXYZ& p = (*cloud)[bi[0]];
        const float d2 = (p.getVector3fMap() - q.getVector3fMap()).squaredNorm();
        EXPECT_NEAR(d2, ed[0], 1e-6f * ed[0] + 1e-12f) << "the index names the nearest point";
      } else {
        ++beyond;
        EXPECT_EQ(found, 0);
        EXPECT_EQ(bi[0], -1);
        EXPECT_TRUE(std::isinf(bd[0]));
      }
    }
    EXPECT_GT(within, 50);
    EXPECT_GT(beyond, 50);
  }
}

TEST(BoundedNearestSearch, KeepsTheCloudsIndicesForASubsetAndAnswersOtherQueriesAsPcl) {
  std::mt19937 rng(7);
  const auto cloud = RandomCloud(rng, 400, 0.1f);
  pcl::IndicesPtr odd(new pcl::Indices);
  for (int i = 1; i < 400; i += 2) odd->push_back(i);
  BoundedNearestSearch bounded(1.0);  // everything within the bound
  pcl::search::KdTree<pcl::PointXYZ> exact;
  bounded.setInputCloud(cloud, odd);
  exact.setInputCloud(cloud, odd);
  const auto queries = RandomCloud(rng, 200, 0.1f);
  for (const pcl::PointXYZ& q : *queries) {
    pcl::Indices bi, ei;
    std::vector<float> bd, ed;
    ASSERT_EQ(bounded.nearestKSearch(q, 1, bi, bd), 1);
    ASSERT_EQ(exact.nearestKSearch(q, 1, ei, ed), 1);
    EXPECT_EQ(bi[0] % 2, 1) << "an index of the subset, in the cloud's numbering";
    EXPECT_NEAR(bd[0], ed[0], 1e-6f * ed[0] + 1e-12f);
    // k > 1 is not the registrations' question: PCL's tree answers it.
    ASSERT_EQ(bounded.nearestKSearch(q, 3, bi, bd), 3);
    ASSERT_EQ(exact.nearestKSearch(q, 3, ei, ed), 3);
    EXPECT_EQ(bi, ei);
  }
}

}  // namespace
}  // namespace evorec::baseline::internal
