/* The device-resident search loop in the portable OpenCL C subset (OpenCL at run time, CUDA via
   kernels_cuda/search.cu): PSO / DE updates from optim_math.h, target-centric field fitness from
   fitness_math.h and chunk.h, personal and global bests reduced on the device. Needs, in this
   order: a compat prelude, abi.h, fitness_math.h, chunk.h, optim_math.h (evorec_real double
   unless EVOREC_REAL_FLOAT).

   Particle p = s * P + i (swarm s, particle i); swarm s searches reference ref[s]. Per
   generation: evorec_search_eval (one block per particle and `merge` chunks of EVOREC_CHUNK target
   points) writes partial sums; evorec_search_step (one block per swarm) absorbs them exactly as the host
   loop (src/optim/optimizer.cpp) does and moves the swarm to the next generation.
   evorec_search_fused does both in one launch: the last block of a swarm to finish its chunks
   (an atomic counter per swarm) runs the step. evorec_search_eval_rows (one work-item per
   particle over all target points) replaces evorec_search_eval on CPU devices.
   cfg (ints): see EVOREC_CFG_*; coef (evorec_real): see EVOREC_COEF_*.

   With cfg[EVOREC_CFG_SCENE] the swarms minimise the detector's reference-centric objective
   instead (fitness::SceneObjective): a job's query points are the reference's, posed forward
   (R, t) into the target's field, each partial is EVOREC_PARTIAL floats (sum of rho(d2) with
   tau2 = coef[EVOREC_COEF_TAU2], counted points, inliers; with cfg[EVOREC_CFG_VISIBILITY] only
   points whose posed normal faces the viewpoint count), and f = F / coef[EVOREC_COEF_DIVISOR] -
   inliers / (reference points), F = sum / counted (tau2 when none counts). */

#define EVOREC_CFG_SWARMS 0
#define EVOREC_CFG_POP 1
#define EVOREC_CFG_METHOD 2 /* 0 PSO global, 1 PSO ring, 2 DE */
#define EVOREC_CFG_ADAPTIVE 3
#define EVOREC_CFG_GENS 4
#define EVOREC_CFG_CHUNKS 5
#define EVOREC_CFG_STAGNATION 6
#define EVOREC_CFG_SCENE 7
#define EVOREC_CFG_VISIBILITY 8
#define EVOREC_CFG_COUNT 9

#define EVOREC_COEF_OMEGA 0
#define EVOREC_COEF_PHI1 1
#define EVOREC_COEF_PHI2 2
#define EVOREC_COEF_VMAX 3
#define EVOREC_COEF_F 4
#define EVOREC_COEF_CR 5
#define EVOREC_COEF_OMEGA_START 6
#define EVOREC_COEF_OMEGA_END 7
#define EVOREC_COEF_THRESHOLD 8
#define EVOREC_COEF_TAU2 9
#define EVOREC_COEF_DIVISOR 10
#define EVOREC_COEF_VIEW 11 /* x, y, z */
#define EVOREC_COEF_COUNT 14

/* Swarm state, one pointer each, so kernels take one argument list. */
#define EVOREC_STATE_PARAMS                                                                           \
  EVOREC_GLOBAL const int *cfg, EVOREC_GLOBAL const evorec_real *coef, EVOREC_GLOBAL const int *ref, \
      EVOREC_GLOBAL const evorec_real *lo, EVOREC_GLOBAL const evorec_real *hi,                      \
      EVOREC_GLOBAL const int *per, EVOREC_GLOBAL const int *rng, EVOREC_GLOBAL evorec_real *x, EVOREC_GLOBAL evorec_real *v,      \
      EVOREC_GLOBAL evorec_real *pb, EVOREC_GLOBAL evorec_real *tr, EVOREC_GLOBAL evorec_real *pf,   \
      EVOREC_GLOBAL evorec_real *fi, EVOREC_GLOBAL evorec_real *cri, EVOREC_GLOBAL evorec_real *tfp, \
      EVOREC_GLOBAL evorec_real *tcrp, EVOREC_GLOBAL int *best, EVOREC_GLOBAL int *stag,             \
      EVOREC_GLOBAL int *running, EVOREC_GLOBAL evorec_real *res_x, EVOREC_GLOBAL evorec_real *res_f, \
      EVOREC_GLOBAL evorec_real *hist, EVOREC_GLOBAL int *gens_run, EVOREC_GLOBAL float *pose
