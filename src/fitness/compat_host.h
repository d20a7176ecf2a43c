// Host (C++) prelude for the shared kernel headers in kernels_cl/, so the CPU backend computes
// with the very same per-point math as the OpenCL and CUDA kernels.
#pragma once
#include <cmath>

#define EVOREC_GLOBAL
#define EVOREC_FUNC static inline
#include "abi.h"
#include "fitness_math.h"
using std::fabs;  // the shared headers call the overloads OpenCL C and CUDA have for float
using std::sqrt;
#include "icp_math.h"

static_assert(sizeof(evorec_job) == 128, "evorec_job must be 32 plain 4-byte words on every side");
static_assert(sizeof(evorec_icp_run) == 96 && sizeof(evorec_icp_out) == 64,
              "the ICP's structs must be plain 4-byte words on every side");
