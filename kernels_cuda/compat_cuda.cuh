// CUDA prelude: maps the portable kernel macros of kernels_cl/ onto CUDA built-ins.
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
#endif
