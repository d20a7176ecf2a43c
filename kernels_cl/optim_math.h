/* Per-particle update math of the optimizers (PSO, DE, bounds, rigid decoding) and a Philox RNG,
 * as pure functions in a portable C subset compiled as C++ (host loop), OpenCL C and CUDA, so a
 * device loop runs exactly the host loop's arithmetic and random stream.
 *
 * RNG counter layout (one Philox4x32-10 block gives 4 words):
 *   key     = { seed & 0xffffffff, seed >> 32 }
 *   counter = { swarm, generation, particle, (purpose << 16) | (dimension >> 2) }
 *   draw    = out[dimension & 3]
 * so every random word is a pure function of (seed, swarm, generation, particle, dimension,
 * purpose): adding swarms, changing batch sizes or running on a device changes no other draw.
 * generation 0 is the initialisation; the update that produces generation g (>= 1) uses g.
 * Purposes and their dimensions:
 *   EVOREC_RNG_INIT_X  1  initial position, dims 0..5
 *   EVOREC_RNG_INIT_V  2  initial PSO velocity, dims 0..5
 *   EVOREC_RNG_PSO_R1  3  PSO cognitive coefficient r1, dims 0..5
 *   EVOREC_RNG_PSO_R2  4  PSO social coefficient r2, dims 0..5
 *   EVOREC_RNG_DE_PICK 5  DE: dim 0 -> r1, dim 1 -> r2, dim 2 -> crossover start
 *   EVOREC_RNG_DE_EXP  6  DE exponential crossover: dim L (1..5) decides whether L+1 genes copy
 *   EVOREC_RNG_JDE     7  jDE: dim 0 F-reset test, 1 new F, 2 Cr-reset test, 3 new Cr
 * Uniform reals use the top 23 bits of a word, ((w >> 9) + 0.5) * 2^-23, which is exact in
 * float and double, so the host (double) and a float device see identical uniforms.
 *
 * The host loop (src/optim/optimizer.cpp) that a device loop reproduces, per swarm s:
 *   g = 0: evorec_init_particle for every particle i (DE: no velocity); evaluate; pbest = x.
 *   g >= 1: PSO: nbest = argmin of pbest_f (global) or evorec_ring_best (ring), both from
 *     generation g-1; evorec_pso_particle; evaluate; pbest_i = x_i where f_i < pbest_f_i.
 *     DE: best = evorec_argmin of f from g-1; (adaptive: evorec_jde_adapt) evorec_de_trial
 *     into a separate buffer; evaluate; x_i = trial_i where f_trial <= f_i (and jDE keeps the
 *     tried F, Cr). NaN fitness counts as +infinity. Adaptive PSO inertia:
 *     omega_g = omega_start + (omega_end - omega_start) (g - 1) / max(1, generations - 1).
 *
 * A prelude may define EVOREC_INLINE (else EVOREC_FUNC, else static inline), EVOREC_GLOBAL
 * (address space of state arrays) and EVOREC_REAL_FLOAT (evorec_real = float; default double)
 * before including this file. */
#ifndef EVOREC_OPTIM_MATH_H
#define EVOREC_OPTIM_MATH_H

#ifndef EVOREC_INLINE
#if defined(EVOREC_FUNC) /* the fitness kernels' preludes (compat_opencl.h, compat_cuda.cuh) */
#define EVOREC_INLINE EVOREC_FUNC
#elif defined(__CUDACC__)
#define EVOREC_INLINE static __host__ __device__ inline
#else
#define EVOREC_INLINE static inline
#endif
#endif
#ifndef EVOREC_GLOBAL
#define EVOREC_GLOBAL
#endif

#if defined(__OPENCL_VERSION__)
typedef uint evorec_u32;
typedef ulong evorec_u64;
#elif defined(__CUDACC__)
typedef unsigned int evorec_u32;
typedef unsigned long long evorec_u64;
#else
#include <math.h>
#include <stdint.h>
typedef uint32_t evorec_u32;
typedef uint64_t evorec_u64;
#endif

#ifdef EVOREC_REAL_FLOAT
typedef float evorec_real;
#define EVOREC_R(c) c##f
#else
typedef double evorec_real;
#define EVOREC_R(c) c
#endif

#define EVOREC_DIM 6
#define EVOREC_RNG_INIT_X 1u
#define EVOREC_RNG_INIT_V 2u
#define EVOREC_RNG_PSO_R1 3u
#define EVOREC_RNG_PSO_R2 4u
#define EVOREC_RNG_DE_PICK 5u
#define EVOREC_RNG_DE_EXP 6u
#define EVOREC_RNG_JDE 7u

