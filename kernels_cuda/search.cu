// CUDA build of the device-resident search (kernels_cl/search.cl, the same source the OpenCL
// engine compiles at run time) in double-precision optimizer state; the CUDA prelude's hooks
// make its field lookups textures when a job has one, and its block sums warp shuffles.
// Built with -fmad=false so the update arithmetic rounds like the host loop's.
#include <cuda_runtime.h>

#include "compat_cuda.cuh"
// clang-format off
#include "abi.h"
#include "fitness_math.h"
#include "tex_sample.cuh"
#include "chunk.h"
#include "optim_math.h"
#include "search.cl"
// clang-format on
#include "search_launch.h"

#define EVOREC_ST(st)                                                                            \
  st.cfg, st.coef, st.ref, st.lo, st.hi, st.per, st.rng, st.x, st.v, st.pb, st.tr, st.pf, st.fi, \
      st.cri, st.tfp, st.tcrp, st.best, st.stag, st.running, st.res_x, st.res_f, st.hist,        \
      st.gens_run, st.pose

cudaError_t EvorecSearchInit(const EvorecSearchState& st, int particles, cudaStream_t stream) {
  const int threads = 64;
  evorec_search_init<<<(particles + threads - 1) / threads, threads, 0, stream>>>(EVOREC_ST(st));
  return cudaGetLastError();
}

cudaError_t EvorecSearchEval(const float* buf, const unsigned long long* texs, const evorec_job* tmpl, int merge,
                             const EvorecSearchState& st, float* partial, int blocks, cudaStream_t stream) {
  evorec_search_eval<<<blocks, EVOREC_BLOCK, 0, stream>>>(buf, texs, tmpl, merge, st.cfg, st.coef, st.ref,
                                                          st.running, st.pose, partial);
  return cudaGetLastError();
}

cudaError_t EvorecSearchStep(int g, const evorec_job* tmpl, const float* partial, const EvorecSearchState& st,
                             int swarms, cudaStream_t stream) {
  evorec_search_step<<<swarms, EVOREC_BLOCK, 0, stream>>>(g, tmpl, partial, EVOREC_ST(st));
  return cudaGetLastError();
}

cudaError_t EvorecSearchFused(int g, const float* buf, const unsigned long long* texs, const evorec_job* tmpl,
                              float* partial, int* counter, const EvorecSearchState& st, int blocks,
                              cudaStream_t stream) {
  evorec_search_fused<<<blocks, EVOREC_BLOCK, 0, stream>>>(g, buf, texs, tmpl, partial, counter, EVOREC_ST(st));
  return cudaGetLastError();
}
