/* The batched grid ICP in the portable subset of OpenCL C (compiled for OpenCL, and for CUDA via
   kernels_cuda/icp.cu): one block per run, every step of geometry::Icp's monotone
   point-to-point loop inside the block (target to model; pairs from the reference's
   closest-point grid). Work-item 0 takes the steps; the others pair points.
   points: every reference's points (float4), grids: their cells (abi.h, evorec_icp_run).
   Needs a compat prelude, abi.h, fitness_math.h, chunk.h and icp_math.h first. */

/* One pass at pose m: every target point with the grid's reference point nearest to its
   pre-image R^T (q - t); the pass's sums (icp_math.h) end in sums, written by work-item 0.
   Its own tree reduction leaves no private array live across a barrier. */
EVOREC_FUNC void evorec_icp_pass(EVOREC_GLOBAL const float* points, EVOREC_GLOBAL const int* grids,
                                 EVOREC_GLOBAL const evorec_icp_run* run,
                                 EVOREC_GLOBAL const float* target, int n_target,
                                 EVOREC_LOCAL_PTR const float* m, EVOREC_LOCAL_PTR float* scratch,
                                 EVOREC_LOCAL_PTR float* sums, int lid) {
  const float origin[3] = {run->origin[0], run->origin[1], run->origin[2]};
  const int dims[3] = {run->dims[0], run->dims[1], run->dims[2]};
  float s[EVOREC_ICP_SUMS], r[12];
  for (int k = 0; k < 12; ++k) r[k] = m[k];
  for (int k = 0; k < EVOREC_ICP_SUMS; ++k) s[k] = 0.0f;
  for (int i = lid; i < n_target; i += EVOREC_BLOCK) {
    float qx, qy, qz, rx, ry, rz, ox, oy, oz;
    EVOREC_LOAD_POINT(target, i, &qx, &qy, &qz);
    const float dx = qx - r[9], dy = qy - r[10], dz = qz - r[11];
    const float px = r[0] * dx + r[3] * dy + r[6] * dz;
    const float py = r[1] * dx + r[4] * dy + r[7] * dz;
    const float pz = r[2] * dx + r[5] * dy + r[8] * dz;
    const int j = grids[run->grid_offset + evorec_grid_cell(px, py, pz, origin, run->inv_cell, dims)];
    if (j < 0) continue;
    EVOREC_LOAD_POINT(points, run->ref_offset + j, &rx, &ry, &rz);
    evorec_rotate(r, rx, ry, rz, &ox, &oy, &oz);
    evorec_icp_add(s, rx, ry, rz, dx, dy, dz, evorec_dist2(ox, oy, oz, dx, dy, dz));
  }
  for (int k = 0; k < EVOREC_ICP_SUMS; ++k) scratch[k * EVOREC_BLOCK + lid] = s[k];
  EVOREC_BARRIER();
  for (int w = EVOREC_BLOCK / 2; w > 0; w >>= 1) {
    if (lid < w)
      for (int k = 0; k < EVOREC_ICP_SUMS; ++k)
        scratch[k * EVOREC_BLOCK + lid] += scratch[k * EVOREC_BLOCK + lid + w];
    EVOREC_BARRIER();
  }
  if (lid == 0)
    for (int k = 0; k < EVOREC_ICP_SUMS; ++k) sums[k] = scratch[k * EVOREC_BLOCK];
  EVOREC_BARRIER();
}

EVOREC_FUNC float evorec_icp_fitness(EVOREC_LOCAL_PTR const float* s) {
  return s[EVOREC_ICP_N] > 0.0f ? s[EVOREC_ICP_D2] / s[EVOREC_ICP_N] : EVOREC_FAR;
}

/* Up to max_iterations steps; a step is kept only when it lowers the fitness, and the run
   stops when it falls by less than min_improvement of its value (IcpOptions::monotone).
   Work-item 0 keeps the run's state in local memory; pass 0 is at the start pose, pass k at
   the k-th step's candidate (one call site: PoCL mishandled a second one). */
EVOREC_BLOCK_KERNEL evorec_grid_icp(EVOREC_GLOBAL const float* points, EVOREC_GLOBAL const int* grids,
                                    EVOREC_GLOBAL const evorec_icp_run* runs,
                                    EVOREC_GLOBAL const float* target, int n_target,
                                    int max_iterations, float min_improvement, int min_pairs,
                                    EVOREC_GLOBAL evorec_icp_out* out) {
  EVOREC_LOCAL float scratch[EVOREC_ICP_SUMS * EVOREC_BLOCK];
  EVOREC_LOCAL float sums[EVOREC_ICP_SUMS]; /* a pass's */
  EVOREC_LOCAL float pose[12];              /* the kept pose */
  EVOREC_LOCAL float next[12];              /* the pose of the next pass */
  EVOREC_LOCAL float fit;
  EVOREC_LOCAL int pairs;
  EVOREC_LOCAL int iterations;
  EVOREC_LOCAL int go;
  const int lid = EVOREC_LOCAL_ID();
  EVOREC_GLOBAL const evorec_icp_run* run = runs + EVOREC_GROUP_X();
  if (lid == 0) {
    for (int k = 0; k < 9; ++k) next[k] = run->r[k];
    for (int k = 0; k < 3; ++k) next[9 + k] = run->t[k];
    fit = EVOREC_FAR;
  }
  EVOREC_BARRIER();
  const float need = (float)(min_pairs > 1 ? min_pairs : 1);
  const int runnable = run->ref_count >= 3 && n_target >= 3;
  for (int it = 0; it <= max_iterations; ++it) {
    evorec_icp_pass(points, grids, run, target, n_target, next, scratch, sums, lid);
    if (lid == 0) {
      const float f = evorec_icp_fitness(sums);
      const float gain = it == 0 ? 1.0f : (fit - f) / (fit > 1e-30f ? fit : 1e-30f);
      go = it == 0 || f < fit;
      if (go) {
        for (int k = 0; k < 12; ++k) pose[k] = next[k];
        fit = f;
        iterations = it;
        pairs = (int)sums[EVOREC_ICP_N];
      }
      go = go && !(gain < min_improvement) && it < max_iterations && runnable &&
           sums[EVOREC_ICP_N] >= need;
      if (go) {
        float t0[3] = {pose[9], pose[10], pose[11]}, sc[EVOREC_ICP_SUMS], c[12];
        for (int k = 0; k < EVOREC_ICP_SUMS; ++k) sc[k] = sums[k];
        evorec_icp_step(sc, t0, c);
        for (int k = 0; k < 12; ++k) next[k] = c[k];
      }
    }
    EVOREC_BARRIER();
    const int more = go;
    EVOREC_BARRIER(); /* every work-item has read go before work-item 0 writes it again */
    if (!more) break;
  }
  if (lid == 0) {
    EVOREC_GLOBAL evorec_icp_out* o = out + EVOREC_GROUP_X();
    for (int k = 0; k < 9; ++k) o->r[k] = pose[k];
    for (int k = 0; k < 3; ++k) o->t[k] = pose[9 + k];
    o->fitness = fit;
    o->iterations = iterations;
    o->pairs = pairs;
    o->pad = 0;
  }
}
