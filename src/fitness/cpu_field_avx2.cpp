// The CPU backend's field lookups eight query points at a time with AVX2 gathers: the same
// operations in the same order as evorec_transform and evorec_field_sample (no FMA, so the
// values equal the portable loop's), about 2-3x less CPU per lookup on the paper's workload.
// With the visibility test (detect's swarms and turns) the posed normals are rotated and
// tested the same way (evorec_rotate, evorec_visible) and hidden lanes add nothing.
#include "fitness/cpu_field.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include <algorithm>

namespace evorec::fitness {
namespace {

#define EVOREC_AVX2 __attribute__((target("avx2")))

EVOREC_AVX2 inline __m256 Lerp(__m256 a, __m256 b, __m256 t) {
  return _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), t));
}

/// Field values at i and i + 1 for the eight indices of `i` (lanes permuted by kPairOrder):
/// four 64-bit gathers of two lanes' pairs each, split into (at i, at i + 1).
EVOREC_AVX2 inline void GatherPairs(const float* field, __m256i i, __m256* at0, __m256* at1) {
  const long long* base = reinterpret_cast<const long long*>(field);
  const __m256 lo = _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_castsi256_si128(i), 4));
  const __m256 hi =
      _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_extracti128_si256(i, 1), 4));
  *at0 = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
  *at1 = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
}

/// Eight xyzw rows at p, transposed into x, y, z with lanes holding rows (0 2 4 6 1 3 5 7).
EVOREC_AVX2 inline void Transpose(const float* p, __m256* x, __m256* y, __m256* z) {
  const __m256 r0 = _mm256_loadu_ps(p), r1 = _mm256_loadu_ps(p + 8), r2 = _mm256_loadu_ps(p + 16),
               r3 = _mm256_loadu_ps(p + 24);
  const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
  const __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
  *x = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
  *y = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
  *z = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
}

/// evorec_visible of the rotated normals at n for posed points w: ((vx - px) nx + (vy - py) ny)
/// + (vz - pz) nz > 0, lane by lane (all ones where visible).
EVOREC_AVX2 inline __m256 Visible(const float* n, const __m256* m, const __m256* w,
                                  const __m256* v) {
  __m256 nx, ny, nz;
  Transpose(n, &nx, &ny, &nz);
  __m256 dot = _mm256_setzero_ps();
  for (int a = 0; a < 3; ++a) {
    // evorec_rotate: (m0 x + m1 y) + m2 z
    const __m256 r =
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(m[3 * a], nx), _mm256_mul_ps(m[3 * a + 1], ny)),
                      _mm256_mul_ps(m[3 * a + 2], nz));
    const __m256 term = _mm256_mul_ps(_mm256_sub_ps(v[a], w[a]), r);
    dot = a == 0 ? term : _mm256_add_ps(dot, term);
  }
  return _mm256_cmp_ps(dot, _mm256_setzero_ps(), _CMP_GT_OQ);
}

