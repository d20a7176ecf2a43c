// CUDA build of the batched grid ICP: the CUDA prelude, then the very same kernels_cl/ sources
// the OpenCL backend compiles at run time (the block reduction shuffles within warps there).
#include <cuda_runtime.h>

#include "compat_cuda.cuh"
// clang-format off
#include "abi.h"
#include "fitness_math.h"
#include "tex_sample.cuh"
#include "chunk.h"
#include "icp_math.h"
#include "icp.cl"
// clang-format on
#include "launch.h"

cudaError_t EvorecLaunchGridIcp(int nruns, const float* buf, const int* cells, const evorec_icp_run* runs,
                                const float* target, int n_target, int max_iterations, float min_improvement,
                                int min_pairs, evorec_icp_out* out, cudaStream_t stream) {
  evorec_grid_icp<<<static_cast<unsigned>(nruns), EVOREC_BLOCK, 0, stream>>>(
      buf, cells, runs, target, n_target, max_iterations, min_improvement, min_pairs, out);
  return cudaGetLastError();
}
