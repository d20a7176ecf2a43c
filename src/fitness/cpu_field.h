// The CPU backend's vectorized field loop (cpu_field_avx2.cpp).
#pragma once
#include <cstdint>

#include "fitness/compat_host.h"

namespace evorec::fitness {

/// Sums rho(d2) = min(d2, tau2) over every query point of a field job (no visibility test) and
/// counts the points and the inliers (d2 <= tau2). False, doing nothing, when the CPU has no AVX2.
bool FieldJobAvx2(const float* buf, const evorec_job& job, float tau2, double* sum, uint32_t* count,
                  uint32_t* inliers);

}  // namespace evorec::fitness
