// CUDA prelude: maps the portable kernel macros of kernels_cl/ onto CUDA built-ins, and the
// hooks of kernels_cl/chunk.h onto float4 loads, warp shuffles and (tex_sample.cuh) textures.
#ifndef EVOREC_COMPAT_H
#define EVOREC_COMPAT_H
#define EVOREC_KERNEL extern "C" __global__
// a kernel launched with exactly EVOREC_BLOCK threads per block; the return type is inside
#define EVOREC_BLOCK_KERNEL extern "C" __global__ void __launch_bounds__(EVOREC_BLOCK)
#define EVOREC_GLOBAL
#define EVOREC_LOCAL __shared__
#define EVOREC_FUNC static __device__ __forceinline__
#define EVOREC_BARRIER() __syncthreads()
#define EVOREC_LOCAL_ID() ((int)threadIdx.x)
#define EVOREC_GROUP_X() ((int)blockIdx.x)
#define EVOREC_GROUP_Y() ((int)blockIdx.y)
#define EVOREC_GLOBAL_ID() ((int)(blockIdx.x * blockDim.x + threadIdx.x))
#define EVOREC_LOCAL_PTR /* pointers into shared memory are generic */
#define EVOREC_DEVICE_FENCE() __threadfence()
#define EVOREC_ATOMIC_INC(p) atomicAdd((p), 1)

// chunk.h hooks. A point is one 16-byte load (the buffer is 256-byte aligned, slots 16).
#define EVOREC_LOAD_POINT(buf, slot, px, py, pz)                         \
  do {                                                                   \
    const float4 q_ = reinterpret_cast<const float4*>(buf)[(slot)];      \
    *(px) = q_.x;                                                        \
    *(py) = q_.y;                                                        \
    *(pz) = q_.z;                                                        \
  } while (0)
#define EVOREC_TEX_TABLE const unsigned long long*
#define EVOREC_FIELD_LOOKUP(buf, texs, job, x, y, z) evorec_field_lookup(buf, texs, job, x, y, z)
#define EVOREC_WARP 32
#define EVOREC_WARP_SUM(v) evorec_warp_sum(v)

// The sum of v over the warp, in lane 0.
static __device__ __forceinline__ float evorec_warp_sum(float v) {
  for (int o = EVOREC_WARP / 2; o > 0; o >>= 1) v += __shfl_down_sync(0xffffffffu, v, o);
  return v;
}
#endif
