// Host-side entry points of the CUDA parity kernels (cuda_parity_{double,float}.cu): each runs
// whole optimizer loops of several swarms on the GPU and returns every swarm's best history.
#pragma once
#include <cstdint>

/// One loop's settings (plain fields so that they pass to a kernel by value).
struct ParityLoop {
  int method;  ///< 0 pso-global, 1 pso-ring, 2 de
  int adaptive, n, gens, swarms;
  unsigned long long seed;
  double omega, phi1, phi2, vmax_fraction, f, cr, omega_start, omega_end;
};

/// Returns false when CUDA fails (no device, no memory); hist holds (gens + 1) values per swarm.
bool ParityRunDouble(const ParityLoop& a, const double* lo, const double* hi, const int* per,
                     const double* shift, double* hist);
bool ParityRunFloat(const ParityLoop& a, const float* lo, const float* hi, const int* per,
                    const float* shift, float* hist);
/// Philox blocks of n (counter, key) pairs; uniforms u[i] = evorec_u01(ctr[4 i]) in float.
bool ParityPhilox(const uint32_t* ctr, const uint32_t* key, uint32_t* out, float* u, int n);
/// CUDA devices present (0 when the driver or GPU is missing).
int ParityDeviceCount();
