// Host side: the 3-D texture every texture lookup of evorec expects (tex_sample.cuh): clamped
// addressing, hardware trilinear filtering, element-type reads, unnormalized coordinates.
#pragma once
#include <cuda_runtime.h>

/// Copies nx x ny x nz texels of `texel` bytes (x fastest) from `src`, host or device memory as
/// `kind` says, into `array` on `stream`, then makes the texture object over the array.
inline cudaError_t EvorecFillFieldTexture(cudaArray_t array, const void* src, size_t texel, int nx, int ny, int nz,
                                          cudaMemcpyKind kind, cudaStream_t stream, cudaTextureObject_t* tex) {
  cudaMemcpy3DParms copy{};
  copy.srcPtr = make_cudaPitchedPtr(const_cast<void*>(src), nx * texel, nx, ny);
  copy.dstArray = array;
  copy.extent = make_cudaExtent(nx, ny, nz);
  copy.kind = kind;
  const cudaError_t e = cudaMemcpy3DAsync(&copy, stream);
  if (e != cudaSuccess) return e;
  cudaResourceDesc res{};
  res.resType = cudaResourceTypeArray;
  res.res.array.array = array;
  cudaTextureDesc td{};
  td.addressMode[0] = td.addressMode[1] = td.addressMode[2] = cudaAddressModeClamp;
  td.filterMode = cudaFilterModeLinear;
  td.readMode = cudaReadModeElementType;
  return cudaCreateTextureObject(tex, &res, &td, nullptr);
}
