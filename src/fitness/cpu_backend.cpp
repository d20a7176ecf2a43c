// CPU backend. The exact path handles query points in groups of kLanes so the compiler keeps
// them in vector registers and streams the data cloud once per group (the kernels' tiling).
#include "fitness/backends.h"
#include "fitness/backend_base.h"
#include "fitness/cpu_field.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <thread>

#include "core/deadline.h"
#include "core/interrupt.h"

namespace evorec::fitness {
namespace {

constexpr int kLanes = 8;

// The brute-force inner loop, cloned for wider vector units and picked at run time, since the
// portable build targets baseline x86-64.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void NearestLanes(const float* d, int count, const float* qx, const float* qy, const float* qz, float* best) {
  float b[kLanes];
  for (int k = 0; k < kLanes; ++k) b[k] = best[k];
  for (int i = 0; i < count; ++i) {
    const float px = d[4 * i], py = d[4 * i + 1], pz = d[4 * i + 2];
    for (int k = 0; k < kLanes; ++k) {
      float dx = qx[k] - px, dy = qy[k] - py, dz = qz[k] - pz;
      float d2 = dx * dx + dy * dy + dz * dz;
      b[k] = d2 < b[k] ? d2 : b[k];
    }
  }
  for (int k = 0; k < kLanes; ++k) best[k] = b[k];
}

class CpuBackend final : public BackendBase {
 public:
  explicit CpuBackend(const BackendOptions& options) : BackendBase(options), simd_(options.simd) {
    threads_ = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  }
  BackendKind kind() const override { return BackendKind::kCpu; }
  std::string device() const override { return "C++ (" + std::to_string(threads_) + " threads)"; }
  size_t DeviceBytes() const override { return layout_.data().size() * sizeof(float); }

 protected:
  void Run(const std::vector<evorec_job>& jobs, const RunParams& p, std::vector<float>& fitness,
           std::vector<uint32_t>& inliers) override {
    std::atomic<size_t> next{0};
    auto work = [&]() {
      for (size_t j; (j = next.fetch_add(1)) < jobs.size();) {
        // SIGINT/SIGTERM: a huge batch takes seconds, so stop within one pose, not one batch;
        // the caller sees the flag and discards this generation.
        // The run's time budget likewise: the poses evaluated so far give the best so far.
        if (Interrupted() || RunDeadlinePassed()) {
          fitness[j] = std::numeric_limits<float>::infinity();
          inliers[j] = 0;
          continue;
        }
        uint32_t in = 0;
        fitness[j] = One(jobs[j], p, in);
        inliers[j] = in;
      }
    };
    int n = static_cast<int>(std::min<size_t>(threads_, jobs.size()));
    std::vector<std::thread> pool;
    for (int t = 1; t < n; ++t) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
  }

 private:
  float One(const evorec_job& job, const RunParams& p, uint32_t& inliers) const {
    const float* buf = layout_.data().data();
    double simd_sum = 0;
    uint32_t simd_count = 0;
    if (simd_ && p.field &&
        FieldJobAvx2(buf, job, p.tau2, p.visibility ? p.viewpoint : nullptr, &simd_sum, &simd_count, &inliers))
      return simd_count > 0 ? static_cast<float>(simd_sum / simd_count) : p.empty_value;
    float m[12];
    std::copy(job.r, job.r + 9, m);
    std::copy(job.t, job.t + 3, m + 9);
    double sum = 0;
    uint32_t count = 0, in = 0;
    auto accumulate = [&](float d2) {
      sum += evorec_rho(d2, p.tau2);
      ++count;
      in += d2 <= p.tau2;
    };
    for (int base = 0; base < job.query_count; base += kLanes) {
      float qx[kLanes], qy[kLanes], qz[kLanes], best[kLanes];
      bool valid[kLanes];
      for (int k = 0; k < kLanes; ++k) {
        int i = base + k;
        valid[k] = i < job.query_count;
        qx[k] = qy[k] = qz[k] = 0;
        best[k] = EVOREC_FAR;
        if (!valid[k]) continue;
        const float* q = buf + 4 * (static_cast<size_t>(job.query_offset) + i);
        evorec_transform(m, q[0], q[1], q[2], &qx[k], &qy[k], &qz[k]);
        if (p.visibility) {
          const float* n = buf + 4 * (static_cast<size_t>(job.normal_offset) + i);
          float nx, ny, nz;
          evorec_rotate(m, n[0], n[1], n[2], &nx, &ny, &nz);
          valid[k] = evorec_visible(nx, ny, nz, qx[k], qy[k], qz[k], p.viewpoint[0], p.viewpoint[1],
                                    p.viewpoint[2]);
        }
      }
      if (p.field) {
        const float* field = buf + job.field_offset;
        for (int k = 0; k < kLanes; ++k) {
          if (valid[k]) {
            best[k] = evorec_field_sample(field, job.dims[0], job.dims[1], job.dims[2], job.origin[0],
                                          job.origin[1], job.origin[2], job.voxel, job.inv_voxel, qx[k],
                                          qy[k], qz[k]);
          }
        }
      } else {
        NearestLanes(buf + 4 * static_cast<size_t>(job.data_offset), job.data_count, qx, qy, qz, best);
      }
      for (int k = 0; k < kLanes; ++k) {
        if (valid[k]) accumulate(best[k]);
      }
    }
    inliers = in;
    return count > 0 ? static_cast<float>(sum / count) : p.empty_value;
  }

  int threads_;
  bool simd_;
};

}  // namespace

std::unique_ptr<Backend> CreateCpuBackend(const BackendOptions& options) {
  return std::make_unique<CpuBackend>(options);
}

}  // namespace evorec::fitness
