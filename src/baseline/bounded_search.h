// Internal to the baseline (includes PCL): the registrations' nearest-point search.
#pragma once
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <limits>
#include <memory>
#include <vector>

#include "geometry/neighbours.h"

namespace evorec::baseline::internal {

// Both consensus classes score a hypothesis by each model point's nearest target point through
// the registration's target search, and only ask how near it is when it lies within the
// correspondence distance (SAC-IA's truncated error, prerejective's inlier test; ICP drops
// farther pairs too). PCL's FLANN search opens an OpenMP region and allocates on every query,
// ~90 % of the baseline's time; this one answers exactly those questions with a bounded
// nanoflann query: the nearest point within `bound`, else index -1 and an infinite distance
// (which all three read as "no correspondence"). Other queries go to PCL's tree, built as usual.
class BoundedNearestSearch : public pcl::search::KdTree<pcl::PointXYZ> {
  using PointT = pcl::PointXYZ;

 public:
  explicit BoundedNearestSearch(double bound) : bound_(bound) {}

  void setInputCloud(const PointCloudConstPtr& cloud,
                     const pcl::IndicesConstPtr& indices = pcl::IndicesConstPtr()) override {
    pcl::search::KdTree<pcl::PointXYZ>::setInputCloud(cloud, indices);
    ids_.clear();
    std::vector<Point> points;
    const auto add = [&](pcl::index_t i) {
      const PointT& p = (*cloud)[i];
      points.emplace_back(p.x, p.y, p.z);
      ids_.push_back(i);
    };
    if (indices)
      for (pcl::index_t i : *indices) add(i);
    else
      for (pcl::index_t i = 0; i < static_cast<pcl::index_t>(cloud->size()); ++i) add(i);
    index_ = std::make_unique<geometry::KdTree>(points);
  }

  int nearestKSearch(const PointT& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    if (k != 1 || !index_)
      return pcl::search::KdTree<pcl::PointXYZ>::nearestKSearch(point, k, k_indices,
                                                                k_sqr_distances);
    double d2 = 0.0;
    const int i = index_->Nearest(Eigen::Vector3d(point.x, point.y, point.z), &d2, bound_);
    k_indices.assign(1, i < 0 ? -1 : ids_[static_cast<size_t>(i)]);
    k_sqr_distances.assign(1, i < 0 ? std::numeric_limits<float>::infinity() : float(d2));
    return i < 0 ? 0 : 1;
  }

 private:
  double bound_;
  std::vector<pcl::index_t> ids_;  // the tree's order -> the cloud's indices
  std::unique_ptr<geometry::KdTree> index_;
};

}  // namespace evorec::baseline::internal
