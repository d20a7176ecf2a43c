// Internal to the baseline (includes PCL): voxel downsampling, normals and FPFH descriptors,
// shared by the single-object baseline (fpfh.cpp) and the scene detector baseline
// (fpfh_detect.cpp). Only the baseline's translation units include it.
#pragma once
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>

namespace evorec::baseline::internal {

using PointT = pcl::PointXYZ;
using CloudT = pcl::PointCloud<PointT>;
using NormalsT = pcl::PointCloud<pcl::Normal>;
using FeaturesT = pcl::PointCloud<pcl::FPFHSignature33>;

// Keypoints (voxel centroids) with finite normals and finite FPFH descriptors.
struct Described {
  CloudT::Ptr points{new CloudT};
  FeaturesT::Ptr features{new FeaturesT};
};

/// Voxel-grid downsampling, normals over `normal_radius` oriented towards `viewpoint` (negated
/// when `flip`: outward normals of a closed model centred on the origin), FPFH over
/// `feature_radius`; keeps the points whose normal and descriptor are finite.
inline Described Describe(const CloudT::ConstPtr& cloud, double voxel, double normal_radius,
                          double feature_radius, int threads,
                          const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero(), bool flip = false) {
  CloudT::Ptr down(new CloudT);
  pcl::VoxelGrid<PointT> grid;
  grid.setInputCloud(cloud);
  const float leaf = static_cast<float>(voxel);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*down);

  NormalsT::Ptr normals(new NormalsT);
  pcl::NormalEstimationOMP<PointT, pcl::Normal> ne(static_cast<unsigned>(threads));
  ne.setInputCloud(down);
  ne.setRadiusSearch(normal_radius);
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  ne.compute(*normals);

  CloudT::Ptr kept(new CloudT);
  NormalsT::Ptr kept_normals(new NormalsT);
  for (size_t i = 0; i < down->size(); ++i) {
    pcl::Normal n = (*normals)[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z))
      continue;
    if (flip) n.normal_x = -n.normal_x, n.normal_y = -n.normal_y, n.normal_z = -n.normal_z;
    kept->push_back((*down)[i]);
    kept_normals->push_back(n);
  }

  FeaturesT::Ptr features(new FeaturesT);
  pcl::FPFHEstimationOMP<PointT, pcl::Normal, pcl::FPFHSignature33> fe(
      static_cast<unsigned>(threads));
  fe.setInputCloud(kept);
  fe.setInputNormals(kept_normals);
  fe.setRadiusSearch(feature_radius);
  fe.compute(*features);

  Described d;
  for (size_t i = 0; i < kept->size() && i < features->size(); ++i) {
    const auto& h = (*features)[i].histogram;
    if (!std::all_of(std::begin(h), std::end(h), [](float v) { return std::isfinite(v); }))
      continue;
    d.points->push_back((*kept)[i]);
    d.features->push_back((*features)[i]);
  }
  return d;
}

}  // namespace evorec::baseline::internal
