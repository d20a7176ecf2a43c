// The card's ceilings for evorec-bench's device-loop table (CUDA builds), measured in the same
// run as the workloads.
#pragma once
#include <string>

namespace evorec::bench {

/// GB/s and G lookups/s; 0 = not run.
struct Ceilings {
  double copy_gbs = 0;  ///< large device-to-device copy, bytes read + written
  double gather_glookups =
      0;  ///< trilinear lookups/s, 8 loads each, random points (L2-resident field)
  double texture_glookups = 0;           ///< the same through a 3-D texture (CUDA only)
  double gather_coherent_glookups = 0;   ///< 8-load lookups, each warp on neighbouring voxels
  double texture_coherent_glookups = 0;  ///< texture lookups, each warp on neighbouring voxels
  std::string detail;                    ///< sizes used
};

/// Measures the ceilings on CUDA device `device_index`; throws Error(kUnavailable) without one.
Ceilings MeasureCudaCeilings(int device_index = 0);

}  // namespace evorec::bench
