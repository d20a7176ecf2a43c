/* The fitness kernels in a portable subset of OpenCL C (compiled for OpenCL, and for CUDA via
   kernels_cuda/fitness.cu). A block handles EVOREC_CHUNK (field: EVOREC_FIELD_CHUNK) query points
   of one job: it writes
   (sum of rho(d2), counted points, inliers) to partial[(job * chunks + chunk) * 3], and
   evorec_reduce turns the chunks into one fitness and inlier count per job.
   tau2: robust truncation (EVOREC_FAR: none); visibility: drop points whose posed normal
   faces away from (vx, vy, vz). Needs a compat prelude, abi.h, fitness_math.h and chunk.h first. */

/* Loads this thread's query points of job (posed into the data frame) and marks the valid ones. */
EVOREC_FUNC void evorec_load_queries(EVOREC_GLOBAL const float* buf, EVOREC_GLOBAL const evorec_job* job,
                                     const float* m, int chunk, int lid, int visibility, float vx,
                                     float vy, float vz, const int qpt, float* qx, float* qy, float* qz,
                                     int* valid) {
#pragma unroll
  for (int k = 0; k < qpt; ++k) {
    int i = chunk * qpt * EVOREC_BLOCK + k * EVOREC_BLOCK + lid;
    valid[k] = i < job->query_count;
    qx[k] = 0.0f;
    qy[k] = 0.0f;
    qz[k] = 0.0f;
    if (valid[k]) {
      float x, y, z;
      EVOREC_LOAD_POINT(buf, job->query_offset + i, &x, &y, &z);
      evorec_transform(m, x, y, z, &qx[k], &qy[k], &qz[k]);
      if (visibility) {
        float nx, ny, nz, rx, ry, rz;
        EVOREC_LOAD_POINT(buf, job->normal_offset + i, &nx, &ny, &nz);
        evorec_rotate(m, nx, ny, nz, &rx, &ry, &rz);
        valid[k] = evorec_visible(rx, ry, rz, qx[k], qy[k], qz[k], vx, vy, vz);
      }
    }
  }
}

/* Writes the block's (sum of rho(d2), counted points, inliers) as this chunk's partial. */
EVOREC_FUNC void evorec_write_partial(EVOREC_LOCAL_PTR float* scratch, int lid, float* acc,
                                      EVOREC_GLOBAL float* out) {
  evorec_block_sum(scratch, lid, EVOREC_PARTIAL, acc);
  if (lid == 0) {
    out[0] = acc[0];
    out[1] = acc[1];
    out[2] = acc[2];
  }
}

/* Exact: brute-force nearest neighbour over the data cloud, staged through local memory. */
EVOREC_BLOCK_KERNEL evorec_exact(EVOREC_GLOBAL const float* buf, EVOREC_GLOBAL const evorec_job* jobs,
                                 EVOREC_GLOBAL float* partial, int chunks, float tau2, int visibility,
                                 float vx, float vy, float vz) {
  EVOREC_LOCAL float sx[EVOREC_TILE];
  EVOREC_LOCAL float sy[EVOREC_TILE];
  EVOREC_LOCAL float sz[EVOREC_TILE];
  EVOREC_LOCAL float scratch[EVOREC_PARTIAL * EVOREC_BLOCK];
  const int j = EVOREC_GROUP_X(), chunk = EVOREC_GROUP_Y(), lid = EVOREC_LOCAL_ID();
  EVOREC_GLOBAL const evorec_job* job = jobs + j;
  EVOREC_GLOBAL float* out = partial + (j * chunks + chunk) * EVOREC_PARTIAL;
  if (chunk * EVOREC_CHUNK >= job->query_count) { /* uniform over the block */
    if (lid == 0) {
      out[0] = 0.0f;
      out[1] = 0.0f;
      out[2] = 0.0f;
    }
    return;
  }
  float m[12], acc[EVOREC_PARTIAL] = {0.0f, 0.0f, 0.0f};
  evorec_job_pose(job, m);
  float qx[EVOREC_QPT], qy[EVOREC_QPT], qz[EVOREC_QPT], best[EVOREC_QPT];
  int valid[EVOREC_QPT];
  evorec_load_queries(buf, job, m, chunk, lid, visibility, vx, vy, vz, EVOREC_QPT, qx, qy, qz, valid);
  for (int k = 0; k < EVOREC_QPT; ++k) best[k] = EVOREC_FAR;
  const int doff = job->data_offset, dcount = job->data_count;
  for (int base = 0; base < dcount; base += EVOREC_TILE) {
    EVOREC_BARRIER();
    for (int i = lid; i < EVOREC_TILE; i += EVOREC_BLOCK) {
      if (base + i < dcount) {
        int b = 4 * (doff + base + i);
        sx[i] = buf[b];
        sy[i] = buf[b + 1];
        sz[i] = buf[b + 2];
      }
    }
    EVOREC_BARRIER();
    const int n = dcount - base < EVOREC_TILE ? dcount - base : EVOREC_TILE;
    for (int i = 0; i < n; ++i) {
      const float px = sx[i], py = sy[i], pz = sz[i];
#pragma unroll
      for (int k = 0; k < EVOREC_QPT; ++k) {
        best[k] = evorec_minf(best[k], evorec_dist2(qx[k], qy[k], qz[k], px, py, pz));
      }
    }
  }
  for (int k = 0; k < EVOREC_QPT; ++k) {
    if (valid[k]) evorec_accumulate(acc, best[k], tau2);
  }
  evorec_write_partial(scratch, lid, acc, out);
}

