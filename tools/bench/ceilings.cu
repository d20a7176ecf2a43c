// The ceiling kernels of evorec-bench: trilinear gathers through the fitness kernels' own
// evorec_field_sample (8 scattered loads) and the same lookups through a 3-D texture.
#include <cuda_runtime.h>

#include "compat_cuda.cuh"
// clang-format off
#include "abi.h"
#include "fitness_math.h"
// clang-format on
#include "ceilings_kernels.h"

namespace {

// A cheap integer hash: positions that no cache can predict.
__device__ __forceinline__ unsigned Hash(unsigned v) {
  v ^= v >> 16;
  v *= 0x7feb352dU;
  v ^= v >> 15;
  v *= 0x846ca68bU;
  v ^= v >> 16;
  return v;
}

__device__ __forceinline__ float Unit(unsigned v) { return (v >> 8) * (1.0f / 16777216.0f); }

// Lookup k of thread id: random over the field (coherent = 0), or a random spot per warp and
// iteration with the warp's 32 lanes on neighbouring voxels (coherent = 1), as mapped target
// points in Morton order land.
__device__ __forceinline__ void Position(unsigned id, int k, int coherent, int nx, int ny, int nz, float* x, float* y,
                                         float* z) {
  const unsigned key = coherent ? (id >> 5) : id;
  unsigned h = Hash(key * 2654435761U + k * 0x9E3779B9U);
  *x = Unit(h) * (nx - 1);
  *y = Unit(Hash(h)) * (ny - 1);
  *z = Unit(Hash(h ^ 0x5bd1e995U)) * (nz - 1);
  if (coherent) {
    const unsigned lane = id & 31u;
    *x = fminf(*x + 0.37f * (lane & 3u), nx - 1.0f);
    *y = fminf(*y + 0.37f * ((lane >> 2) & 3u), ny - 1.0f);
    *z = fminf(*z + 0.37f * (lane >> 4), nz - 1.0f);
  }
}

__global__ void GatherCeiling(const float* field, int nx, int ny, int nz, int per_thread, int coherent, float* out) {
  const unsigned id = blockIdx.x * blockDim.x + threadIdx.x;
  float sum = 0.0f;
  for (int k = 0; k < per_thread; ++k) {
    float x, y, z;
    Position(id, k, coherent, nx, ny, nz, &x, &y, &z);
    sum += evorec_field_sample(field, nx, ny, nz, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f, x, y, z);
  }
  out[id] = sum;
}

__global__ void TextureCeiling(cudaTextureObject_t tex, int nx, int ny, int nz, int per_thread, int coherent,
                               float* out) {
  const unsigned id = blockIdx.x * blockDim.x + threadIdx.x;
  float sum = 0.0f;
  for (int k = 0; k < per_thread; ++k) {
    float x, y, z;
    Position(id, k, coherent, nx, ny, nz, &x, &y, &z);
    sum += tex3D<float>(tex, x + 0.5f, y + 0.5f, z + 0.5f);
  }
  out[id] = sum;
}

}  // namespace

cudaError_t EvorecGatherCeiling(const float* field, int nx, int ny, int nz, int per_thread, int threads, int coherent,
                                float* out, cudaStream_t stream) {
  GatherCeiling<<<threads / 256, 256, 0, stream>>>(field, nx, ny, nz, per_thread, coherent, out);
  return cudaGetLastError();
}

cudaError_t EvorecTextureCeiling(cudaTextureObject_t tex, int nx, int ny, int nz, int per_thread, int threads,
                                 int coherent, float* out, cudaStream_t stream) {
  TextureCeiling<<<threads / 256, 256, 0, stream>>>(tex, nx, ny, nz, per_thread, coherent, out);
  return cudaGetLastError();
}
