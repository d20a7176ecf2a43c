// CUDA only: a field lookup through a 3-D texture with hardware trilinear filtering, the
// texture counterpart of evorec_field_sample (kernels_cl/fitness_math.h). The hardware's weights
// have 8 fractional bits, so the value is the exact interpolation at a point within voxel/512
// per axis of the query; outside the grid it clamps to the box and adds the squared distance.
// scale multiplies the texel (1, or voxel^2 for fields stored in units of voxel^2).
#pragma once
#include <cuda_runtime.h>

#include "abi.h"

static __device__ __forceinline__ float EvorecTexSample(cudaTextureObject_t tex, const evorec_job* job, float scale,
                                                        float x, float y, float z) {
  const float ih = job->inv_voxel, h = job->voxel;
  const float ux = (x - job->origin[0]) * ih, uy = (y - job->origin[1]) * ih, uz = (z - job->origin[2]) * ih;
  const float cx = fminf(fmaxf(ux, 0.0f), (float)(job->dims[0] - 1));
  const float cy = fminf(fmaxf(uy, 0.0f), (float)(job->dims[1] - 1));
  const float cz = fminf(fmaxf(uz, 0.0f), (float)(job->dims[2] - 1));
  const float ex = (ux - cx) * h, ey = (uy - cy) * h, ez = (uz - cz) * h;
  return tex3D<float>(tex, cx + 0.5f, cy + 0.5f, cz + 0.5f) * scale + (ex * ex + ey * ey + ez * ez);
}

// The EVOREC_FIELD_LOOKUP hook of the CUDA prelude: job's texture texs[job->texture] when it has
// one (uniform over a block), else the buffer sample.
static __device__ __forceinline__ float evorec_field_lookup(const float* buf, const unsigned long long* texs,
                                                            const evorec_job* job, float x, float y, float z) {
  if (job->texture >= 0) return EvorecTexSample(texs[job->texture], job, job->texture_scale, x, y, z);
  return evorec_field_sample(buf + job->field_offset, job->dims[0], job->dims[1], job->dims[2], job->origin[0],
                             job->origin[1], job->origin[2], job->voxel, job->inv_voxel, x, y, z);
}
