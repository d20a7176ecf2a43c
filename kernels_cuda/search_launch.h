// Host-side launchers of the CUDA build of kernels_cl/search.cl (the device-resident search);
// each returns the launch's error. texs: the jobs' 3-D textures (a job with texture < 0 samples
// the buffer; texs may then be null).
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
  int* rng;  // swarms x 3: seed low, seed high, stream swarm
  double *x, *v, *pb, *tr, *pf, *fi, *cri, *tfp, *tcrp;
  int *best, *stag, *running;
  double *res_x, *res_f, *hist;
  int* gens_run;
  float* pose;
};

/// Generation 0 of every particle (particles = swarms * population).
cudaError_t EvorecSearchInit(const EvorecSearchState& st, int particles, cudaStream_t stream);
/// Field fitness partials; a block covers `merge` chunks of a particle, so blocks = particles x
/// ceil(chunks / merge).
cudaError_t EvorecSearchEval(const float* buf, const unsigned long long* texs,
                             const evorec_job* tmpl, int merge, const EvorecSearchState& st,
                             float* partial, int blocks, cudaStream_t stream);
/// Absorb generation g and update to g + 1: one block per swarm.
cudaError_t EvorecSearchStep(int g, const evorec_job* tmpl, const float* partial,
                             const EvorecSearchState& st, int swarms, cudaStream_t stream);
/// Eval + step in one launch (last block per swarm steps); counter has one zeroed int per swarm;
/// blocks = particles x chunks.
cudaError_t EvorecSearchFused(int g, const float* buf, const unsigned long long* texs,
                              const evorec_job* tmpl, float* partial, int* counter,
                              const EvorecSearchState& st, int blocks, cudaStream_t stream);