#define EVOREC_STATE_ARGS                                                                         \
  cfg, coef, ref, lo, hi, per, rng, x, v, pb, tr, pf, fi, cri, tfp, tcrp, best, stag, running, res_x, \
      res_f, hist, gens_run, pose

/* Swarm s draws from the stream (seed, swarm) = (rng[3s] | rng[3s + 1] << 32, rng[3s + 2]): a
   run's own (seed, s), or in a batch of searches each search's seed and its swarm's index there,
   so a batched search draws exactly what it would alone. */
EVOREC_FUNC evorec_u64 evorec_search_seed(EVOREC_GLOBAL const int* rng, int s) {
  return (evorec_u64)(evorec_u32)rng[3 * s] | ((evorec_u64)(evorec_u32)rng[3 * s + 1] << 32);
}

/* The job the host builds for a pose (src/fitness/layout.cpp): target-centric, target points go
   by M^-1 = (R^T, -R^T t) into the reference frame, from the float pose, -R^T t summed in real;
   scene (forward), reference points go by the float (R, t). */
EVOREC_FUNC void evorec_search_write_pose(EVOREC_GLOBAL const evorec_real* cand, int forward,
                                          EVOREC_GLOBAL float* m) {
  evorec_real xs[EVOREC_DIM], R[9], t[3];
  float Rf[9], tf[3];
  int k, r, c;
  for (k = 0; k < EVOREC_DIM; ++k) xs[k] = cand[k];
  evorec_decode_rigid(xs, R, t);
  for (k = 0; k < 9; ++k) Rf[k] = (float)R[k];
  for (k = 0; k < 3; ++k) tf[k] = (float)t[k];
  if (forward) {
    for (k = 0; k < 9; ++k) m[k] = Rf[k];
    for (k = 0; k < 3; ++k) m[9 + k] = tf[k];
    return;
  }
  for (r = 0; r < 3; ++r) {
    evorec_real s = EVOREC_R(0.0);
    for (c = 0; c < 3; ++c) {
      m[3 * r + c] = Rf[3 * c + r];
      s += (evorec_real)Rf[3 * c + r] * (evorec_real)tf[c];
    }
    m[9 + r] = (float)(-s);
  }
}

/* Generation 0: one work-item per particle of every swarm. */
EVOREC_KERNEL void evorec_search_init(EVOREC_STATE_PARAMS) {
  const int p = EVOREC_GLOBAL_ID();
  const int P = cfg[EVOREC_CFG_POP], S = cfg[EVOREC_CFG_SWARMS];
  const int de = cfg[EVOREC_CFG_METHOD] == 2;
  int s, i, d;
  if (p >= S * P) return;
  s = p / P;
  i = p - s * P;
  evorec_init_particle(x + EVOREC_DIM * p, de ? 0 : v + EVOREC_DIM * p, lo + EVOREC_DIM * s,
                       hi + EVOREC_DIM * s, coef[EVOREC_COEF_VMAX], evorec_search_seed(rng, s),
                       (evorec_u32)rng[3 * s + 2], (evorec_u32)i);
  for (d = 0; d < EVOREC_DIM; ++d) {
    pb[EVOREC_DIM * p + d] = x[EVOREC_DIM * p + d];
    tr[EVOREC_DIM * p + d] = x[EVOREC_DIM * p + d];
    if (de) v[EVOREC_DIM * p + d] = EVOREC_R(0.0);
  }
  pf[p] = EVOREC_R(1.0) / EVOREC_R(0.0);
  fi[p] = coef[EVOREC_COEF_F];
  cri[p] = coef[EVOREC_COEF_CR];
  tfp[p] = fi[p];
  tcrp[p] = cri[p];
  if (i == 0) {
    best[s] = 0;
    stag[s] = 0;
    running[s] = 1;
    res_f[s] = EVOREC_R(1.0) / EVOREC_R(0.0);
    gens_run[s] = 0;
  }
  evorec_search_write_pose(x + EVOREC_DIM * p, cfg[EVOREC_CFG_SCENE], pose + 12 * p);
}

