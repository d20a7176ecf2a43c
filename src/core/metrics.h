// Pose-error metrics of interface.md: RE, TE (at the model centroid), ADD and ADD-S.
#pragma once
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"

namespace evorec {

/// Rotation error in degrees: arccos(clamp((trace(R_est^T R_true) - 1) / 2)).
double RotationErrorDeg(const Pose& est, const Pose& truth);
/// Translation error in metres, measured at the model centroid `c`.
double TranslationError(const Pose& est, const Pose& truth, const Eigen::Vector3d& c);
/// Mean distance between corresponding posed model points.
double Add(const Pose& est, const Pose& truth, const std::vector<Point>& model);
/// Mean over truth-posed points of the distance to the nearest est-posed point (symmetry-aware).
double AddS(const Pose& est, const Pose& truth, const std::vector<Point>& model);

}  // namespace evorec
