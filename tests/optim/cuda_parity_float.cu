// optim_math.h in float on CUDA, as a device loop would run it; plus the Philox / uniform check.
#define EVOREC_REAL_FLOAT
#define EVOREC_PARITY_NAME(x) x##Float
#define EVOREC_PARITY_RUN ParityRunFloat
#include "cuda_parity_kernels.cuh"

__global__ void PhiloxKernel(const uint32_t* ctr, const uint32_t* key, uint32_t* out, float* u,
                             int n) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  evorec_philox4x32_10(ctr + 4 * i, key + 2 * i, out + 4 * i);
  u[i] = evorec_u01(ctr[4 * i]);
}

bool ParityPhilox(const uint32_t* ctr, const uint32_t* key, uint32_t* out, float* u, int n) {
  bool ok = true;
  uint32_t* d_ctr = UploadFloat(ctr, 4 * (size_t)n, &ok);
  uint32_t* d_key = UploadFloat(key, 2 * (size_t)n, &ok);
  uint32_t* d_out = UploadFloat((const uint32_t*)nullptr, 4 * (size_t)n, &ok);
  float* d_u = UploadFloat((const float*)nullptr, (size_t)n, &ok);
  if (ok) {
    PhiloxKernel<<<(n + 255) / 256, 256>>>(d_ctr, d_key, d_out, d_u, n);
    ok = cudaDeviceSynchronize() == cudaSuccess;
  }
  if (ok) ok = cudaMemcpy(out, d_out, 16 * (size_t)n, cudaMemcpyDeviceToHost) == cudaSuccess;
  if (ok) ok = cudaMemcpy(u, d_u, 4 * (size_t)n, cudaMemcpyDeviceToHost) == cudaSuccess;
  for (void* p : {(void*)d_ctr, (void*)d_key, (void*)d_out, (void*)d_u}) cudaFree(p);
  return ok;
}

int ParityDeviceCount() {
  int n = 0;
  return cudaGetDeviceCount(&n) == cudaSuccess ? n : 0;
}