/* Partials per (particle, chunk): 1 float (target-centric), EVOREC_PARTIAL (scene). */
EVOREC_FUNC int evorec_search_np(EVOREC_GLOBAL const int* cfg) {
  return cfg[EVOREC_CFG_SCENE] ? EVOREC_PARTIAL : 1;
}

/* Over query chunks [c0, c0 + merge) under particle p's pose (the job's field lookups through the
   prelude's hook), reduced over the block into acc of work-item 0: the sum of squared field
   distances (target-centric), or (sum of rho(d2), counted, inliers) (scene). scratch holds
   EVOREC_PARTIAL * EVOREC_BLOCK floats. */
EVOREC_FUNC void evorec_search_sum(EVOREC_LOCAL_PTR float* scratch, EVOREC_GLOBAL const float* buf,
                                   EVOREC_TEX_TABLE texs, EVOREC_GLOBAL const evorec_job* job,
                                   EVOREC_GLOBAL const float* mp, int c0, int merge, int chunks,
                                   int lid, EVOREC_GLOBAL const int* cfg,
                                   EVOREC_GLOBAL const evorec_real* coef, float* acc) {
  const int scene = cfg[EVOREC_CFG_SCENE];
  const int vis = scene && cfg[EVOREC_CFG_VISIBILITY];
  const float tau2 = scene ? (float)coef[EVOREC_COEF_TAU2] : EVOREC_FAR;
  const float vx = (float)coef[EVOREC_COEF_VIEW], vy = (float)coef[EVOREC_COEF_VIEW + 1],
              vz = (float)coef[EVOREC_COEF_VIEW + 2];
  float m[12];
  int k, c;
  for (k = 0; k < EVOREC_PARTIAL; ++k) acc[k] = 0.0f;
  for (k = 0; k < 12; ++k) m[k] = mp[k];
  for (c = c0; c < c0 + merge && c < chunks; ++c) {
    evorec_chunk_partial(buf, texs, job, m, c, lid, EVOREC_QPT, vis, vx, vy, vz, tau2, acc);
  }
  /* constant counts (a uniform branch), so acc stays in registers */
  if (scene) {
    evorec_block_sum(scratch, lid, EVOREC_PARTIAL, acc);
  } else {
    evorec_block_sum(scratch, lid, 1, acc);
  }
}

/* partial[p * chunks + c] = sum over chunk c; a block takes `merge` consecutive chunks of one
   particle (fewer block reductions per lookup on large grids), writing their sum into the first
   one's partial and zeros into the others: blocks = particles x ceil(chunks / merge). Stopped
   swarms are skipped. */
EVOREC_BLOCK_KERNEL evorec_search_eval(EVOREC_GLOBAL const float* buf, EVOREC_TEX_TABLE texs,
                                       EVOREC_GLOBAL const evorec_job* tmpl, int merge,
                                       EVOREC_GLOBAL const int* cfg, EVOREC_GLOBAL const evorec_real* coef,
                                       EVOREC_GLOBAL const int* ref,
                                       EVOREC_GLOBAL const int* running,
                                       EVOREC_GLOBAL const float* pose,
                                       EVOREC_GLOBAL float* partial) {
  EVOREC_LOCAL float scratch[EVOREC_PARTIAL * EVOREC_BLOCK];
  const int blk = EVOREC_GROUP_X(), lid = EVOREC_LOCAL_ID();
  const int chunks = cfg[EVOREC_CFG_CHUNKS], P = cfg[EVOREC_CFG_POP], np = evorec_search_np(cfg);
  const int groups = (chunks + merge - 1) / merge;
  const int p = blk / groups, c0 = (blk - p * groups) * merge, s = p / P;
  float acc[EVOREC_PARTIAL];
  int k;
  if (!running[s]) return; /* uniform over the block */
  evorec_search_sum(scratch, buf, texs, tmpl + ref[s], pose + 12 * p, c0, merge, chunks, lid, cfg, coef, acc);
  if (lid == 0) {
    for (k = 0; k < merge && c0 + k < chunks; ++k) {
      EVOREC_GLOBAL float* out = partial + (p * chunks + c0 + k) * np;
      out[0] = k == 0 ? acc[0] : 0.0f;
      if (np > 1) {
        out[1] = k == 0 ? acc[1] : 0.0f;
        out[2] = k == 0 ? acc[2] : 0.0f;
      }
    }
  }
}

