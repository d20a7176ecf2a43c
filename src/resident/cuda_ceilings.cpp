// The card's ceilings for evorec-bench, measured in the same run as the workloads: a large
// device-to-device copy (bytes read + written), trilinear gathers with 8 scattered loads from an
// L2-resident field, and the same lookups through a 3-D texture with hardware filtering.
#include <cuda_runtime.h>

#include <algorithm>
#include <cstring>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "resident/resident.h"
#include "field_texture.h"
#include "search_launch.h"

namespace evorec::resident {
namespace {

void Check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) {
    Fail(ExitCode::kSoftware, std::string("CUDA (ceilings): ") + what + " failed: " + cudaGetErrorName(e));
  }
}

/// Median milliseconds of `reps` timed calls of f (after one warm-up) with events on stream s.
template <typename F>
double MedianMs(cudaStream_t s, int reps, F f) {
  cudaEvent_t a, b;
  Check(cudaEventCreate(&a), "cudaEventCreate");
  Check(cudaEventCreate(&b), "cudaEventCreate");
  f();
  Check(cudaStreamSynchronize(s), "warm-up");
  std::vector<float> ms;
  for (int i = 0; i < reps; ++i) {
    Check(cudaEventRecord(a, s), "cudaEventRecord");
    f();
    Check(cudaEventRecord(b, s), "cudaEventRecord");
    Check(cudaEventSynchronize(b), "cudaEventSynchronize");
    float t = 0;
    Check(cudaEventElapsedTime(&t, a, b), "cudaEventElapsedTime");
    ms.push_back(t);
  }
  cudaEventDestroy(a);
  cudaEventDestroy(b);
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

Ceilings MeasureCudaCeilings(int device_index) {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess || device_index >= count) {
    cudaGetLastError();
    Fail(ExitCode::kUnavailable, "ceilings: no CUDA device " + std::to_string(device_index));
  }
  Check(cudaSetDevice(device_index), "cudaSetDevice");
  cudaStream_t s;
  Check(cudaStreamCreateWithFlags(&s, cudaStreamNonBlocking), "cudaStreamCreate");
  Ceilings c;
  // Copy: 1 GiB each way, far beyond L2.
  const size_t bytes = size_t(1) << 30;
  void *src = nullptr, *dst = nullptr;
  Check(cudaMalloc(&src, bytes), "cudaMalloc (copy source)");
  Check(cudaMalloc(&dst, bytes), "cudaMalloc (copy target)");
  Check(cudaMemset(src, 1, bytes), "cudaMemset");
  const double copy_ms = MedianMs(s, 10, [&] {
    Check(cudaMemcpyAsync(dst, src, bytes, cudaMemcpyDeviceToDevice, s), "cudaMemcpyAsync (D2D)");
  });
  c.copy_gbs = 2.0 * bytes / (copy_ms * 1e6);
  cudaFree(src);
  cudaFree(dst);
  // Gathers: a 128^3 float field (8 MiB, the default reference field), random positions.
  const int n = 128;
  std::vector<float> host(size_t(n) * n * n);
  for (size_t i = 0; i < host.size(); ++i) host[i] = float((i * 2654435761u) % 1000) * 1e-6f;
  float* field = nullptr;
  float* out = nullptr;
  const int threads = 1 << 20, per_thread = 64;
  Check(cudaMalloc(&field, host.size() * sizeof(float)), "cudaMalloc (field)");
  Check(cudaMalloc(&out, threads * sizeof(float)), "cudaMalloc (out)");
  Check(cudaMemcpy(field, host.data(), host.size() * sizeof(float), cudaMemcpyHostToDevice), "cudaMemcpy (field)");
  const double lookups = double(threads) * per_thread;
  for (int coherent : {0, 1}) {
    const double ms = MedianMs(s, 10, [&] {
      Check(EvorecGatherCeiling(field, n, n, n, per_thread, threads, coherent, out, s), "kernel GatherCeiling");
    });
    (coherent ? c.gather_coherent_glookups : c.gather_glookups) = lookups / (ms * 1e6);
  }
  // Texture: the same field as a cudaArray with linear filtering.
  cudaChannelFormatDesc fmt = cudaCreateChannelDesc<float>();
  cudaArray_t array = nullptr;
  Check(cudaMalloc3DArray(&array, &fmt, make_cudaExtent(n, n, n)), "cudaMalloc3DArray");
  cudaTextureObject_t tex = 0;
  Check(EvorecFillFieldTexture(array, host.data(), sizeof(float), n, n, n, cudaMemcpyHostToDevice, s, &tex),
        "field texture (cudaMemcpy3DAsync, cudaCreateTextureObject)");
  for (int coherent : {0, 1}) {
    const double ms = MedianMs(s, 10, [&] {
      Check(EvorecTextureCeiling(tex, n, n, n, per_thread, threads, coherent, out, s), "kernel TextureCeiling");
    });
    (coherent ? c.texture_coherent_glookups : c.texture_glookups) = lookups / (ms * 1e6);
  }
  cudaDestroyTextureObject(tex);
  cudaFreeArray(array);
  cudaFree(field);
  cudaFree(out);
  cudaStreamDestroy(s);
  std::ostringstream d;
  d << "copy 1 GiB D2D; gathers " << lookups / 1e6 << " M lookups at random points of a " << n << "^3 float field";
  c.detail = d.str();
  return c;
}

}  // namespace evorec::resident
