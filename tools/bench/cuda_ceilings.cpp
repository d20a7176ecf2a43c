// The card's ceilings for evorec-bench, measured in the same run as the workloads: a large
// device-to-device copy (bytes read + written), trilinear gathers with 8 scattered loads from an
// L2-resident field, and the same lookups through a 3-D texture with hardware filtering.
#include <algorithm>
#include <sstream>
#include <vector>

#include "ceilings.h"
#include "ceilings_kernels.h"
#include "core/error.h"
#include "device/cuda.h"

namespace evorec::bench {
namespace {
namespace cu = device::cuda;

/// Median milliseconds of `reps` timed calls of f (after one warm-up) with events on stream s.
template <typename F>
double MedianMs(cu::Stream& s, int reps, F f) {
  cudaEvent_t a, b;
  cu::Check(cudaEventCreate(&a), "cudaEventCreate");
  cu::Check(cudaEventCreate(&b), "cudaEventCreate");
  f();
  s.Synchronize("warm-up");
  std::vector<float> ms;
  for (int i = 0; i < reps; ++i) {
    cu::Check(cudaEventRecord(a, s.get()), "cudaEventRecord");
    f();
    cu::Check(cudaEventRecord(b, s.get()), "cudaEventRecord");
    cu::Check(cudaEventSynchronize(b), "cudaEventSynchronize");
    float t = 0;
    cu::Check(cudaEventElapsedTime(&t, a, b), "cudaEventElapsedTime");
    ms.push_back(t);
  }
  cu::Check(cudaEventDestroy(a), "cudaEventDestroy");
  cu::Check(cudaEventDestroy(b), "cudaEventDestroy");
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

Ceilings MeasureCudaCeilings(int device_index) {
  if (device_index < 0 || device_index >= cu::CountOrFail("ceilings"))
    Fail(ExitCode::kUnavailable, "ceilings: no CUDA device " + std::to_string(device_index));
  cu::Context ctx(device_index);
  cu::Stream s(ctx);
  Ceilings c;
  {  // Copy: 1 GiB each way, far beyond L2.
    const size_t bytes = size_t(1) << 30;
    cu::Buffer<char> src, dst;
    src.Allocate(ctx, bytes, "the copy source", "");
    dst.Allocate(ctx, bytes, "the copy target", "");
    cu::Check(cudaMemset(src.get(), 1, bytes), "cudaMemset");
    const double copy_ms = MedianMs(s, 10, [&] {
      s.CopyAsync(dst.get(), src.get(), bytes, cudaMemcpyDeviceToDevice, "cudaMemcpyAsync (D2D)");
    });
    c.copy_gbs = 2.0 * bytes / (copy_ms * 1e6);
  }
  // Gathers: a 128^3 float field (8 MiB, the default reference field), random positions.
  const int n = 128;
  std::vector<float> host(size_t(n) * n * n);
  for (size_t i = 0; i < host.size(); ++i) host[i] = float((i * 2654435761u) % 1000) * 1e-6f;
  const int threads = 1 << 20, per_thread = 64;
  cu::Buffer<float> field, out;
  field.Allocate(ctx, host.size(), "the field", "");
  out.Allocate(ctx, threads, "the sums", "");
  s.CopyAsync(field.get(), host.data(), host.size() * sizeof(float), cudaMemcpyHostToDevice,
              "cudaMemcpyAsync (field)");
  const double lookups = double(threads) * per_thread;
  for (int coherent : {0, 1}) {
    const double ms = MedianMs(s, 10, [&] {
      s.CheckLaunch(EvorecGatherCeiling(field.get(), n, n, n, per_thread, threads, coherent,
                                        out.get(), s.get()),
                    "GatherCeiling");
    });
    (coherent ? c.gather_coherent_glookups : c.gather_glookups) = lookups / (ms * 1e6);
  }
  // Texture: the same field as a cudaArray with linear filtering.
  cu::Texture3D tex;
  if (!tex.TryAllocate(cudaCreateChannelDesc<float>(), n, n, n))
    cu::FailAllocation(ctx, host.size() * sizeof(float), "the texture", "");
  tex.Fill(host.data(), sizeof(float), cudaMemcpyHostToDevice, s);
  for (int coherent : {0, 1}) {
    const double ms = MedianMs(s, 10, [&] {
      s.CheckLaunch(EvorecTextureCeiling(tex.get(), n, n, n, per_thread, threads, coherent,
                                         out.get(), s.get()),
                    "TextureCeiling");
    });
    (coherent ? c.texture_coherent_glookups : c.texture_glookups) = lookups / (ms * 1e6);
  }
  std::ostringstream d;
  d << "copy 1 GiB D2D; gathers " << lookups / 1e6 << " M lookups at random points of a " << n
    << "^3 float field";
  c.detail = d.str();
  return c;
}

}  // namespace evorec::bench