/* The scene objective's (sum of rho(d2), counted, inliers) of one particle over all its
   reference points, by one work-item (evorec_search_eval_rows), into out[0..3). */
EVOREC_FUNC void evorec_search_scene_row(EVOREC_GLOBAL const float* buf, EVOREC_GLOBAL const evorec_job* job,
                                         EVOREC_GLOBAL const float* mp, EVOREC_GLOBAL const int* cfg,
                                         EVOREC_GLOBAL const evorec_real* coef, EVOREC_GLOBAL float* out) {
  EVOREC_GLOBAL const float* field = buf + job->field_offset;
  const int vis = cfg[EVOREC_CFG_VISIBILITY];
  const float tau2 = (float)coef[EVOREC_COEF_TAU2];
  const float vx = (float)coef[EVOREC_COEF_VIEW], vy = (float)coef[EVOREC_COEF_VIEW + 1],
              vz = (float)coef[EVOREC_COEF_VIEW + 2];
  float m[12], acc[EVOREC_PARTIAL] = {0.0f, 0.0f, 0.0f};
  int k, i;
  for (k = 0; k < 12; ++k) m[k] = mp[k];
  for (i = 0; i < job->query_count; ++i) {
    const int b = 4 * (job->query_offset + i);
    float qx, qy, qz;
    evorec_transform(m, buf[b], buf[b + 1], buf[b + 2], &qx, &qy, &qz);
    if (vis) {
      const int nb = 4 * (job->normal_offset + i);
      float rx, ry, rz;
      evorec_rotate(m, buf[nb], buf[nb + 1], buf[nb + 2], &rx, &ry, &rz);
      if (!evorec_visible(rx, ry, rz, qx, qy, qz, vx, vy, vz)) continue;
    }
    evorec_accumulate(acc, evorec_field_sample(field, job->dims[0], job->dims[1], job->dims[2], job->origin[0],
                                               job->origin[1], job->origin[2], job->voxel, job->inv_voxel, qx, qy, qz),
                      tau2);
  }
  for (k = 0; k < EVOREC_PARTIAL; ++k) out[k] = acc[k];
}

/* CPU-friendly evaluation: one work-item per particle walks all target points (no barriers; the
   compiler vectorizes across particles), writing the whole sum as the particle's chunk 0. */
EVOREC_KERNEL void evorec_search_eval_rows(EVOREC_GLOBAL const float* buf, EVOREC_GLOBAL const evorec_job* tmpl,
                                           EVOREC_GLOBAL const int* cfg, EVOREC_GLOBAL const evorec_real* coef,
                                           EVOREC_GLOBAL const int* ref,
                                           EVOREC_GLOBAL const int* running, EVOREC_GLOBAL const float* pose,
                                           EVOREC_GLOBAL float* partial) {
  const int p = EVOREC_GLOBAL_ID();
  const int chunks = cfg[EVOREC_CFG_CHUNKS], P = cfg[EVOREC_CFG_POP], S = cfg[EVOREC_CFG_SWARMS];
  EVOREC_GLOBAL const evorec_job* job;
  EVOREC_GLOBAL const float* field;
  float m[12];
  evorec_real sum = EVOREC_R(0.0);
  int k, i, nx, ny, nz;
  if (p >= S * P || !running[p / P]) return;
  if (cfg[EVOREC_CFG_SCENE]) {
    evorec_search_scene_row(buf, tmpl + ref[p / P], pose + 12 * p, cfg, coef, partial + p * chunks * EVOREC_PARTIAL);
    for (k = EVOREC_PARTIAL; k < chunks * EVOREC_PARTIAL; ++k) partial[p * chunks * EVOREC_PARTIAL + k] = 0.0f;
    return;
  }
  job = tmpl + ref[p / P];
  field = buf + job->field_offset;
  nx = job->dims[0];
  ny = job->dims[1];
  nz = job->dims[2];
  for (k = 0; k < 12; ++k) m[k] = pose[12 * p + k];
  for (i = 0; i < job->query_count; ++i) {
    const int b = 4 * (job->query_offset + i);
    float qx, qy, qz;
    evorec_transform(m, buf[b], buf[b + 1], buf[b + 2], &qx, &qy, &qz);
    sum += evorec_field_sample(field, nx, ny, nz, job->origin[0], job->origin[1], job->origin[2], job->voxel,
                               job->inv_voxel, qx, qy, qz);
  }
  partial[p * chunks] = (float)sum;
  for (k = 1; k < chunks; ++k) partial[p * chunks + k] = 0.0f;
}

