// Voxel-grid downsampling: one point per occupied voxel, the centroid of its points.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/cloud.h"

namespace evorec::geometry {

/// The points grouped by the voxel of edge `voxel` (cells [origin + k voxel, origin + (k+1)
/// voxel) per axis) that holds them: per occupied voxel its point indices, ascending; voxels in
/// the order of their integer coordinates, x first, then y, then z. Non-finite points are left
/// out. `voxel` must be > 0.
std::vector<std::vector<uint32_t>> VoxelGroups(
    const std::vector<Eigen::Vector3d>& points, double voxel,
    const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

/// One point per occupied voxel (the mean of its points, summed in index order), in
/// VoxelGroups's order.
std::vector<Eigen::Vector3d> VoxelDownsample(
    const std::vector<Eigen::Vector3d>& points, double voxel,
    const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

/// The same for a cloud, voxels anchored at its bounding box's minimum (so a cloud far from its
/// frame's zero downsamples like one near it): normals averaged and normalised (+z where they
/// cancel), origin and sensor kept. The voxel grows, with a note in `warning`, when the cloud's
/// extent would need more than 2^20 voxels per axis (an outlier far away must not make one
/// voxel per point). A voxel <= 0 or not finite returns the cloud unchanged.
Cloud VoxelDownsample(const Cloud& cloud, double voxel, std::string* warning = nullptr);

}  // namespace evorec::geometry