/* jDE (Brest et al. 2006): probabilities of resetting F / Cr and the range of a new F. */
#define EVOREC_JDE_TAU1 EVOREC_R(0.1)
#define EVOREC_JDE_TAU2 EVOREC_R(0.1)
#define EVOREC_JDE_F_LOWER EVOREC_R(0.1)
#define EVOREC_JDE_F_SPAN EVOREC_R(0.9)

/* ---- Philox4x32-10 (Salmon et al., SC'11), bit-identical to Random123's philox4x32 ---- */

EVOREC_INLINE void evorec_philox4x32_10(const evorec_u32* ctr, const evorec_u32* key,
                                        evorec_u32* out) {
  evorec_u32 c0 = ctr[0], c1 = ctr[1], c2 = ctr[2], c3 = ctr[3];
  evorec_u32 k0 = key[0], k1 = key[1];
  int r;
  for (r = 0; r < 10; ++r) {
    evorec_u64 p0 = (evorec_u64)0xD2511F53u * (evorec_u64)c0;
    evorec_u64 p1 = (evorec_u64)0xCD9E8D57u * (evorec_u64)c2;
    evorec_u32 hi0 = (evorec_u32)(p0 >> 32), lo0 = (evorec_u32)p0;
    evorec_u32 hi1 = (evorec_u32)(p1 >> 32), lo1 = (evorec_u32)p1;
    c0 = hi1 ^ c1 ^ k0;
    c1 = lo1;
    c2 = hi0 ^ c3 ^ k1;
    c3 = lo0;
    k0 += 0x9E3779B9u;
    k1 += 0xBB67AE85u;
  }
  out[0] = c0;
  out[1] = c1;
  out[2] = c2;
  out[3] = c3;
}

/* The 4 words of block (dimension >> 2) of the layout above. */
EVOREC_INLINE void evorec_rng_block(evorec_u64 seed, evorec_u32 swarm, evorec_u32 generation,
                                    evorec_u32 particle, evorec_u32 purpose, evorec_u32 block,
                                    evorec_u32* out) {
  evorec_u32 ctr[4];
  evorec_u32 key[2];
  ctr[0] = swarm;
  ctr[1] = generation;
  ctr[2] = particle;
  ctr[3] = (purpose << 16) | block;
  key[0] = (evorec_u32)(seed & 0xffffffffu);
  key[1] = (evorec_u32)(seed >> 32);
  evorec_philox4x32_10(ctr, key, out);
}

/* One random word: a pure function of (seed, swarm, generation, particle, purpose, dimension). */
EVOREC_INLINE evorec_u32 evorec_draw(evorec_u64 seed, evorec_u32 swarm, evorec_u32 generation,
                                     evorec_u32 particle, evorec_u32 purpose, evorec_u32 dim) {
  evorec_u32 out[4];
  evorec_rng_block(seed, swarm, generation, particle, purpose, dim >> 2, out);
  return out[dim & 3u];
}

/* Uniform in (0, 1) from the top 23 bits: (k + 1/2) 2^-23 has at most 24 significant bits, so
 * it is the same value in float and double. */
EVOREC_INLINE float evorec_u01_float(evorec_u32 w) {
  return ((float)(w >> 9) + 0.5f) * 1.1920928955078125e-07f;
}
EVOREC_INLINE evorec_real evorec_u01(evorec_u32 w) {
  return ((evorec_real)(w >> 9) + EVOREC_R(0.5)) * EVOREC_R(1.1920928955078125e-07);
}
#if !defined(__OPENCL_VERSION__) || defined(cl_khr_fp64)
EVOREC_INLINE double evorec_u01_double(evorec_u32 w) {
  return ((double)(w >> 9) + 0.5) * 1.1920928955078125e-07;
}
/* Uniform in [0, 1) with 53 random bits from two words (w0 gives the high bits). */
EVOREC_INLINE double evorec_u01_double53(evorec_u32 w0, evorec_u32 w1) {
  return ((double)(w0 >> 5) * 67108864.0 + (double)(w1 >> 6)) * 1.1102230246251565e-16;
}
#endif
/* Integer in [0, n) (multiply-shift; n >= 1). */
EVOREC_INLINE evorec_u32 evorec_below(evorec_u32 w, evorec_u32 n) {
  return (evorec_u32)(((evorec_u64)w * (evorec_u64)n) >> 32);
}

/* ---- Topology and fitness bookkeeping ---- */

