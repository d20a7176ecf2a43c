// A z-buffer of the observed scene as seen from the sensor: tells whether a hypothesised
// surface point is hidden behind observed surface (occluded) or floats in front of it
// (free-space violation: the sensor would have seen it).
#pragma once
#include <vector>

#include "core/cloud.h"

namespace evorec::detect {

/// What the observed scene says about one 3-D point.
enum class RayState { kUnknown, kConsistent, kOccluded, kFreeSpace };

class RangeImage {
 public:
  /// Projects `points` through `origin` onto a plane facing their mean direction; the pixel is
  /// `pixel_factor` times the scene's angular point spacing. `spacing` is MedianSpacing(points)
  /// when the caller has it already (0 = compute it here).
  RangeImage(const std::vector<Point>& points, const Eigen::Vector3d& origin,
             double pixel_factor = 1.5, double spacing = 0.0);

  bool empty() const { return width_ == 0; }
  /// Occluded when observed surface lies more than `tol` in front of p (3x3 neighbourhood),
  /// free space when every observed neighbour lies more than `tol` behind p.
  RayState Classify(const Eigen::Vector3d& p, double tol) const;

 private:
  bool Pixel(const Eigen::Vector3d& p, int* u, int* v, double* depth) const;

  Eigen::Vector3d origin_;
  Eigen::Matrix3d axes_;  ///< rows: image x, image y, optical axis
  double pixel_ = 1.0, u0_ = 0.0, v0_ = 0.0;
  int width_ = 0, height_ = 0;
  std::vector<float> depth_;  ///< nearest range per pixel, +inf where nothing was seen
};

}  // namespace evorec::detect
