// The CPU backend's vectorized field loop (cpu_field_avx2.cpp).
#pragma once
#include <cstdint>

#include "fitness/compat_host.h"

namespace evorec::fitness {

/// Sums rho(d2) = min(d2, tau2) over the query points of a field job and counts them and the
/// inliers (d2 <= tau2): every point when `viewpoint` is null, else only those whose posed
/// normal faces it (evorec_visible). False, doing nothing, when the CPU has no AVX2 (or a
/// visibility job has no normals).
bool FieldJobAvx2(const float* buf, const evorec_job& job, float tau2, const float* viewpoint,
                  double* sum, uint32_t* count, uint32_t* inliers);

}  // namespace evorec::fitness
