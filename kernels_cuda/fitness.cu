// CUDA build of the fitness kernels: the CUDA prelude, then the very same kernels_cl/ sources the
// OpenCL backend compiles at run time; nvcc compiles them ahead of time (sm_90 + PTX). The
// prelude's hooks make evorec_field's lookups textures for jobs that have one.
#include <cuda_runtime.h>

#include "compat_cuda.cuh"
// clang-format off
#include "abi.h"
#include "fitness_math.h"
#include "tex_sample.cuh"
#include "chunk.h"
#include "fitness.cl"
// clang-format on
#include "launch.h"

cudaError_t EvorecLaunchFitness(bool field, int njobs, int chunks, const float* buf, const evorec_job* jobs,
                                const unsigned long long* texs, float* partial, float tau2, int visibility,
                                const float* viewpoint, cudaStream_t stream) {
  dim3 grid(static_cast<unsigned>(njobs), static_cast<unsigned>(chunks));
  if (field) {
    evorec_field<<<grid, EVOREC_BLOCK, 0, stream>>>(buf, jobs, texs, partial, chunks, tau2, visibility, viewpoint[0],
                                                    viewpoint[1], viewpoint[2]);
  } else {
    evorec_exact<<<grid, EVOREC_BLOCK, 0, stream>>>(buf, jobs, partial, chunks, tau2, visibility, viewpoint[0],
                                                    viewpoint[1], viewpoint[2]);
  }
  return cudaGetLastError();
}

cudaError_t EvorecLaunchReduce(const float* partial, int chunks, int njobs, float empty_value, float* result,
                               cudaStream_t stream) {
  const int threads = 64;
  evorec_reduce<<<(njobs + threads - 1) / threads, threads, 0, stream>>>(partial, chunks, njobs, empty_value, result);
  return cudaGetLastError();
}

cudaError_t EvorecLaunchFieldBuild(float* buf, int data_offset, int data_count, int field_offset, const int* dims,
                                   const float* origin, float voxel, cudaStream_t stream) {
  const long total = static_cast<long>(dims[0]) * dims[1] * dims[2];
  const unsigned blocks = static_cast<unsigned>((total + EVOREC_CHUNK - 1) / EVOREC_CHUNK);
  evorec_field_build<<<blocks, EVOREC_BLOCK, 0, stream>>>(buf, data_offset, data_count, field_offset, dims[0], dims[1],
                                                          dims[2], origin[0], origin[1], origin[2], voxel);
  return cudaGetLastError();
}
