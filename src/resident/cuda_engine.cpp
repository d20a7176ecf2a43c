// CUDA engine: clouds and fields in one device buffer, the run's inputs, swarm state and results
// each in one allocation, and the whole run (inputs up, init, every generation, bests down)
// captured once as a CUDA graph and replayed while the run's shape and buffers stay the same.
#include <cuda_fp16.h>
#include <cuda_runtime.h>

#include <algorithm>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "resident/engine_base.h"
#include "resident/engines.h"
#include "field_texture.h"
#include "search_launch.h"

namespace evorec::resident {
namespace {

void Check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) {
    Fail(ExitCode::kSoftware, std::string("CUDA (device loop): ") + what + " failed: " + cudaGetErrorName(e) +
                                  " (" + cudaGetErrorString(e) + ")");
  }
}

/// Device memory that grows on demand; Grow returns true when the pointer changed.
class DeviceMem {
 public:
  ~DeviceMem() {
    if (ptr_) cudaFree(ptr_);
  }
  bool Grow(size_t bytes, const char* what) {
    if (bytes <= bytes_ && ptr_) return false;
    if (ptr_) cudaFree(ptr_);
    ptr_ = nullptr;
    bytes_ = 0;
    cudaError_t e = cudaMalloc(&ptr_, std::max<size_t>(bytes, 256));
    if (e == cudaErrorMemoryAllocation) {
      cudaGetLastError();
      std::ostringstream m;
      m << "CUDA (device loop): cannot allocate " << bytes << " bytes for the " << what
        << "; hint: fewer swarms or particles, or a larger field voxel";
      Fail(ExitCode::kTempFail, m.str());
    }
    Check(e, "cudaMalloc");
    bytes_ = bytes;
    return true;
  }
  char* get() const { return static_cast<char*>(ptr_); }
  size_t bytes() const { return bytes_; }

 private:
  void* ptr_ = nullptr;
  size_t bytes_ = 0;
};

/// Pinned host memory that grows on demand; Grow returns true when the pointer changed.
class PinnedMem {
 public:
  ~PinnedMem() {
    if (ptr_) cudaFreeHost(ptr_);
  }
  bool Grow(size_t bytes) {
    if (bytes <= bytes_ && ptr_) return false;
    if (ptr_) cudaFreeHost(ptr_);
    ptr_ = nullptr;
    Check(cudaMallocHost(&ptr_, std::max<size_t>(bytes, 256)), "cudaMallocHost");
    bytes_ = bytes;
    return true;
  }
  char* get() const { return static_cast<char*>(ptr_); }

 private:
  void* ptr_ = nullptr;
  size_t bytes_ = 0;
};

/// Where each array of a run lives inside the in / work / out allocations.
struct Offsets {
  size_t cfg, coef, ref, lo, hi, per, tmpl, in_bytes;
  size_t x, v, pb, tr, pf, fi, cri, tfp, tcrp, best, stag, running, pose, partial, counter, work_bytes;
  size_t res_x, res_f, hist, gens_run, out_bytes;
  explicit Offsets(const HostRun& r) {
    const size_t S = r.swarms, N = r.particles(), D = sizeof(double), I = sizeof(int);
    Arena in;
    cfg = in.Add(r.cfg.size() * I);
    coef = in.Add(r.coef.size() * D);
    ref = in.Add(S * I);
    lo = in.Add(S * 6 * D);
    hi = in.Add(S * 6 * D);
    per = in.Add(S * 6 * I);
    tmpl = in.Add(r.tmpl.size() * sizeof(evorec_job));
    in_bytes = in.total();
    Arena w;
    x = w.Add(N * 6 * D);
    v = w.Add(N * 6 * D);
    pb = w.Add(N * 6 * D);
    tr = w.Add(N * 6 * D);
    pf = w.Add(N * D);
    fi = w.Add(N * D);
    cri = w.Add(N * D);
    tfp = w.Add(N * D);
    tcrp = w.Add(N * D);
    best = w.Add(S * I);
    stag = w.Add(S * I);
    running = w.Add(S * I);
    pose = w.Add(N * 12 * sizeof(float));
    partial = w.Add(r.blocks() * sizeof(float));
    counter = w.Add(S * I);
    work_bytes = w.total();
    Arena o;
    res_x = o.Add(S * 6 * D);
    res_f = o.Add(S * D);
    hist = o.Add(S * (r.generations + 1) * D);
    gens_run = o.Add(S * I);
    out_bytes = o.total();
  }
};