EVOREC_AVX2 void Run(const float* buf, const evorec_job& job, float tau2, const float* viewpoint,
                     double* sum, uint32_t* count, uint32_t* inliers) {
  const float* q = buf + 4 * static_cast<size_t>(job.query_offset);
  const float* normals = viewpoint ? buf + 4 * static_cast<size_t>(job.normal_offset) : nullptr;
  __m256 v[3];
  for (int a = 0; a < 3; ++a) v[a] = _mm256_set1_ps(viewpoint ? viewpoint[a] : 0.0f);
  const float* field = buf + job.field_offset;
  const __m256 zero = _mm256_setzero_ps();
  __m256 m[12];
  for (int i = 0; i < 9; ++i) m[i] = _mm256_set1_ps(job.r[i]);
  for (int i = 0; i < 3; ++i) m[9 + i] = _mm256_set1_ps(job.t[i]);
  const __m256 o[3] = {_mm256_set1_ps(job.origin[0]), _mm256_set1_ps(job.origin[1]),
                       _mm256_set1_ps(job.origin[2])};
  const __m256 hi[3] = {_mm256_set1_ps(float(job.dims[0] - 1)),
                        _mm256_set1_ps(float(job.dims[1] - 1)),
                        _mm256_set1_ps(float(job.dims[2] - 1))};
  const __m256i last[3] = {_mm256_set1_epi32(job.dims[0] - 2), _mm256_set1_epi32(job.dims[1] - 2),
                           _mm256_set1_epi32(job.dims[2] - 2)};
  const __m256 voxel = _mm256_set1_ps(job.voxel), inv = _mm256_set1_ps(job.inv_voxel),
               tau = _mm256_set1_ps(tau2);
  const __m256i nx = _mm256_set1_epi32(job.dims[0]), ny = _mm256_set1_epi32(job.dims[1]);
  const __m256i sy = nx, sz = _mm256_set1_epi32(job.dims[0] * job.dims[1]);
  // GatherPairs returns lanes in the order (P0 P1 Q0 Q1 P2 P3 Q2 Q3) of its two gathers P and Q:
  // indices permuted like this come back in their own lane order.
  const __m256i pair_order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
  __m256d acc_lo = _mm256_setzero_pd(), acc_hi = _mm256_setzero_pd();
  uint32_t in = 0, seen = 0;
  const int n = job.query_count, full = n / 8 * 8;
  for (int base = 0; base < full; base += 8) {
    // Eight xyzw points, transposed: lanes hold points (0 2 4 6 1 3 5 7); every lane is
    // independent, so the order only permutes the terms of the sum.
    __m256 x, y, z;
    Transpose(q + 4 * static_cast<size_t>(base), &x, &y, &z);
    __m256 f[3], w[3], e2 = zero;
    __m256i idx[3];
    for (int a = 0; a < 3; ++a) {
      // evorec_transform: ((m0 x + m1 y) + m2 z) + t, then evorec_field_sample's grid coordinates.
      w[a] = _mm256_add_ps(
          _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(m[3 * a], x), _mm256_mul_ps(m[3 * a + 1], y)),
                        _mm256_mul_ps(m[3 * a + 2], z)),
          m[9 + a]);
      const __m256 u = _mm256_mul_ps(_mm256_sub_ps(w[a], o[a]), inv);
      const __m256 c = _mm256_min_ps(_mm256_max_ps(u, zero), hi[a]);
      const __m256 e = _mm256_mul_ps(_mm256_sub_ps(u, c), voxel);
      e2 = a == 0 ? _mm256_mul_ps(e, e) : _mm256_add_ps(e2, _mm256_mul_ps(e, e));
      idx[a] = _mm256_min_epi32(_mm256_cvttps_epi32(c), last[a]);
      f[a] = _mm256_sub_ps(c, _mm256_cvtepi32_ps(idx[a]));
    }
    const __m256i i0 = _mm256_permutevar8x32_epi32(
        _mm256_add_epi32(
            _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(idx[2], ny), idx[1]), nx),
            idx[0]),
        pair_order);
    __m256 v000, v100, v010, v110, v001, v101, v011, v111;
    GatherPairs(field, i0, &v000, &v100);
    GatherPairs(field, _mm256_add_epi32(i0, sy), &v010, &v110);
    GatherPairs(field, _mm256_add_epi32(i0, sz), &v001, &v101);
    GatherPairs(field, _mm256_add_epi32(i0, _mm256_add_epi32(sz, sy)), &v011, &v111);
    const __m256 a00 = Lerp(v000, v100, f[0]), a10 = Lerp(v010, v110, f[0]);
    const __m256 a01 = Lerp(v001, v101, f[0]), a11 = Lerp(v011, v111, f[0]);
    const __m256 b0 = Lerp(a00, a10, f[1]), b1 = Lerp(a01, a11, f[1]);
    const __m256 d2 = _mm256_add_ps(Lerp(b0, b1, f[2]), e2);
    // rho = min(d2, tau2) (evorec_rho); inliers: d2 <= tau2; hidden points add 0 and count not.
    __m256 rho = _mm256_blendv_ps(tau, d2, _mm256_cmp_ps(d2, tau, _CMP_LT_OQ));
    __m256 inlier = _mm256_cmp_ps(d2, tau, _CMP_LE_OQ);
    if (normals) {
      const __m256 visible = Visible(normals + 4 * static_cast<size_t>(base), m, w, v);
      rho = _mm256_and_ps(rho, visible);
      inlier = _mm256_and_ps(inlier, visible);
      seen += uint32_t(__builtin_popcount(_mm256_movemask_ps(visible)));
    }
    acc_lo = _mm256_add_pd(acc_lo, _mm256_cvtps_pd(_mm256_castps256_ps128(rho)));
    acc_hi = _mm256_add_pd(acc_hi, _mm256_cvtps_pd(_mm256_extractf128_ps(rho, 1)));
    in += uint32_t(__builtin_popcount(_mm256_movemask_ps(inlier)));
  }
  if (!normals) seen = uint32_t(full);
  alignas(32) double s[4];
  _mm256_store_pd(s, _mm256_add_pd(acc_lo, acc_hi));
  double total = (s[0] + s[1]) + (s[2] + s[3]);
  float mt[12];
  std::copy(job.r, job.r + 9, mt);
  std::copy(job.t, job.t + 3, mt + 9);
  for (int i = full; i < n; ++i) {  // the last partial group, by the portable math
    const float* pt = q + 4 * static_cast<size_t>(i);
    float x, y, z;
    evorec_transform(mt, pt[0], pt[1], pt[2], &x, &y, &z);
    if (normals) {
      const float* nn = normals + 4 * static_cast<size_t>(i);
      float nx, ny, nz;
      evorec_rotate(mt, nn[0], nn[1], nn[2], &nx, &ny, &nz);
      if (!evorec_visible(nx, ny, nz, x, y, z, viewpoint[0], viewpoint[1], viewpoint[2])) continue;
    }
    ++seen;
    const float d2 =
        evorec_field_sample(field, job.dims[0], job.dims[1], job.dims[2], job.origin[0],
                            job.origin[1], job.origin[2], job.voxel, job.inv_voxel, x, y, z);
    total += evorec_rho(d2, tau2);
    in += d2 <= tau2;
  }
  *sum = total;
  *count = seen;
  *inliers = in;
}

}  // namespace

bool FieldJobAvx2(const float* buf, const evorec_job& job, float tau2, const float* viewpoint,
                  double* sum, uint32_t* count, uint32_t* inliers) {
  static const bool available = __builtin_cpu_supports("avx2");
  if (!available || job.query_count <= 0 || (viewpoint && job.normal_offset < 0)) return false;
  Run(buf, job, tau2, viewpoint, sum, count, inliers);
  return true;
}

}  // namespace evorec::fitness

#else

namespace evorec::fitness {
bool FieldJobAvx2(const float*, const evorec_job&, float, const float*, double*, uint32_t*,
                  uint32_t*) {
  return false;
}
}  // namespace evorec::fitness

#endif
