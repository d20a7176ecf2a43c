/* Pure math of the batched grid ICP (icp.cl), shared by OpenCL C, CUDA and the host tests: the
   closest-point grid's cell of a point (geometry::ClosestPointGrid's rounding), and the
   point-to-point step from a pass's pair sums by Horn's quaternion method (the rotation that
   Umeyama's SVD gives, from the largest eigenvector of a symmetric 4x4 matrix; a proper
   rotation always). Needs a compat prelude and abi.h first. */
#ifndef EVOREC_ICP_MATH_H
#define EVOREC_ICP_MATH_H

/* Sums of one pass over its pairs (model point r, target point q relative to the pose's t). */
#define EVOREC_ICP_N 0     /* pairs */
#define EVOREC_ICP_D2 1    /* sum of squared pair distances */
#define EVOREC_ICP_R 2     /* sum of r (3) */
#define EVOREC_ICP_Q 5     /* sum of q - t (3) */
#define EVOREC_ICP_RQ 8    /* sum of r (q - t)^T, row-major (9) */
#define EVOREC_ICP_SUMS 17

/* ClosestPointGrid::Clamp: cell coordinate of grid coordinate v on an axis of n cells. */
EVOREC_FUNC int evorec_grid_axis(float v, int n) {
  if (!(v > 0.0f)) return 0;
  return v >= (float)(n - 1) ? n - 1 : (int)v;
}

/* Index of the cell holding (x, y, z) (outside the box: the nearest cell of the box). */
EVOREC_FUNC int evorec_grid_cell(float x, float y, float z, const float* origin, float inv_cell,
                                 const int* dims) {
  int ix = evorec_grid_axis((x - origin[0]) * inv_cell, dims[0]);
  int iy = evorec_grid_axis((y - origin[1]) * inv_cell, dims[1]);
  int iz = evorec_grid_axis((z - origin[2]) * inv_cell, dims[2]);
  return (iz * dims[1] + iy) * dims[0] + ix;
}

/* One pair into the sums: r in the model frame, (dx, dy, dz) = q - t. */
EVOREC_FUNC void evorec_icp_add(float* s, float rx, float ry, float rz, float dx, float dy, float dz,
                                float d2) {
  s[EVOREC_ICP_N] += 1.0f;
  s[EVOREC_ICP_D2] += d2;
  s[EVOREC_ICP_R] += rx;
  s[EVOREC_ICP_R + 1] += ry;
  s[EVOREC_ICP_R + 2] += rz;
  s[EVOREC_ICP_Q] += dx;
  s[EVOREC_ICP_Q + 1] += dy;
  s[EVOREC_ICP_Q + 2] += dz;
  float r[3] = {rx, ry, rz}, d[3] = {dx, dy, dz};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) s[EVOREC_ICP_RQ + 3 * a + b] += r[a] * d[b];
}

/* Eigenvalues (diagonal of a, in place) and eigenvectors (columns of v, row-major 4x4) of the
   symmetric 4x4 matrix a by cyclic Jacobi rotations. */
EVOREC_FUNC void evorec_jacobi4(float* a, float* v) {
  for (int i = 0; i < 16; ++i) v[i] = (i % 5 == 0) ? 1.0f : 0.0f;
  for (int sweep = 0; sweep < 12; ++sweep) {
    float off = 0.0f, diag = 0.0f;
    for (int i = 0; i < 4; ++i) {
      diag += a[5 * i] * a[5 * i];
      for (int j = i + 1; j < 4; ++j) off += a[4 * i + j] * a[4 * i + j];
    }
    if (off <= 1e-12f * diag) return;
    for (int p = 0; p < 3; ++p) {
      for (int q = p + 1; q < 4; ++q) {
        float apq = a[4 * p + q];
        /* negligible: skipped (no rotation runs into subnormal numbers) */
        if (fabs(apq) <= 1e-7f * (fabs(a[4 * p + p]) + fabs(a[4 * q + q]))) continue;
        float theta = (a[4 * q + q] - a[4 * p + p]) / (2.0f * apq);
        float t = (theta >= 0.0f ? 1.0f : -1.0f) / (fabs(theta) + sqrt(theta * theta + 1.0f));
        float c = 1.0f / sqrt(t * t + 1.0f), s = t * c;
        for (int k = 0; k < 4; ++k) { /* a <- a J: columns p, q */
          float akp = a[4 * k + p], akq = a[4 * k + q];
          a[4 * k + p] = c * akp - s * akq;
          a[4 * k + q] = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) { /* a <- J^T a: rows p, q */
          float apk = a[4 * p + k], aqk = a[4 * q + k];
          a[4 * p + k] = c * apk - s * aqk;
          a[4 * q + k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {
          float vkp = v[4 * k + p], vkq = v[4 * k + q];
          v[4 * k + p] = c * vkp - s * vkq;
          v[4 * k + q] = s * vkp + c * vkq;
        }
      }
    }
  }
}

/* The rigid pose (m = {R row-major, t}) minimising the sum of |R r + t - q|^2 over a pass's
   pairs, from its sums s (q taken relative to t0, the pose's translation the pass ran at).
   Needs s[EVOREC_ICP_N] >= 1. */
EVOREC_FUNC void evorec_icp_step(const float* s, const float* t0, float* m) {
  float inv_n = 1.0f / s[EVOREC_ICP_N];
  float mr[3], mq[3], h[9];
  for (int a = 0; a < 3; ++a) {
    mr[a] = s[EVOREC_ICP_R + a] * inv_n;
    mq[a] = s[EVOREC_ICP_Q + a] * inv_n;
  }
  /* The centred cross-covariance per pair: h[a][b] = mean (r_a - mr_a)(d_b - mq_b). */
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) h[3 * a + b] = s[EVOREC_ICP_RQ + 3 * a + b] * inv_n - mr[a] * mq[b];
  float sxx = h[0], sxy = h[1], sxz = h[2], syx = h[3], syy = h[4], syz = h[5], szx = h[6],
        szy = h[7], szz = h[8];
  float n4[16] = {sxx + syy + szz, syz - szy,        szx - sxz,         sxy - syx,
                  syz - szy,       sxx - syy - szz,  sxy + syx,         szx + sxz,
                  szx - sxz,       sxy + syx,        -sxx + syy - szz,  syz + szy,
                  sxy - syx,       szx + sxz,        syz + szy,         -sxx - syy + szz};
  float v[16];
  evorec_jacobi4(n4, v);
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (n4[5 * i] > n4[5 * best]) best = i;
  float w = v[best], x = v[4 + best], y = v[8 + best], z = v[12 + best];
  float norm = sqrt(w * w + x * x + y * y + z * z);
  w /= norm, x /= norm, y /= norm, z /= norm;
  m[0] = w * w + x * x - y * y - z * z;
  m[1] = 2.0f * (x * y - w * z);
  m[2] = 2.0f * (x * z + w * y);
  m[3] = 2.0f * (x * y + w * z);
  m[4] = w * w - x * x + y * y - z * z;
  m[5] = 2.0f * (y * z - w * x);
  m[6] = 2.0f * (x * z - w * y);
  m[7] = 2.0f * (y * z + w * x);
  m[8] = w * w - x * x - y * y + z * z;
  for (int a = 0; a < 3; ++a)
    m[9 + a] = t0[a] + mq[a] - (m[3 * a] * mr[0] + m[3 * a + 1] * mr[1] + m[3 * a + 2] * mr[2]);
}

#endif
