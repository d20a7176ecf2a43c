// CUDA build of the device-resident search (kernels_cl/search.cl, the same source the OpenCL
// engine compiles at run time) in double-precision optimizer state, plus the ceiling kernels.
// Built with -fmad=false so the update arithmetic rounds like the host loop's.
#include <cuda_runtime.h>

#include "compat_cuda.cuh"
// clang-format off
#include "abi.h"
#include "fitness_math.h"
#include "optim_math.h"
#include "search.cl"
// clang-format on
#include "search_launch.h"
#include "tex_sample.cuh"

#define EVOREC_ST(st)                                                                                       \
  st.cfg, st.coef, st.ref, st.lo, st.hi, st.per, st.x, st.v, st.pb, st.tr, st.pf, st.fi, st.cri, st.tfp,  \
      st.tcrp, st.best, st.stag, st.running, st.res_x, st.res_f, st.hist, st.gens_run, st.pose

cudaError_t EvorecSearchInit(const EvorecSearchState& st, int particles, cudaStream_t stream) {
  const int threads = 64;
  evorec_search_init<<<(particles + threads - 1) / threads, threads, 0, stream>>>(EVOREC_ST(st));
  return cudaGetLastError();
}

cudaError_t EvorecSearchEval(const float* buf, const evorec_job* tmpl, const EvorecSearchState& st,
                             float* partial, int blocks, cudaStream_t stream) {
  evorec_search_eval<<<blocks, EVOREC_BLOCK, 0, stream>>>(buf, tmpl, st.cfg, st.ref, st.running, st.pose, partial);
  return cudaGetLastError();
}

cudaError_t EvorecSearchStep(int g, const evorec_job* tmpl, const float* partial, const EvorecSearchState& st,
                             int swarms, cudaStream_t stream) {
  evorec_search_step<<<swarms, EVOREC_BLOCK, 0, stream>>>(g, tmpl, partial, EVOREC_ST(st));
  return cudaGetLastError();
}

cudaError_t EvorecSearchFused(int g, const float* buf, const evorec_job* tmpl, float* partial, int* counter,
                              const EvorecSearchState& st, int blocks, cudaStream_t stream) {
  evorec_search_fused<<<blocks, EVOREC_BLOCK, 0, stream>>>(g, buf, tmpl, partial, counter, EVOREC_ST(st));
  return cudaGetLastError();
}

// Texture variants (CUDA only): the same launches, each lookup one tex3D (tex_sample.cuh).
// half_fields: the texels are 16-bit floats holding d^2 / voxel^2 (kept out of half's subnormals).

// Sum of texture lookups over chunk `chunk` of the target under particle p's pose.
static __device__ __forceinline__ float EvorecTexChunk(const float* buf, const evorec_job* job, cudaTextureObject_t tex,
                                                       int half_fields, const float* mp, int chunk, int lid) {
  float m[12], sum = 0.0f;
  for (int k = 0; k < 12; ++k) m[k] = mp[k];
#pragma unroll
  for (int k = 0; k < EVOREC_QPT; ++k) {
    const int i = chunk * EVOREC_CHUNK + k * EVOREC_BLOCK + lid;
    if (i < job->query_count) {
      const int b = 4 * (job->query_offset + i);
      float qx, qy, qz;
      evorec_transform(m, buf[b], buf[b + 1], buf[b + 2], &qx, &qy, &qz);
      sum += EvorecTexSample(tex, job, half_fields ? job->voxel * job->voxel : 1.0f, qx, qy, qz);
    }
  }
  return sum;
}

// Block sum by warp shuffles (one barrier) instead of the portable tree in shared memory.
static __device__ __forceinline__ float EvorecWarpBlockSum(float* lsum, int lid, float v) {
  for (int o = 16; o > 0; o >>= 1) v += __shfl_down_sync(0xffffffffu, v, o);
  if ((lid & 31) == 0) lsum[lid >> 5] = v;
  __syncthreads();
  v = 0.0f;
  if (lid == 0)
    for (int w = 0; w < EVOREC_BLOCK / 32; ++w) v += lsum[w];
  return v;
}

