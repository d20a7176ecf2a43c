// CUDA build of the fitness kernels: the CUDA prelude, then the very same kernels_cl/ sources the
// OpenCL backend compiles at run time; nvcc compiles them ahead of time (sm_90 + PTX).
#include <cuda_runtime.h>

#include "compat_cuda.cuh"
// clang-format off
#include "abi.h"
#include "fitness_math.h"
#include "fitness.cl"
// clang-format on
#include "launch.h"
#include "tex_sample.cuh"

// evorec_field with each lookup through the field's 3-D texture texs[job.pad[0]] (a job with
// pad[0] < 0 samples the buffer as evorec_field does).
extern "C" __global__ void __launch_bounds__(EVOREC_BLOCK)
    evorec_field_tex(const float* buf, const evorec_job* jobs, const unsigned long long* texs, float* partial,
                     int chunks, float tau2, int visibility, float vx, float vy, float vz) {
  __shared__ float rs[EVOREC_BLOCK], rc[EVOREC_BLOCK], ri[EVOREC_BLOCK];
  const int j = blockIdx.x, chunk = blockIdx.y, lid = threadIdx.x;
  const evorec_job* job = jobs + j;
  float* out = partial + (j * chunks + chunk) * EVOREC_PARTIAL;
  if (chunk * EVOREC_FIELD_CHUNK >= job->query_count) {
    if (lid == 0) out[0] = out[1] = out[2] = 0.0f;
    return;
  }
  float m[12];
  for (int i = 0; i < 9; ++i) m[i] = job->r[i];
  for (int i = 0; i < 3; ++i) m[9 + i] = job->t[i];
  float qx[EVOREC_FIELD_QPT], qy[EVOREC_FIELD_QPT], qz[EVOREC_FIELD_QPT], best[EVOREC_FIELD_QPT];
  int valid[EVOREC_FIELD_QPT];
  evorec_load_queries(buf, job, m, chunk, lid, visibility, vx, vy, vz, EVOREC_FIELD_QPT, qx, qy, qz, valid);
  const int t = job->pad[0];
  const float* field = buf + job->field_offset;
#pragma unroll
  for (int k = 0; k < EVOREC_FIELD_QPT; ++k) {
    if (!valid[k]) {
      best[k] = 0.0f;
    } else if (t >= 0) {
      best[k] = EvorecTexSample(texs[t], job, 1.0f, qx[k], qy[k], qz[k]);
    } else {
      best[k] = evorec_field_sample(field, job->dims[0], job->dims[1], job->dims[2], job->origin[0], job->origin[1],
                                    job->origin[2], job->voxel, job->inv_voxel, qx[k], qy[k], qz[k]);
    }
  }
  evorec_reduce_block(rs, rc, ri, lid, EVOREC_FIELD_QPT, best, valid, tau2, out);
}

cudaError_t EvorecLaunchFitness(bool field, int njobs, int chunks, const float* buf, const evorec_job* jobs,
                                float* partial, float tau2, int visibility, const float* viewpoint,
                                cudaStream_t stream) {
  dim3 grid(static_cast<unsigned>(njobs), static_cast<unsigned>(chunks));
  if (field) {
    evorec_field<<<grid, EVOREC_BLOCK, 0, stream>>>(buf, jobs, partial, chunks, tau2, visibility, viewpoint[0],
                                                    viewpoint[1], viewpoint[2]);
  } else {
    evorec_exact<<<grid, EVOREC_BLOCK, 0, stream>>>(buf, jobs, partial, chunks, tau2, visibility, viewpoint[0],
                                                    viewpoint[1], viewpoint[2]);
  }
  return cudaGetLastError();
}

cudaError_t EvorecLaunchFieldTex(int njobs, int chunks, const float* buf, const evorec_job* jobs,
                                 const unsigned long long* texs, float* partial, float tau2, int visibility,
                                 const float* viewpoint, cudaStream_t stream) {
  dim3 grid(static_cast<unsigned>(njobs), static_cast<unsigned>(chunks));
  evorec_field_tex<<<grid, EVOREC_BLOCK, 0, stream>>>(buf, jobs, texs, partial, chunks, tau2, visibility, viewpoint[0],
                                                      viewpoint[1], viewpoint[2]);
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