/* evorec_argmin(f, n) by nt work-items: the lowest value (NaN above +inf, as evorec_better
   orders them), the lowest index among equals. lv, li: nt local slots each. */
EVOREC_FUNC int evorec_search_argmin(EVOREC_GLOBAL const evorec_real* f, int n, int lid, int nt,
                                     EVOREC_LOCAL_PTR evorec_real* lv, EVOREC_LOCAL_PTR int* li) {
  int best = -1, i, w;
  evorec_real bv = EVOREC_R(0.0);
  for (i = lid; i < n; i += nt) {
    const evorec_real v = f[i];
    if (best < 0 || evorec_better(v, bv)) {
      best = i;
      bv = v;
    }
  }
  lv[lid] = bv;
  li[lid] = best;
  EVOREC_BARRIER();
  for (w = nt / 2; w > 0; w >>= 1) {
    if (lid < w) {
      const int j = li[lid + w], k = li[lid];
      if (j >= 0 && (k < 0 || evorec_better(lv[lid + w], lv[lid]) || (!evorec_better(lv[lid], lv[lid + w]) && j < k))) {
        li[lid] = j;
        lv[lid] = lv[lid + w];
      }
    }
    EVOREC_BARRIER();
  }
  best = li[0];
  EVOREC_BARRIER();
  return best;
}

/* The scene objective of a particle from its chunks' partials: F as evorec_reduce makes it (tau2
   when no point counts), then F / divisor - inliers / points, as the host objective computes. */
EVOREC_FUNC evorec_real evorec_search_scene_value(EVOREC_GLOBAL volatile const float* part, int chunks,
                                                  EVOREC_GLOBAL const evorec_real* coef, evorec_real points) {
  float s = 0.0f, n = 0.0f, in = 0.0f, fit;
  int c;
  for (c = 0; c < chunks; ++c) {
    s += part[c * EVOREC_PARTIAL];
    n += part[c * EVOREC_PARTIAL + 1];
    in += part[c * EVOREC_PARTIAL + 2];
  }
  fit = n > 0.0f ? s / n : (float)coef[EVOREC_COEF_TAU2];
  return (evorec_real)fit / coef[EVOREC_COEF_DIVISOR] - (evorec_real)in / points;
}

/* Absorbs generation g of swarm s (fitness = sum of its partials / target points) and, unless it
   stopped or g is the last generation, moves it to g + 1. Run by one block of nt work-items (a
   power of 2); lflag is one local int, lv / li nt local slots each. Reads partials through a volatile pointer: in the fused kernel other
   blocks wrote them during this launch. */