/* Ring topology K = 1: the neighbourhood of i is {i-1, i, i+1} modulo n. */
EVOREC_INLINE int evorec_ring_left(int i, int n) { return (i + n - 1) % n; }
EVOREC_INLINE int evorec_ring_right(int i, int n) { return (i + 1) % n; }

/* a < b where NaN counts as +infinity (a NaN fitness never wins). */
EVOREC_INLINE int evorec_better(evorec_real a, evorec_real b) {
  return a == a && (b != b || a < b);
}
/* Index of the lowest of f[0..n), the lowest index on ties. */
EVOREC_INLINE int evorec_argmin(EVOREC_GLOBAL const evorec_real* f, int n) {
  int best = 0, k;
  for (k = 1; k < n; ++k)
    if (evorec_better(f[k], f[best])) best = k;
  return best;
}
/* Best of the ring neighbourhood of i: compared in the order i, i-1, i+1. */
EVOREC_INLINE int evorec_ring_best(EVOREC_GLOBAL const evorec_real* f, int n, int i) {
  int best = i, l = evorec_ring_left(i, n), r = evorec_ring_right(i, n);
  if (evorec_better(f[l], f[best])) best = l;
  if (evorec_better(f[r], f[best])) best = r;
  return best;
}

/* ---- Bounds: clamp (velocity reset) for bounded dims, wrap into [lo, hi) for periodic ---- */

EVOREC_INLINE evorec_real evorec_wrap(evorec_real x, evorec_real lo, evorec_real hi) {
  evorec_real range = hi - lo;
  evorec_real t = x - lo;
  t -= range * floor(t / range);
  x = lo + t;
  /* rounding can land exactly on hi (or just below lo): both mean lo */
  if (!(x >= lo && x < hi)) x = lo;
  return x;
}
/* a - b, the shortest way round for periodic dims (so attraction never goes the long way). */
EVOREC_INLINE evorec_real evorec_delta(evorec_real a, evorec_real b, evorec_real lo, evorec_real hi,
                                       int periodic) {
  evorec_real d = a - b;
  if (periodic) {
    evorec_real range = hi - lo;
    d -= range * floor(d / range + EVOREC_R(0.5));
  }
  return d;
}
/* Puts x back into the box; a clamped dim also stops (v = 0). Returns 1 when x was clamped. */
EVOREC_INLINE int evorec_bound(evorec_real* x, evorec_real* v, evorec_real lo, evorec_real hi,
                               int periodic) {
  if (periodic) {
    *x = evorec_wrap(*x, lo, hi);
    return 0;
  }
  if (*x < lo || *x > hi || *x != *x) {
    *x = *x > hi ? hi : lo;
    *v = EVOREC_R(0.0);
    return 1;
  }
  return 0;
}

/* ---- Initialisation (generation 0) ---- */

/* Uniform position in the box and, for PSO, a velocity uniform in [-vmax, vmax] per dim
 * (vmax = vmax_fraction * range; 0 gives zero velocity). Either pointer may be 0. */
EVOREC_INLINE void evorec_init_particle(EVOREC_GLOBAL evorec_real* x, EVOREC_GLOBAL evorec_real* v,
                                        EVOREC_GLOBAL const evorec_real* lo,
                                        EVOREC_GLOBAL const evorec_real* hi,
                                        evorec_real vmax_fraction, evorec_u64 seed,
                                        evorec_u32 swarm, evorec_u32 particle) {
  evorec_u32 wx[8], wv[8];
  int d;
  evorec_rng_block(seed, swarm, 0u, particle, EVOREC_RNG_INIT_X, 0u, wx);
  evorec_rng_block(seed, swarm, 0u, particle, EVOREC_RNG_INIT_X, 1u, wx + 4);
  evorec_rng_block(seed, swarm, 0u, particle, EVOREC_RNG_INIT_V, 0u, wv);
  evorec_rng_block(seed, swarm, 0u, particle, EVOREC_RNG_INIT_V, 1u, wv + 4);
  for (d = 0; d < EVOREC_DIM; ++d) {
    evorec_real range = hi[d] - lo[d];
    if (x) {
      evorec_real p = lo[d] + range * evorec_u01(wx[d]);
      x[d] = p < hi[d] ? p : lo[d];
    }
    if (v) v[d] = vmax_fraction * range * (EVOREC_R(2.0) * evorec_u01(wv[d]) - EVOREC_R(1.0));
  }
}

/* ---- PSO ---- */

/* One dimension: v = omega v + phi1 r1 (pbest - x) + phi2 r2 (nbest - x), |v| <= vmax (when
 * vmax > 0), x += v, then bounds. */
