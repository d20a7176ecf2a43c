// Whether two poses are the same within explicit tolerances: one definition for deduplicating
// ICP results, multi-start picks and detections.
#pragma once
#include "core/pose.h"

namespace evorec::geometry {

struct PoseTolerance {
  double rotation_deg = 2.0;  ///< largest angle of a.R^T b.R (degrees)
  double translation = 2e-3;  ///< largest |a.t - b.t| (m)
};

/// True when the poses differ by less than both tolerances (strictly: a tolerance of 0 never
/// matches). The translation is tested first, as it is the cheaper test.
bool SamePose(const Pose& a, const Pose& b, const PoseTolerance& tolerance);

}  // namespace evorec::geometry
