// Test kernels for cuda_parity_test.cpp: the whole PSO / DE loop of one swarm per thread on
// optim_math.h, mirroring the OpenCL parity kernel. Included once per precision with
// EVOREC_PARITY_NAME(x) naming its symbols and EVOREC_PARITY_RUN its entry point.
#include <cuda_runtime.h>

#include "cuda_parity.h"
#include "kernels_cl/optim_math.h"

static __device__ evorec_real EVOREC_PARITY_NAME(Sphere)(const evorec_real* x,
                                                         const evorec_real* shift) {
  evorec_real sum = 0;
  for (int d = 0; d < 6; ++d) sum += (x[d] - shift[d]) * (x[d] - shift[d]);
  return sum;
}

__global__ void EVOREC_PARITY_NAME(Run)(ParityLoop a, const evorec_real* lo_all,
                                        const evorec_real* hi_all, const int* per_all,
                                        const evorec_real* shift_all, evorec_real* x_all,
                                        evorec_real* v_all, evorec_real* pb_all,
                                        evorec_real* pf_all, evorec_real* fi_all,
                                        evorec_real* cri_all, evorec_real* tf_all,
                                        evorec_real* tcr_all, evorec_real* hist) {
  const int s = blockIdx.x * blockDim.x + threadIdx.x;
  if (s >= a.swarms) return;
  const int n = a.n, gens = a.gens, de = a.method == 2;
  const evorec_real F = (evorec_real)a.f, CR = (evorec_real)a.cr;
  const evorec_real* lo = lo_all + 6 * s;
  const evorec_real* hi = hi_all + 6 * s;
  const int* per = per_all + 6 * s;
  const evorec_real* shift = shift_all + 6 * s;
  evorec_real* x = x_all + 6 * n * s;
  evorec_real* v = v_all + 6 * n * s;  // PSO velocity; DE trial
  evorec_real* pb = pb_all + 6 * n * s;
  evorec_real* pf = pf_all + n * s;
  evorec_real* fi = fi_all + n * s;
  evorec_real* cri = cri_all + n * s;
  evorec_real* tf = tf_all + n * s;
  evorec_real* tcr = tcr_all + n * s;
  for (int i = 0; i < n; ++i) {
    evorec_init_particle(x + 6 * i, de ? nullptr : v + 6 * i, lo, hi, (evorec_real)a.vmax_fraction,
                         a.seed, (evorec_u32)s, (evorec_u32)i);
    pf[i] = EVOREC_PARITY_NAME(Sphere)(x + 6 * i, shift);
    for (int d = 0; d < 6; ++d) pb[6 * i + d] = x[6 * i + d];
    fi[i] = F;
    cri[i] = CR;
  }
  int best = evorec_argmin(pf, n);
  hist[(gens + 1) * s] = pf[best];
  for (int g = 1; g <= gens; ++g) {
    const evorec_real w = a.adaptive ? (evorec_real)a.omega_start +
                                           ((evorec_real)a.omega_end - (evorec_real)a.omega_start) *
                                               (evorec_real)(g - 1) /
                                               (evorec_real)(gens > 1 ? gens - 1 : 1)
                                     : (evorec_real)a.omega;
    for (int i = 0; i < n; ++i) {
      if (de) {
        evorec_real fp = F, cp = CR;
        if (a.adaptive)
          evorec_jde_adapt(fi[i], cri[i], a.seed, (evorec_u32)s, (evorec_u32)g, (evorec_u32)i, &fp,
                           &cp);
        tf[i] = fp;
        tcr[i] = cp;
        evorec_de_trial(x, n, i, best, fp, cp, lo, hi, per, a.seed, (evorec_u32)s, (evorec_u32)g,
                        v + 6 * i);
      } else {
        const int nb = a.method == 1 ? evorec_ring_best(pf, n, i) : best;
        evorec_pso_particle(x + 6 * i, v + 6 * i, pb + 6 * i, pb + 6 * nb, lo, hi, per, w,
                            (evorec_real)a.phi1, (evorec_real)a.phi2, (evorec_real)a.vmax_fraction,
                            a.seed, (evorec_u32)s, (evorec_u32)g, (evorec_u32)i);
      }
    }
    for (int i = 0; i < n; ++i) {
      evorec_real* c = de ? v + 6 * i : x + 6 * i;
      const evorec_real f = EVOREC_PARITY_NAME(Sphere)(c, shift);
      if (de ? !(f > pf[i]) : f < pf[i]) {
        for (int d = 0; d < 6; ++d) (de ? x : pb)[6 * i + d] = c[d];
        pf[i] = f;
        if (de) {
          fi[i] = tf[i];
          cri[i] = tcr[i];
        }
      }
    }
    best = evorec_argmin(pf, n);
    hist[(gens + 1) * s + g] = pf[best];
  }
}

template <class T>
static T* EVOREC_PARITY_NAME(Upload)(const T* host, size_t count, bool* ok) {
  T* dev = nullptr;
  *ok = *ok && cudaMalloc(&dev, count * sizeof(T)) == cudaSuccess;
  if (*ok && host)
    *ok = cudaMemcpy(dev, host, count * sizeof(T), cudaMemcpyHostToDevice) == cudaSuccess;
  return dev;
}

bool EVOREC_PARITY_RUN(const ParityLoop& a, const evorec_real* lo, const evorec_real* hi,
                       const int* per, const evorec_real* shift, evorec_real* hist) {
  bool ok = true;
  const size_t ns = a.swarms, n = a.n;
  evorec_real* d_lo = EVOREC_PARITY_NAME(Upload)(lo, 6 * ns, &ok);
  evorec_real* d_hi = EVOREC_PARITY_NAME(Upload)(hi, 6 * ns, &ok);
  int* d_per = EVOREC_PARITY_NAME(Upload)(per, 6 * ns, &ok);
  evorec_real* d_shift = EVOREC_PARITY_NAME(Upload)(shift, 6 * ns, &ok);
  evorec_real* buf[9];
  const size_t sizes[9] = {6 * n * ns, 6 * n * ns, 6 * n * ns,
                           n * ns,     n * ns,     n * ns,
                           n * ns,     n * ns,     (size_t)(a.gens + 1) * ns};
  for (int k = 0; k < 9; ++k)
    buf[k] = EVOREC_PARITY_NAME(Upload)((const evorec_real*)nullptr, sizes[k], &ok);
  if (ok) {
    EVOREC_PARITY_NAME(Run)<<<(a.swarms + 63) / 64, 64>>>(a, d_lo, d_hi, d_per, d_shift, buf[0],
                                                          buf[1], buf[2], buf[3], buf[4], buf[5],
                                                          buf[6], buf[7], buf[8]);
    ok = cudaDeviceSynchronize() == cudaSuccess;
  }
  if (ok)
    ok = cudaMemcpy(hist, buf[8], sizes[8] * sizeof(evorec_real), cudaMemcpyDeviceToHost) ==
         cudaSuccess;
  for (void* p : {(void*)d_lo, (void*)d_hi, (void*)d_per, (void*)d_shift}) cudaFree(p);
  for (evorec_real* p : buf) cudaFree(p);
  return ok;
}
