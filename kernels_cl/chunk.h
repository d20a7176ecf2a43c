/* What fitness.cl and search.cl share: the block reduction and the per-chunk sum of a job's
   field lookups. Needs a compat prelude, abi.h and fitness_math.h first. The prelude supplies
   the hooks: EVOREC_LOAD_POINT (a float4 slot of the buffer), EVOREC_FIELD_LOOKUP (buffer
   samples, or on CUDA the job's texture), EVOREC_TEX_TABLE (the texture table's type) and,
   optionally, EVOREC_WARP_SUM (a sum over a warp: the reduction then shuffles). */
#ifndef EVOREC_CHUNK_H
#define EVOREC_CHUNK_H

/* Sums v[0..n) (n <= 3) over the block; the totals are in v of work-item 0. scratch holds
   n * EVOREC_BLOCK floats. All work-items of the block must call it. */
EVOREC_FUNC void evorec_block_sum(EVOREC_LOCAL_PTR float* scratch, int lid, const int n, float* v) {
  int k, w;
#ifdef EVOREC_WARP_SUM
  const int warps = EVOREC_BLOCK / EVOREC_WARP;
  for (k = 0; k < n; ++k) v[k] = EVOREC_WARP_SUM(v[k]);
  if (lid % EVOREC_WARP == 0) {
    for (k = 0; k < n; ++k) scratch[k * warps + lid / EVOREC_WARP] = v[k];
  }
  EVOREC_BARRIER();
  if (lid == 0) {
    for (k = 0; k < n; ++k) {
      v[k] = 0.0f;
      for (w = 0; w < warps; ++w) v[k] += scratch[k * warps + w];
    }
  }
#else
  for (k = 0; k < n; ++k) scratch[k * EVOREC_BLOCK + lid] = v[k];
  EVOREC_BARRIER();
  for (w = EVOREC_BLOCK / 2; w > 0; w >>= 1) {
    if (lid < w) {
      for (k = 0; k < n; ++k) scratch[k * EVOREC_BLOCK + lid] += scratch[k * EVOREC_BLOCK + lid + w];
    }
    EVOREC_BARRIER();
  }
  for (k = 0; k < n; ++k) v[k] = scratch[k * EVOREC_BLOCK];
#endif
  EVOREC_BARRIER(); /* scratch may be reused */
}

/* acc += (rho(d2), 1, d2 within tau): one counted point. */
EVOREC_FUNC void evorec_accumulate(float* acc, float d2, float tau2) {
  acc[0] += evorec_rho(d2, tau2);
  acc[1] += 1.0f;
  acc[2] += d2 <= tau2 ? 1.0f : 0.0f;
}

/* Adds this work-item's query points of chunk `chunk` (qpt per work-item, EVOREC_BLOCK apart)
   of job: each posed by m = {R, t}, dropped (with visibility) when its posed normal faces away
   from (vx, vy, vz), looked up in the data cloud's field: acc += (rho(d2), 1, d2 <= tau2). */
EVOREC_FUNC void evorec_chunk_partial(EVOREC_GLOBAL const float* buf, EVOREC_TEX_TABLE texs,
                                      EVOREC_GLOBAL const evorec_job* job, const float* m, int chunk,
                                      int lid, const int qpt, int visibility, float vx, float vy,
                                      float vz, float tau2, float* acc) {
  int k;
#pragma unroll
  for (k = 0; k < qpt; ++k) {
    const int i = chunk * qpt * EVOREC_BLOCK + k * EVOREC_BLOCK + lid;
    if (i < job->query_count) {
      float x, y, z, qx, qy, qz;
      int keep = 1;
      EVOREC_LOAD_POINT(buf, job->query_offset + i, &x, &y, &z);
      evorec_transform(m, x, y, z, &qx, &qy, &qz);
      if (visibility) {
        float nx, ny, nz, rx, ry, rz;
        EVOREC_LOAD_POINT(buf, job->normal_offset + i, &nx, &ny, &nz);
        evorec_rotate(m, nx, ny, nz, &rx, &ry, &rz);
        keep = evorec_visible(rx, ry, rz, qx, qy, qz, vx, vy, vz);
      }
      if (keep) evorec_accumulate(acc, EVOREC_FIELD_LOOKUP(buf, texs, job, qx, qy, qz), tau2);
    }
  }
}

/* m = {R (9), t (3)} of a job. */
EVOREC_FUNC void evorec_job_pose(EVOREC_GLOBAL const evorec_job* job, float* m) {
  int i;
  for (i = 0; i < 9; ++i) m[i] = job->r[i];
  for (i = 0; i < 3; ++i) m[9 + i] = job->t[i];
}

#endif
