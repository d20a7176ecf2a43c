/* Pure per-point math of the fitness kernels, shared by OpenCL C, CUDA and the C++ backend:
   rigid transform, squared distance, trilinear field sample (plus squared distance to the box
   outside it), robust rho and the visibility test. Needs a compat prelude and abi.h first. */
#ifndef EVOREC_FITNESS_MATH_H
#define EVOREC_FITNESS_MATH_H

/* (ox, oy, oz) = R (x, y, z) + t with m = {R row-major (9), t (3)}. */
EVOREC_FUNC void evorec_transform(const float* m, float x, float y, float z, float* ox, float* oy,
                                  float* oz) {
  *ox = m[0] * x + m[1] * y + m[2] * z + m[9];
  *oy = m[3] * x + m[4] * y + m[5] * z + m[10];
  *oz = m[6] * x + m[7] * y + m[8] * z + m[11];
}

/* (ox, oy, oz) = R (x, y, z): normals rotate without translation. */
EVOREC_FUNC void evorec_rotate(const float* m, float x, float y, float z, float* ox, float* oy,
                               float* oz) {
  *ox = m[0] * x + m[1] * y + m[2] * z;
  *oy = m[3] * x + m[4] * y + m[5] * z;
  *oz = m[6] * x + m[7] * y + m[8] * z;
}

EVOREC_FUNC float evorec_dist2(float ax, float ay, float az, float bx, float by, float bz) {
  float dx = ax - bx, dy = ay - by, dz = az - bz;
  return dx * dx + dy * dy + dz * dz;
}

EVOREC_FUNC float evorec_minf(float a, float b) { return a < b ? a : b; }

/* Robust truncation rho(d2) = min(d2, tau^2). */
EVOREC_FUNC float evorec_rho(float d2, float tau2) { return d2 < tau2 ? d2 : tau2; }

/* A posed point (p) with posed normal (n) is visible when the normal faces the viewpoint (v). */
EVOREC_FUNC int evorec_visible(float nx, float ny, float nz, float px, float py, float pz, float vx,
                               float vy, float vz) {
  return (vx - px) * nx + (vy - py) * ny + (vz - pz) * nz > 0.0f;
}

EVOREC_FUNC float evorec_clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* Squared distance at (x, y, z) from a grid of squared distances: trilinear inside the box;
   outside it, the sample at the nearest box point plus the squared distance to that point. */
EVOREC_FUNC float evorec_field_sample(EVOREC_GLOBAL const float* field, int nx, int ny, int nz,
                                      float ox, float oy, float oz, float voxel, float inv_voxel,
                                      float x, float y, float z) {
  float ux = (x - ox) * inv_voxel, uy = (y - oy) * inv_voxel, uz = (z - oz) * inv_voxel;
  float cx = evorec_clampf(ux, 0.0f, (float)(nx - 1));
  float cy = evorec_clampf(uy, 0.0f, (float)(ny - 1));
  float cz = evorec_clampf(uz, 0.0f, (float)(nz - 1));
  float ex = (ux - cx) * voxel, ey = (uy - cy) * voxel, ez = (uz - cz) * voxel;
  /* c >= 0 after the clamp, so truncation is floor (and needs no libm call on the host). */
  int ix = (int)cx, iy = (int)cy, iz = (int)cz;
  ix = ix > nx - 2 ? nx - 2 : ix;
  iy = iy > ny - 2 ? ny - 2 : iy;
  iz = iz > nz - 2 ? nz - 2 : iz;
  float fx = cx - (float)ix, fy = cy - (float)iy, fz = cz - (float)iz;
  int sx = 1, sy = nx, sz = nx * ny;
  int i0 = (iz * ny + iy) * nx + ix;
  float v000 = field[i0], v100 = field[i0 + sx];
  float v010 = field[i0 + sy], v110 = field[i0 + sy + sx];
  float v001 = field[i0 + sz], v101 = field[i0 + sz + sx];
  float v011 = field[i0 + sz + sy], v111 = field[i0 + sz + sy + sx];
  float a00 = v000 + (v100 - v000) * fx, a10 = v010 + (v110 - v010) * fx;
  float a01 = v001 + (v101 - v001) * fx, a11 = v011 + (v111 - v011) * fx;
  float b0 = a00 + (a10 - a00) * fy, b1 = a01 + (a11 - a01) * fy;
  return b0 + (b1 - b0) * fz + (ex * ex + ey * ey + ez * ez);
}

#endif
