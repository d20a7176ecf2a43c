// Launchers of the ceiling kernels (ceilings.cu); each returns the launch's error.
#pragma once
#include <cuda_runtime_api.h>

/// threads x per_thread trilinear samples (evorec_field_sample, 8 loads each) at hashed positions
/// in a field of nx x ny x nz floats: random (coherent 0) or with each warp's lanes on
/// neighbouring voxels (coherent 1, like the fitness); one float per thread into out.
cudaError_t EvorecGatherCeiling(const float* field, int nx, int ny, int nz, int per_thread,
                                int threads, int coherent, float* out, cudaStream_t stream);
/// The same through a 3-D float texture with hardware trilinear filtering.
cudaError_t EvorecTextureCeiling(cudaTextureObject_t tex, int nx, int ny, int nz, int per_thread,
                                 int threads, int coherent, float* out, cudaStream_t stream);