class CudaEngine final : public EngineBase {
 public:
  CudaEngine(const EngineOptions& options) : EngineBase(options), device_(options.device_index) {
    Check(cudaSetDevice(device_), "cudaSetDevice");
    cudaDeviceProp prop{};
    Check(cudaGetDeviceProperties(&prop, device_), "cudaGetDeviceProperties");
    name_ = prop.name;
    wave_blocks_ = prop.multiProcessorCount * (prop.maxThreadsPerMultiProcessor / EVOREC_BLOCK);
    Check(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking), "cudaStreamCreateWithFlags");
  }
  ~CudaEngine() override {
    DropGraph();
    DropTextures();
    if (stream_) cudaStreamDestroy(stream_);
  }
  std::string name() const override { return "cuda"; }
  std::string device() const override { return name_; }
  size_t DeviceBytes() const override {
    return static_.bytes() + in_.bytes() + work_.bytes() + out_.bytes() + tex_bytes_;
  }

 protected:
  void Execute(const HostRun& r, RawResult& out) override {
    Check(cudaSetDevice(device_), "cudaSetDevice");
    const Offsets o(r);
    bool moved = UploadStatic();
    moved = in_.Grow(o.in_bytes, "run inputs") || moved;
    moved = work_.Grow(o.work_bytes, "swarm state") || moved;
    moved = out_.Grow(o.out_bytes, "results") || moved;
    moved = pin_in_.Grow(o.in_bytes) || moved;
    moved = pin_out_.Grow(o.out_bytes) || moved;
    char* h = pin_in_.get();
    std::memcpy(h + o.cfg, r.cfg.data(), r.cfg.size() * sizeof(int));
    std::memcpy(h + o.coef, r.coef.data(), r.coef.size() * sizeof(double));
    std::memcpy(h + o.ref, r.ref.data(), r.ref.size() * sizeof(int));
    std::memcpy(h + o.lo, r.lo.data(), r.lo.size() * sizeof(double));
    std::memcpy(h + o.hi, r.hi.data(), r.hi.size() * sizeof(double));
    std::memcpy(h + o.per, r.per.data(), r.per.size() * sizeof(int));
    std::memcpy(h + o.tmpl, r.tmpl.data(), r.tmpl.size() * sizeof(evorec_job));
    if (options_.texture && Textures(r)) moved = true;
    // auto, as measured on an H100 (tools/bench/NOTES-resident.md): texture lookups are fastest
    // split; the portable lookups fused while a generation fits two waves of blocks.
    const bool fused = options_.launch == EngineOptions::Launch::kFused ||
                       (options_.launch == EngineOptions::Launch::kAuto && !options_.texture &&
                        r.blocks() <= 2 * size_t(wave_blocks_));
    const Key key{r.swarms, r.population, r.generations, r.chunks, static_cast<int>(r.tmpl.size()), fused};
    if (moved || !(key == key_)) DropGraph();
    if (options_.graph) {
      if (!exec_) {
        cudaGraph_t graph = nullptr;
        Check(cudaStreamBeginCapture(stream_, cudaStreamCaptureModeThreadLocal), "cudaStreamBeginCapture");
        try {
          Enqueue(r, o, fused);
        } catch (...) {
          cudaStreamEndCapture(stream_, &graph);
          if (graph) cudaGraphDestroy(graph);
          throw;
        }
        Check(cudaStreamEndCapture(stream_, &graph), "cudaStreamEndCapture");
        cudaError_t e = cudaGraphInstantiate(&exec_, graph, 0);
        cudaGraphDestroy(graph);
        Check(e, "cudaGraphInstantiate");
        key_ = key;
      }
      Check(cudaGraphLaunch(exec_, stream_), "cudaGraphLaunch");
    } else {
      Enqueue(r, o, fused);
    }
    Check(cudaStreamSynchronize(stream_), "the device loop (cudaStreamSynchronize)");
    const char* ph = pin_out_.get();
    const size_t S = r.swarms;
    auto doubles = [&](size_t off, size_t n) {
      const double* p = reinterpret_cast<const double*>(ph + off);
      return std::vector<double>(p, p + n);
    };
    out.res_x = doubles(o.res_x, S * 6);
    out.res_f = doubles(o.res_f, S);
    out.hist = doubles(o.hist, S * (r.generations + 1));
    const int* gr = reinterpret_cast<const int*>(ph + o.gens_run);
    out.gens_run.assign(gr, gr + S);
    if (r.keep_population) {
      const size_t N = r.particles();
      out.cand.resize(N * 6);
      out.partial.resize(r.blocks());
      const size_t cand = r.cfg[2] == 2 ? o.tr : o.x;
      Check(cudaMemcpy(out.cand.data(), work_.get() + cand, N * 6 * sizeof(double), cudaMemcpyDeviceToHost),
            "cudaMemcpy (population)");
      Check(cudaMemcpy(out.partial.data(), work_.get() + o.partial, r.blocks() * sizeof(float),
                       cudaMemcpyDeviceToHost),
            "cudaMemcpy (population fitness)");
    }
  }

 private:
  struct Key {
    int swarms = -1, population = 0, generations = 0, chunks = 0, refs = 0;
    bool fused = false;
    bool operator==(const Key& k) const {
      return swarms == k.swarms && population == k.population && generations == k.generations &&
             chunks == k.chunks && refs == k.refs && fused == k.fused;
    }
  };

  void DropTextures() {
    for (cudaTextureObject_t t : texs_) cudaDestroyTextureObject(t);
    for (cudaArray_t a : arrays_) cudaFreeArray(a);
    texs_.clear();
    arrays_.clear();
    tex_bytes_ = 0;
  }

  /// One 3-D texture per reference field (fields never change once built), float or half
  /// (options_.texture_half); true when new.
  bool Textures(const HostRun& r) {
    if (texs_.size() == r.tmpl.size()) return false;
    DropTextures();
    const std::vector<float>& data = layout_.data();
    const bool half = options_.texture_half;
    const size_t texel = half ? sizeof(__half) : sizeof(float);
    std::vector<__half> halves;
    for (const evorec_job& job : r.tmpl) {
      const cudaExtent ext = make_cudaExtent(job.dims[0], job.dims[1], job.dims[2]);
      const size_t n = size_t(job.dims[0]) * job.dims[1] * job.dims[2];
      cudaChannelFormatDesc fmt = half ? cudaCreateChannelDescHalf() : cudaCreateChannelDesc<float>();
      cudaArray_t array = nullptr;
      Check(cudaMalloc3DArray(&array, &fmt, ext), "cudaMalloc3DArray (field texture)");
      arrays_.push_back(array);
      const float* field = data.data() + job.field_offset;
      void* src = const_cast<float*>(field);
      if (half) {
        // d^2 / voxel^2 keeps the values near the surface (where the fitness lives) well above
        // half's subnormals; the far corners are capped below half's largest value.
        const float scale = job.inv_voxel * job.inv_voxel;
        halves.resize(n);
        for (size_t i = 0; i < n; ++i) halves[i] = __float2half_rn(std::min(field[i] * scale, 65000.0f));
        src = halves.data();
      }
      cudaTextureObject_t tex = 0;
      Check(EvorecFillFieldTexture(array, src, texel, job.dims[0], job.dims[1], job.dims[2], cudaMemcpyHostToDevice,
                                   stream_, &tex),
            "field texture (cudaMemcpy3DAsync, cudaCreateTextureObject)");
      texs_.push_back(tex);
      tex_bytes_ += n * texel;
    }
    tex_handles_.Grow(texs_.size() * sizeof(cudaTextureObject_t), "texture handles");
    Check(cudaMemcpy(tex_handles_.get(), texs_.data(), texs_.size() * sizeof(cudaTextureObject_t),
                     cudaMemcpyHostToDevice),
          "cudaMemcpy (texture handles)");
    return true;
  }

  void DropGraph() {
    if (exec_) cudaGraphExecDestroy(exec_);
    exec_ = nullptr;
    key_ = Key{};
  }

  /// Copies the packed clouds and fields that changed; true when the buffer moved.
  bool UploadStatic() {
    const std::vector<float>& data = layout_.data();
    size_t from = layout_.dirty_from();
    // Headroom of half the data, so a new target per run (appended to the layout) stays in place:
    // a move re-uploads everything and re-captures the graph (~9 ms a recognition on an H100).
    const size_t need = data.size() * sizeof(float);
    const bool moved = need > static_.bytes() && static_.Grow(need + need / 2, "clouds and fields");
    if (moved) from = 0;
    if (from < data.size()) {
      Check(cudaMemcpy(static_.get() + from * sizeof(float), data.data() + from, (data.size() - from) * sizeof(float),
                       cudaMemcpyHostToDevice),
            "cudaMemcpy (clouds and fields)");
    }
    layout_.MarkUploaded();
    return moved;
  }

  /// The whole run on stream_: inputs up, init, generations, results down.
  void Enqueue(const HostRun& r, const Offsets& o, bool fused) {
    char* in = in_.get();
    char* w = work_.get();
    char* ob = out_.get();
    EvorecSearchState st;
    st.cfg = reinterpret_cast<int*>(in + o.cfg);
    st.coef = reinterpret_cast<double*>(in + o.coef);
    st.ref = reinterpret_cast<int*>(in + o.ref);
    st.lo = reinterpret_cast<double*>(in + o.lo);
    st.hi = reinterpret_cast<double*>(in + o.hi);
    st.per = reinterpret_cast<int*>(in + o.per);
    st.x = reinterpret_cast<double*>(w + o.x);
    st.v = reinterpret_cast<double*>(w + o.v);
    st.pb = reinterpret_cast<double*>(w + o.pb);
    st.tr = reinterpret_cast<double*>(w + o.tr);
    st.pf = reinterpret_cast<double*>(w + o.pf);
    st.fi = reinterpret_cast<double*>(w + o.fi);
    st.cri = reinterpret_cast<double*>(w + o.cri);
    st.tfp = reinterpret_cast<double*>(w + o.tfp);
    st.tcrp = reinterpret_cast<double*>(w + o.tcrp);
    st.best = reinterpret_cast<int*>(w + o.best);
    st.stag = reinterpret_cast<int*>(w + o.stag);
    st.running = reinterpret_cast<int*>(w + o.running);
    st.pose = reinterpret_cast<float*>(w + o.pose);
    st.res_x = reinterpret_cast<double*>(ob + o.res_x);
    st.res_f = reinterpret_cast<double*>(ob + o.res_f);
    st.hist = reinterpret_cast<double*>(ob + o.hist);
    st.gens_run = reinterpret_cast<int*>(ob + o.gens_run);
    const auto* tmpl = reinterpret_cast<const evorec_job*>(in + o.tmpl);
    const auto* buf = reinterpret_cast<const float*>(static_.get());
    auto* partial = reinterpret_cast<float*>(w + o.partial);
    auto* counter = reinterpret_cast<int*>(w + o.counter);
    const int blocks = static_cast<int>(r.blocks());
    Check(cudaMemcpyAsync(in, pin_in_.get(), o.in_bytes, cudaMemcpyHostToDevice, stream_), "cudaMemcpyAsync (inputs)");
    Check(cudaMemsetAsync(counter, 0, r.swarms * sizeof(int), stream_), "cudaMemsetAsync");
    Check(EvorecSearchInit(st, static_cast<int>(r.particles()), stream_), "kernel evorec_search_init");
    for (int g = 0; g <= r.generations; ++g) {
      const auto* texs = reinterpret_cast<const unsigned long long*>(tex_handles_.get());
      if (fused && options_.texture) {
        Check(EvorecSearchFusedTex(g, buf, tmpl, texs, options_.texture_half, partial, counter, st, blocks, stream_),
              "kernel evorec_search_fused_tex");
      } else if (fused) {
        Check(EvorecSearchFused(g, buf, tmpl, partial, counter, st, blocks, stream_), "kernel evorec_search_fused");
      } else {
        if (options_.texture) {
          // Merged chunks: as measured on an H100 (tools/bench/NOTES-resident.md), 2 on a
          // generation of one wave (the paper's), 8 on one of many waves (the large workload).
          const int merge = options_.tex_merge > 0 ? options_.tex_merge
                            : r.blocks() > 8 * size_t(wave_blocks_) ? 8 : 2;
          const int groups = (r.chunks + merge - 1) / merge;
          Check(EvorecSearchEvalTex(buf, tmpl, texs, options_.texture_half, merge, st, partial,
                                    static_cast<int>(r.particles() * groups), stream_),
                "kernel evorec_search_eval_tex");
        } else {
          Check(EvorecSearchEval(buf, tmpl, st, partial, blocks, stream_), "kernel evorec_search_eval");
        }
        Check(EvorecSearchStep(g, tmpl, partial, st, r.swarms, stream_), "kernel evorec_search_step");
      }
    }
    Check(cudaMemcpyAsync(pin_out_.get(), ob, o.out_bytes, cudaMemcpyDeviceToHost, stream_),
          "cudaMemcpyAsync (results)");
  }

  int device_;
  std::string name_;
  int wave_blocks_ = 0;  // blocks of EVOREC_BLOCK threads the device holds at once
  cudaStream_t stream_ = nullptr;
  DeviceMem static_, in_, work_, out_, tex_handles_;
  std::vector<cudaArray_t> arrays_;
  std::vector<cudaTextureObject_t> texs_;
  size_t tex_bytes_ = 0;
  PinnedMem pin_in_, pin_out_;
  cudaGraphExec_t exec_ = nullptr;
  Key key_;
};

}  // namespace

std::unique_ptr<Engine> CreateCudaEngine(const EngineOptions& options) {
  std::string why;
  if (!CudaAvailable(&why)) Fail(ExitCode::kUnavailable, "device loop: CUDA unavailable: " + why);
  int count = 0;
  cudaGetDeviceCount(&count);
  if (options.device_index < 0 || options.device_index >= count) {
    Fail(ExitCode::kUnavailable, "device loop: CUDA device " + std::to_string(options.device_index) +
                                     " asked for, " + std::to_string(count) + " found");
  }
  return std::make_unique<CudaEngine>(options);
}

bool CudaAvailable(std::string* why) {
  int count = 0;
  cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0) {
    if (why) *why = e != cudaSuccess ? std::string("cudaGetDeviceCount: ") + cudaGetErrorString(e) : "no CUDA device";
    cudaGetLastError();
    return false;
  }
  return true;
}

}  // namespace evorec::resident