EVOREC_FUNC void evorec_search_step_swarm(int s, int g, int lid, int nt, EVOREC_LOCAL_PTR int* lflag,
                                          EVOREC_LOCAL_PTR evorec_real* lv, EVOREC_LOCAL_PTR int* li,
                                          EVOREC_GLOBAL const evorec_job* tmpl,
                                          EVOREC_GLOBAL volatile const float* partial,
                                          EVOREC_STATE_PARAMS) {
  const int P = cfg[EVOREC_CFG_POP], chunks = cfg[EVOREC_CFG_CHUNKS], G = cfg[EVOREC_CFG_GENS];
  const int method = cfg[EVOREC_CFG_METHOD], de = method == 2;
  const int base = s * P;
  const evorec_u64 seed = evorec_search_seed(rng, s);
  const evorec_u32 stream = (evorec_u32)rng[3 * s + 2];
  const evorec_real count = (evorec_real)tmpl[ref[s]].query_count;
  const int scene = cfg[EVOREC_CFG_SCENE];
  int i, d;
  if (!running[s]) return; /* uniform */
  for (i = lid; i < P; i += nt) {
    const int p = base + i;
    float sum = 0.0f;
    evorec_real f;
    int c;
    if (scene) {
      f = evorec_search_scene_value(partial + p * chunks * EVOREC_PARTIAL, chunks, coef, count);
    } else {
      for (c = 0; c < chunks; ++c) sum += partial[p * chunks + c];
      /* the host loop sees the backend's float fitness: round the same way */
      f = (evorec_real)(float)((evorec_real)sum / count);
    }
    if (f != f) f = EVOREC_R(1.0) / EVOREC_R(0.0);
    if (g == 0) {
      pf[p] = f;
    } else if (de) {
      if (!(f > pf[p])) { /* DE keeps the trial on ties, as the host loop does */
        for (d = 0; d < EVOREC_DIM; ++d) x[EVOREC_DIM * p + d] = tr[EVOREC_DIM * p + d];
        pf[p] = f;
        fi[p] = tfp[p];
        cri[p] = tcrp[p];
      }
    } else if (f < pf[p]) {
      for (d = 0; d < EVOREC_DIM; ++d) pb[EVOREC_DIM * p + d] = x[EVOREC_DIM * p + d];
      pf[p] = f;
    }
  }
  EVOREC_BARRIER();
  i = evorec_search_argmin(pf + base, P, lid, nt, lv, li);
  if (lid == 0) {
    const int b = i;
    const evorec_real bf = pf[base + b];
    int go = 1;
    if (bf < res_f[s]) {
      stag[s] = 0;
    } else {
      stag[s] = stag[s] + 1;
    }
    if (g == 0 || bf < res_f[s]) {
      res_f[s] = bf;
      for (d = 0; d < EVOREC_DIM; ++d) res_x[EVOREC_DIM * s + d] = (de ? x : pb)[EVOREC_DIM * (base + b) + d];
    }
    hist[s * (G + 1) + g] = res_f[s];
    gens_run[s] = g;
    best[s] = b;
    if (res_f[s] <= coef[EVOREC_COEF_THRESHOLD]) go = 0;
    if (g > 0 && cfg[EVOREC_CFG_STAGNATION] > 0 && stag[s] >= cfg[EVOREC_CFG_STAGNATION]) go = 0;
    running[s] = go;
    *lflag = go && g < G;
  }
  EVOREC_BARRIER();
  if (!*lflag) return; /* uniform */
  {
    const int gn = g + 1;
    const int b = best[s];
    const evorec_real omega =
        cfg[EVOREC_CFG_ADAPTIVE]
            ? coef[EVOREC_COEF_OMEGA_START] + (coef[EVOREC_COEF_OMEGA_END] - coef[EVOREC_COEF_OMEGA_START]) *
                                                  (evorec_real)(gn - 1) / (evorec_real)(G - 1 > 1 ? G - 1 : 1)
            : coef[EVOREC_COEF_OMEGA];
    EVOREC_GLOBAL const evorec_real* slo = lo + EVOREC_DIM * s;
    EVOREC_GLOBAL const evorec_real* shi = hi + EVOREC_DIM * s;
    EVOREC_GLOBAL const int* sper = per + EVOREC_DIM * s;
    for (i = lid; i < P; i += nt) {
      const int p = base + i;
      if (de) {
        evorec_real fp = coef[EVOREC_COEF_F], crp = coef[EVOREC_COEF_CR];
        if (cfg[EVOREC_CFG_ADAPTIVE])
          evorec_jde_adapt(fi[p], cri[p], seed, stream, (evorec_u32)gn, (evorec_u32)i, &fp, &crp);
        tfp[p] = fp;
        tcrp[p] = crp;
        evorec_de_trial(x + EVOREC_DIM * base, P, i, b, fp, crp, slo, shi, sper, seed, stream,
                        (evorec_u32)gn, tr + EVOREC_DIM * p);
        evorec_search_write_pose(tr + EVOREC_DIM * p, cfg[EVOREC_CFG_SCENE], pose + 12 * p);
      } else {
        const int nb = method == 1 ? evorec_ring_best(pf + base, P, i) : b;
        evorec_pso_particle(x + EVOREC_DIM * p, v + EVOREC_DIM * p, pb + EVOREC_DIM * p,
                            pb + EVOREC_DIM * (base + nb), slo, shi, sper, omega,
                            coef[EVOREC_COEF_PHI1], coef[EVOREC_COEF_PHI2], coef[EVOREC_COEF_VMAX], seed,
                            stream, (evorec_u32)gn, (evorec_u32)i);
        evorec_search_write_pose(x + EVOREC_DIM * p, cfg[EVOREC_CFG_SCENE], pose + 12 * p);
      }
    }
  }
}