// Split evaluation through textures; a block covers `merge` consecutive chunks of one particle
// (so large grids spend fewer block reductions per lookup), writing their sum into the first
// chunk's partial and zeros into the others (the step sums them all).
extern "C" __global__ void __launch_bounds__(EVOREC_BLOCK)
    evorec_search_eval_tex(const float* buf, const evorec_job* tmpl, const unsigned long long* texs, int half_fields,
                           int merge, const int* cfg, const int* ref, const int* running, const float* pose,
                           float* partial) {
  __shared__ float lsum[EVOREC_BLOCK / 32];
  const int lid = threadIdx.x;
  const int chunks = cfg[EVOREC_CFG_CHUNKS], P = cfg[EVOREC_CFG_POP];
  const int groups = (chunks + merge - 1) / merge;
  const int p = blockIdx.x / groups, c0 = (blockIdx.x - p * groups) * merge, s = p / P;
  if (!running[s]) return;
  const evorec_job* job = tmpl + ref[s];
  const cudaTextureObject_t tex = texs[ref[s]];
  const float scale = half_fields ? job->voxel * job->voxel : 1.0f;
  const float4* pts = reinterpret_cast<const float4*>(buf) + job->query_offset;
  float m[12];
  for (int k = 0; k < 12; ++k) m[k] = pose[12 * p + k];
  const int end = min((c0 + merge) * EVOREC_CHUNK, job->query_count);
  float sum = 0.0f;
  for (int base = c0 * EVOREC_CHUNK; base < end; base += EVOREC_CHUNK) {
#pragma unroll
    for (int k = 0; k < EVOREC_QPT; ++k) {
      const int i = base + k * EVOREC_BLOCK + lid;
      if (i < end) {
        const float4 q = pts[i];
        float qx, qy, qz;
        evorec_transform(m, q.x, q.y, q.z, &qx, &qy, &qz);
        sum += EvorecTexSample(tex, job, scale, qx, qy, qz);
      }
    }
  }
  sum = EvorecWarpBlockSum(lsum, lid, sum);
  if (lid < merge && c0 + lid < chunks) partial[p * chunks + c0 + lid] = lid == 0 ? sum : 0.0f;
}

extern "C" __global__ void __launch_bounds__(EVOREC_BLOCK)
    evorec_search_fused_tex(int g, const float* buf, const evorec_job* tmpl, const unsigned long long* texs,
                            int half_fields, float* partial, int* counter, EVOREC_STATE_PARAMS) {
  __shared__ float lsum[EVOREC_BLOCK];
  __shared__ double lv[EVOREC_BLOCK];
  __shared__ int li[EVOREC_BLOCK];
  __shared__ int lflag, llast;
  const int blk = blockIdx.x, lid = threadIdx.x;
  const int chunks = cfg[EVOREC_CFG_CHUNKS], P = cfg[EVOREC_CFG_POP];
  const int p = blk / chunks, s = p / P;
  if (!running[s]) return;
  float sum = EvorecTexChunk(buf, tmpl + ref[s], texs[ref[s]], half_fields, pose + 12 * p, blk - p * chunks, lid);
  sum = evorec_search_block_sum(lsum, lid, sum);
  if (lid == 0) {
    partial[blk] = sum;
    __threadfence();
    llast = atomicAdd(counter + s, 1) == P * chunks - 1;
    if (llast) {
      counter[s] = 0;
      __threadfence();
    }
  }
  __syncthreads();
  if (!llast) return;
  evorec_search_step_swarm(s, g, lid, EVOREC_BLOCK, &lflag, lv, li, tmpl, partial, EVOREC_STATE_ARGS);
}

cudaError_t EvorecSearchEvalTex(const float* buf, const evorec_job* tmpl, const unsigned long long* texs,
                                int half_fields, int merge, const EvorecSearchState& st, float* partial, int blocks,
                                cudaStream_t stream) {
  evorec_search_eval_tex<<<blocks, EVOREC_BLOCK, 0, stream>>>(buf, tmpl, texs, half_fields, merge, st.cfg, st.ref,
                                                              st.running, st.pose, partial);
  return cudaGetLastError();
}

cudaError_t EvorecSearchFusedTex(int g, const float* buf, const evorec_job* tmpl, const unsigned long long* texs,
                                 int half_fields, float* partial, int* counter, const EvorecSearchState& st,
                                 int blocks, cudaStream_t stream) {
  evorec_search_fused_tex<<<blocks, EVOREC_BLOCK, 0, stream>>>(g, buf, tmpl, texs, half_fields, partial, counter,
                                                               EVOREC_ST(st));
  return cudaGetLastError();
}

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
