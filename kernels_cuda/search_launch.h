// Host-side launchers of the CUDA build of kernels_cl/search.cl (the device-resident search) and
// of the two ceiling kernels evorec-bench measures the card with; each returns the launch's error.
#pragma once
#include <cuda_runtime_api.h>

#include "abi.h"

/// Device pointers of one run's swarm state (see kernels_cl/search.cl); evorec_real is double.
struct EvorecSearchState {
  int* cfg;
  double* coef;
  int* ref;
  double *lo, *hi;
  int* per;
  double *x, *v, *pb, *tr, *pf, *fi, *cri, *tfp, *tcrp;
  int *best, *stag, *running;
  double *res_x, *res_f, *hist;
  int* gens_run;
  float* pose;
};

/// Generation 0 of every particle (particles = swarms * population).
cudaError_t EvorecSearchInit(const EvorecSearchState& st, int particles, cudaStream_t stream);
/// Field fitness partials: blocks = particles * chunks.
cudaError_t EvorecSearchEval(const float* buf, const evorec_job* tmpl, const EvorecSearchState& st,
                             float* partial, int blocks, cudaStream_t stream);
/// Absorb generation g and update to g + 1: one block per swarm.
cudaError_t EvorecSearchStep(int g, const evorec_job* tmpl, const float* partial, const EvorecSearchState& st,
                             int swarms, cudaStream_t stream);
/// Eval + step in one launch (last block per swarm steps); counter has one zeroed int per swarm.
cudaError_t EvorecSearchFused(int g, const float* buf, const evorec_job* tmpl, float* partial, int* counter,
                              const EvorecSearchState& st, int blocks, cudaStream_t stream);

/// The fused launch with field lookups through 3-D textures, texs[r] for reference r; half_fields:
/// 16-bit texels in units of voxel^2.
cudaError_t EvorecSearchFusedTex(int g, const float* buf, const evorec_job* tmpl, const unsigned long long* texs,
                                 int half_fields, float* partial, int* counter, const EvorecSearchState& st,
                                 int blocks, cudaStream_t stream);

/// Field partials with lookups through 3-D textures (the split form of EvorecSearchFusedTex); a
/// block covers `merge` chunks of a particle, so blocks = particles x ceil(chunks / merge).
cudaError_t EvorecSearchEvalTex(const float* buf, const evorec_job* tmpl, const unsigned long long* texs,
                                int half_fields, int merge, const EvorecSearchState& st, float* partial, int blocks,
                                cudaStream_t stream);

/// Ceiling: threads x per_thread trilinear samples (evorec_field_sample, 8 loads each) at hashed
/// positions in a field of nx x ny x nz floats: random (coherent 0) or with each warp's lanes on
/// neighbouring voxels (coherent 1, like the fitness); one float per thread into out.
cudaError_t EvorecGatherCeiling(const float* field, int nx, int ny, int nz, int per_thread, int threads, int coherent,
                                float* out, cudaStream_t stream);
/// The same through a 3-D float texture with hardware trilinear filtering.
cudaError_t EvorecTextureCeiling(cudaTextureObject_t tex, int nx, int ny, int nz, int per_thread, int threads,
                                 int coherent, float* out, cudaStream_t stream);