EVOREC_INLINE void evorec_pso_dim(evorec_real* x, evorec_real* v, evorec_real pbest,
                                  evorec_real nbest, evorec_real omega, evorec_real phi1,
                                  evorec_real phi2, evorec_real r1, evorec_real r2,
                                  evorec_real vmax, evorec_real lo, evorec_real hi, int periodic) {
  evorec_real vn = omega * *v + phi1 * r1 * evorec_delta(pbest, *x, lo, hi, periodic) +
                   phi2 * r2 * evorec_delta(nbest, *x, lo, hi, periodic);
  if (vmax > EVOREC_R(0.0)) {
    if (vn > vmax) vn = vmax;
    if (vn < -vmax) vn = -vmax;
  }
  *v = vn;
  *x = *x + vn;
  evorec_bound(x, v, lo, hi, periodic);
}

/* One particle of one swarm moving to generation `generation` (>= 1). nbest is the best
 * personal best of its neighbourhood (whole swarm for the global topology). */
EVOREC_INLINE void evorec_pso_particle(EVOREC_GLOBAL evorec_real* x, EVOREC_GLOBAL evorec_real* v,
                                       EVOREC_GLOBAL const evorec_real* pbest,
                                       EVOREC_GLOBAL const evorec_real* nbest,
                                       EVOREC_GLOBAL const evorec_real* lo,
                                       EVOREC_GLOBAL const evorec_real* hi,
                                       EVOREC_GLOBAL const int* periodic, evorec_real omega,
                                       evorec_real phi1, evorec_real phi2,
                                       evorec_real vmax_fraction, evorec_u64 seed, evorec_u32 swarm,
                                       evorec_u32 generation, evorec_u32 particle) {
  evorec_u32 w1[8], w2[8];
  int d;
  evorec_rng_block(seed, swarm, generation, particle, EVOREC_RNG_PSO_R1, 0u, w1);
  evorec_rng_block(seed, swarm, generation, particle, EVOREC_RNG_PSO_R1, 1u, w1 + 4);
  evorec_rng_block(seed, swarm, generation, particle, EVOREC_RNG_PSO_R2, 0u, w2);
  evorec_rng_block(seed, swarm, generation, particle, EVOREC_RNG_PSO_R2, 1u, w2 + 4);
  for (d = 0; d < EVOREC_DIM; ++d) {
    evorec_real xd = x[d], vd = v[d];
    evorec_pso_dim(&xd, &vd, pbest[d], nbest[d], omega, phi1, phi2, evorec_u01(w1[d]),
                   evorec_u01(w2[d]), vmax_fraction * (hi[d] - lo[d]), lo[d], hi[d], periodic[d]);
    x[d] = xd;
    v[d] = vd;
  }
}

/* ---- DE target-to-best/1/exp ---- */

/* jDE self-adaptation: the F and Cr individual i tries in `generation` (kept if its trial wins). */
EVOREC_INLINE void evorec_jde_adapt(evorec_real f_old, evorec_real cr_old, evorec_u64 seed,
                                    evorec_u32 swarm, evorec_u32 generation, evorec_u32 particle,
                                    evorec_real* f_new, evorec_real* cr_new) {
  evorec_u32 w[4];
  evorec_rng_block(seed, swarm, generation, particle, EVOREC_RNG_JDE, 0u, w);
  *f_new = evorec_u01(w[0]) < EVOREC_JDE_TAU1
               ? EVOREC_JDE_F_LOWER + EVOREC_JDE_F_SPAN * evorec_u01(w[1])
               : f_old;
  *cr_new = evorec_u01(w[2]) < EVOREC_JDE_TAU2 ? evorec_u01(w[3]) : cr_old;
}

/* r1 uniform over {0..n-1} \ {i}, r2 uniform over {0..n-1} \ {i, r1}; needs n >= 3. */
EVOREC_INLINE void evorec_de_pick(evorec_u32 w1, evorec_u32 w2, int n, int i, int* r1, int* r2) {
  int a = (int)evorec_below(w1, (evorec_u32)(n - 1));
  int b = (int)evorec_below(w2, (evorec_u32)(n - 2));
  int lo, hi;
  a = a >= i ? a + 1 : a;
  lo = a < i ? a : i;
  hi = a < i ? i : a;
  if (b >= lo) ++b;
  if (b >= hi) ++b;
  *r1 = a;
  *r2 = b;
}