/* One block of EVOREC_BLOCK work-items per swarm. */
EVOREC_BLOCK_KERNEL evorec_search_step(int g, EVOREC_GLOBAL const evorec_job* tmpl,
                                       EVOREC_GLOBAL const float* partial, EVOREC_STATE_PARAMS) {
  EVOREC_LOCAL int lflag;
  EVOREC_LOCAL evorec_real lv[EVOREC_BLOCK];
  EVOREC_LOCAL int li[EVOREC_BLOCK];
  evorec_search_step_swarm(EVOREC_GROUP_X(), g, EVOREC_LOCAL_ID(), EVOREC_BLOCK, &lflag, lv, li, tmpl, partial,
                           EVOREC_STATE_ARGS);
}

/* eval + step in one launch: the block that completes a swarm's last chunk runs its step.
   counter[s] counts finished blocks of swarm s and is reset by that last block. */
EVOREC_BLOCK_KERNEL evorec_search_fused(int g, EVOREC_GLOBAL const float* buf, EVOREC_TEX_TABLE texs,
                                        EVOREC_GLOBAL const evorec_job* tmpl, EVOREC_GLOBAL float* partial,
                                        EVOREC_GLOBAL int* counter, EVOREC_STATE_PARAMS) {
  EVOREC_LOCAL float scratch[EVOREC_PARTIAL * EVOREC_BLOCK];
  EVOREC_LOCAL int lflag;
  EVOREC_LOCAL int llast;
  EVOREC_LOCAL evorec_real lv[EVOREC_BLOCK];
  EVOREC_LOCAL int li[EVOREC_BLOCK];
  const int blk = EVOREC_GROUP_X(), lid = EVOREC_LOCAL_ID();
  const int chunks = cfg[EVOREC_CFG_CHUNKS], P = cfg[EVOREC_CFG_POP], np = evorec_search_np(cfg);
  const int p = blk / chunks, s = p / P;
  float acc[EVOREC_PARTIAL];
  if (!running[s]) return; /* uniform: running[s] changes only in the step, after every block of s */
  evorec_search_sum(scratch, buf, texs, tmpl + ref[s], pose + 12 * p, blk - p * chunks, 1, chunks, lid, cfg, coef,
                    acc);
  if (lid == 0) {
    partial[blk * np] = acc[0];
    if (np > 1) {
      partial[blk * np + 1] = acc[1];
      partial[blk * np + 2] = acc[2];
    }
    EVOREC_DEVICE_FENCE();
    llast = EVOREC_ATOMIC_INC(counter + s) == P * chunks - 1;
    if (llast) {
      counter[s] = 0;
      EVOREC_DEVICE_FENCE();
    }
  }
  EVOREC_BARRIER();
  if (!llast) return; /* uniform */
  evorec_search_step_swarm(s, g, lid, EVOREC_BLOCK, &lflag, lv, li, tmpl, partial, EVOREC_STATE_ARGS);
}