/* Field: one lookup per query point in the data cloud's squared-distance grid (a buffer sample,
   or on CUDA the job's texture in texs); a block takes EVOREC_FIELD_CHUNK points (more per thread
   than exact, to amortize the block reduction). */
EVOREC_BLOCK_KERNEL evorec_field(EVOREC_GLOBAL const float* buf, EVOREC_GLOBAL const evorec_job* jobs,
                                 EVOREC_TEX_TABLE texs, EVOREC_GLOBAL float* partial, int chunks,
                                 float tau2, int visibility, float vx, float vy, float vz) {
  EVOREC_LOCAL float scratch[EVOREC_PARTIAL * EVOREC_BLOCK];
  const int j = EVOREC_GROUP_X(), chunk = EVOREC_GROUP_Y(), lid = EVOREC_LOCAL_ID();
  EVOREC_GLOBAL const evorec_job* job = jobs + j;
  EVOREC_GLOBAL float* out = partial + (j * chunks + chunk) * EVOREC_PARTIAL;
  if (chunk * EVOREC_FIELD_CHUNK >= job->query_count) {
    if (lid == 0) {
      out[0] = 0.0f;
      out[1] = 0.0f;
      out[2] = 0.0f;
    }
    return;
  }
  float m[12], acc[EVOREC_PARTIAL] = {0.0f, 0.0f, 0.0f};
  evorec_job_pose(job, m);
  evorec_chunk_partial(buf, texs, job, m, chunk, lid, EVOREC_FIELD_QPT, visibility, vx, vy, vz, tau2, acc);
  evorec_write_partial(scratch, lid, acc, out);
}

/* One thread per job: sums the chunks; fitness = sum / count, or empty_value with no points. */
EVOREC_KERNEL void evorec_reduce(EVOREC_GLOBAL const float* partial, int chunks, int njobs,
                                 float empty_value, EVOREC_GLOBAL float* result) {
  const int j = EVOREC_GLOBAL_ID();
  if (j >= njobs) return;
  float s = 0.0f, c = 0.0f, in = 0.0f;
  for (int k = 0; k < chunks; ++k) {
    EVOREC_GLOBAL const float* p = partial + (j * chunks + k) * EVOREC_PARTIAL;
    s += p[0];
    c += p[1];
    in += p[2];
  }
  result[2 * j] = c > 0.0f ? s / c : empty_value;
  result[2 * j + 1] = in;
}

/* Field construction on the device: each sample's exact squared distance to the data cloud, by
   the same tiled brute force as evorec_exact; samples are x fastest, then y, then z. */
EVOREC_BLOCK_KERNEL evorec_field_build(EVOREC_GLOBAL float* buf, int data_offset, int data_count,
                                       int field_offset, int nx, int ny, int nz, float ox, float oy,
                                       float oz, float voxel) {
  EVOREC_LOCAL float sx[EVOREC_TILE];
  EVOREC_LOCAL float sy[EVOREC_TILE];
  EVOREC_LOCAL float sz[EVOREC_TILE];
  const int lid = EVOREC_LOCAL_ID(), block = EVOREC_GROUP_X();
  const int total = nx * ny * nz;
  float qx[EVOREC_QPT], qy[EVOREC_QPT], qz[EVOREC_QPT], best[EVOREC_QPT];
  for (int k = 0; k < EVOREC_QPT; ++k) {
    int i = block * EVOREC_CHUNK + k * EVOREC_BLOCK + lid;
    int x = i % nx, y = (i / nx) % ny, z = i / (nx * ny);
    qx[k] = ox + (float)x * voxel;
    qy[k] = oy + (float)y * voxel;
    qz[k] = oz + (float)z * voxel;
    best[k] = EVOREC_FAR;
  }
  for (int base = 0; base < data_count; base += EVOREC_TILE) {
    EVOREC_BARRIER();
    for (int i = lid; i < EVOREC_TILE; i += EVOREC_BLOCK) {
      if (base + i < data_count) {
        int b = 4 * (data_offset + base + i);
        sx[i] = buf[b];
        sy[i] = buf[b + 1];
        sz[i] = buf[b + 2];
      }
    }
    EVOREC_BARRIER();
    const int n = data_count - base < EVOREC_TILE ? data_count - base : EVOREC_TILE;
    for (int i = 0; i < n; ++i) {
      const float px = sx[i], py = sy[i], pz = sz[i];
#pragma unroll
      for (int k = 0; k < EVOREC_QPT; ++k) {
        best[k] = evorec_minf(best[k], evorec_dist2(qx[k], qy[k], qz[k], px, py, pz));
      }
    }
  }
  for (int k = 0; k < EVOREC_QPT; ++k) {
    int i = block * EVOREC_CHUNK + k * EVOREC_BLOCK + lid;
    if (i < total) buf[field_offset + i] = best[k];
  }
}