/* Trial of individual i: mutant v = x_i + F (x_best - x_i) + F (x_r1 - x_r2) (periodic
 * differences the short way), exponential crossover with x_i (start uniform, each further gene
 * with probability cr, at most all 6), then bounds (clamp / wrap). pop is n x 6 row-major. */
EVOREC_INLINE void evorec_de_trial(EVOREC_GLOBAL const evorec_real* pop, int n, int i, int best,
                                   evorec_real f, evorec_real cr,
                                   EVOREC_GLOBAL const evorec_real* lo,
                                   EVOREC_GLOBAL const evorec_real* hi,
                                   EVOREC_GLOBAL const int* periodic, evorec_u64 seed,
                                   evorec_u32 swarm, evorec_u32 generation,
                                   EVOREC_GLOBAL evorec_real* trial) {
  evorec_u32 pick[4], cross[8];
  int r1, r2, start, length, k, d;
  EVOREC_GLOBAL const evorec_real* xi = pop + i * EVOREC_DIM;
  evorec_rng_block(seed, swarm, generation, (evorec_u32)i, EVOREC_RNG_DE_PICK, 0u, pick);
  evorec_rng_block(seed, swarm, generation, (evorec_u32)i, EVOREC_RNG_DE_EXP, 0u, cross);
  evorec_rng_block(seed, swarm, generation, (evorec_u32)i, EVOREC_RNG_DE_EXP, 1u, cross + 4);
  evorec_de_pick(pick[0], pick[1], n, i, &r1, &r2);
  start = (int)evorec_below(pick[2], (evorec_u32)EVOREC_DIM);
  length = 1;
  while (length < EVOREC_DIM && evorec_u01(cross[length]) < cr) ++length;
  for (d = 0; d < EVOREC_DIM; ++d) trial[d] = xi[d];
  for (k = 0; k < length; ++k) {
    evorec_real v, unused = EVOREC_R(0.0);
    d = (start + k) % EVOREC_DIM;
    v = xi[d] + f * evorec_delta(pop[best * EVOREC_DIM + d], xi[d], lo[d], hi[d], periodic[d]) +
        f * evorec_delta(pop[r1 * EVOREC_DIM + d], pop[r2 * EVOREC_DIM + d], lo[d], hi[d],
                         periodic[d]);
    evorec_bound(&v, &unused, lo[d], hi[d], periodic[d]);
    trial[d] = v;
  }
}

/* ---- Rigid encoding: x[0..2] -> rotation (Shoemake's uniform map), x[3..5] = t ---- */

/* u1 in [0,1], u2 and u3 periodic in [0,1): q = (sqrt(1-u1) sin 2pi u2, sqrt(1-u1) cos 2pi u2,
 * sqrt(u1) sin 2pi u3, sqrt(u1) cos 2pi u3) as (x, y, z, w); uniform u gives Haar rotations.
 * R is row-major, p' = R p + t. */
EVOREC_INLINE void evorec_decode_rigid(const evorec_real* x, evorec_real* R, evorec_real* t) {
  evorec_real u1 =
      x[0] < EVOREC_R(0.0) ? EVOREC_R(0.0) : (x[0] > EVOREC_R(1.0) ? EVOREC_R(1.0) : x[0]);
  evorec_real s1 = sqrt(EVOREC_R(1.0) - u1), s2 = sqrt(u1);
  evorec_real a1 = EVOREC_R(6.283185307179586) * x[1], a2 = EVOREC_R(6.283185307179586) * x[2];
  evorec_real qx = s1 * sin(a1), qy = s1 * cos(a1), qz = s2 * sin(a2), qw = s2 * cos(a2);
  R[0] = EVOREC_R(1.0) - EVOREC_R(2.0) * (qy * qy + qz * qz);
  R[1] = EVOREC_R(2.0) * (qx * qy - qw * qz);
  R[2] = EVOREC_R(2.0) * (qx * qz + qw * qy);
  R[3] = EVOREC_R(2.0) * (qx * qy + qw * qz);
  R[4] = EVOREC_R(1.0) - EVOREC_R(2.0) * (qx * qx + qz * qz);
  R[5] = EVOREC_R(2.0) * (qy * qz - qw * qx);
  R[6] = EVOREC_R(2.0) * (qx * qz - qw * qy);
  R[7] = EVOREC_R(2.0) * (qy * qz + qw * qx);
  R[8] = EVOREC_R(1.0) - EVOREC_R(2.0) * (qx * qx + qy * qy);
  t[0] = x[3];
  t[1] = x[4];
  t[2] = x[5];
}

#endif /* EVOREC_OPTIM_MATH_H */
