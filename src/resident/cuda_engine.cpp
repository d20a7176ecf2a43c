// CUDA engine: runs on the CUDA fitness backend's device and stream, over the clouds and fields
// uploaded there; the run's inputs, swarm state and results each in one allocation, and the
// whole run (inputs up, init, every generation, bests down) captured once as a CUDA graph and
// replayed while the run's shape and buffers stay the same.
#include <cuda_fp16.h>

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "fitness/cuda_backend.h"
#include "resident/engine_base.h"
#include "resident/engines.h"
#include "search_launch.h"

namespace evorec::resident {
namespace {
namespace cu = device::cuda;

/// Where each array of a run lives inside the in / work / out allocations.
struct Offsets {
  size_t cfg, coef, ref, lo, hi, per, rng, tmpl, in_bytes;
  size_t x, v, pb, tr, pf, fi, cri, tfp, tcrp, best, stag, running, pose, partial, counter,
      work_bytes;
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
    rng = in.Add(S * 3 * I);
    tmpl = in.Add(r.tmpl.size() * sizeof(evorec_job));
    in_bytes = in.total();
    Arena w;
    for (size_t* a : {&x, &v, &pb, &tr}) *a = w.Add(N * 6 * D);
    for (size_t* a : {&pf, &fi, &cri, &tfp, &tcrp}) *a = w.Add(N * D);
    for (size_t* a : {&best, &stag, &running}) *a = w.Add(S * I);
    pose = w.Add(N * 12 * sizeof(float));
    partial = w.Add(r.partial_floats() * sizeof(float));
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
  CudaEngine(const EngineOptions& options, fitness::CudaBackend& backend,
             std::unique_ptr<fitness::Backend> owned)
      : EngineBase(options, backend, std::move(owned)),
        cuda_(backend),
        ctx_(backend.context()),
        stream_(backend.stream()),
        wave_blocks_(ctx_.WaveBlocks(EVOREC_BLOCK)) {}
  ~CudaEngine() override { DropTextures(); }
  std::string name() const override { return "cuda"; }
  std::string device() const override { return ctx_.name(); }
  size_t DeviceBytes() const override {
    return cuda_.DeviceBytes() + in_.bytes() + work_.bytes() + out_.bytes() + tex_bytes_;
  }

 protected:
  void Execute(const HostRun& r, RawResult& out) override;

 private:
  struct Key {
    int swarms = -1, population = 0, generations = 0, chunks = 0, refs = 0;
    bool fused = false, scene = false;
    bool operator==(const Key& k) const {
      return swarms == k.swarms && population == k.population && generations == k.generations &&
             chunks == k.chunks && refs == k.refs && fused == k.fused && scene == k.scene;
    }
  };
  void DropTextures() {
    if (!textures_.empty()) cudaStreamSynchronize(stream_.get());
    textures_.clear();
    handles_.clear();
    tex_bytes_ = 0;
  }
  bool Textures(const HostRun& r, const float* buf);
  void Enqueue(const HostRun& r, const Offsets& o, const float* buf, bool fused, bool texture);

  fitness::CudaBackend& cuda_;
  cu::Context& ctx_;
  cu::Stream& stream_;
  int wave_blocks_ = 0;  // blocks of EVOREC_BLOCK threads the device holds at once
  cu::Buffer<char> in_, work_, out_;
  cu::Buffer<cudaTextureObject_t> tex_handles_;
  std::vector<cu::Texture3D> textures_;
  std::vector<cudaTextureObject_t> handles_;
  std::vector<int> tex_offsets_;  // the fields the textures were made of
  size_t tex_bytes_ = 0;
  cu::HostBuffer<char> pin_in_, pin_out_;
  cu::Graph graph_;
  Key key_;
};

/// One 3-D texture per reference field (made from the backend's device buffer, where fields the
/// device built exist only), float or half (options_.texture_half); true when new. A batch's
/// jobs over its other targets share the references' textures (HostRun::tmpl).
bool CudaEngine::Textures(const HostRun& r, const float* buf) {
  const std::vector<evorec_job> fields(r.tmpl.begin(), r.tmpl.begin() + r.references);
  std::vector<int> offsets;
  for (const evorec_job& job : fields) offsets.push_back(job.field_offset);
  if (!textures_.empty() && offsets == tex_offsets_) return false;
  DropTextures();
  tex_offsets_ = offsets;
  const bool half = options_.texture_half;
  std::vector<float> field;
  std::vector<__half> halves;
  for (const evorec_job& job : fields) {
    const size_t n = size_t(job.dims[0]) * job.dims[1] * job.dims[2];
    cu::Texture3D tex;
    const cudaChannelFormatDesc fmt =
        half ? cudaCreateChannelDescHalf() : cudaCreateChannelDesc<float>();
    if (!tex.TryAllocate(fmt, job.dims[0], job.dims[1], job.dims[2]))
      cu::FailAllocation(ctx_, n * (half ? 2 : 4), "a field texture",
                         "fewer references or a larger field voxel");
    if (half) {
      // d^2 / voxel^2 keeps the values near the surface (where the fitness lives) well above
      // half's subnormals; the far corners are capped below half's largest value.
      field.resize(n);
      stream_.CopyAsync(field.data(), buf + job.field_offset, n * sizeof(float),
                        cudaMemcpyDeviceToHost, "cudaMemcpyAsync (field for a half texture)");
      stream_.Synchronize("cudaMemcpyAsync (field for a half texture)");
      const float scale = job.inv_voxel * job.inv_voxel;
      halves.resize(n);
      for (size_t i = 0; i < n; ++i)
        halves[i] = __float2half_rn(std::min(field[i] * scale, 65000.0f));
      tex.Fill(halves.data(), sizeof(__half), cudaMemcpyHostToDevice, stream_);
      stream_.Synchronize("cudaMemcpy3DAsync (half texture)");  // halves is reused
    } else {
      tex.Fill(buf + job.field_offset, sizeof(float), cudaMemcpyDeviceToDevice, stream_);
    }
    handles_.push_back(tex.get());
    tex_bytes_ += tex.bytes();
    textures_.push_back(std::move(tex));
  }
  tex_handles_.Grow(ctx_, handles_.size(), "texture handles", "");
  stream_.CopyAsync(tex_handles_.get(), handles_.data(),
                    handles_.size() * sizeof(cudaTextureObject_t), cudaMemcpyHostToDevice,
                    "cudaMemcpyAsync (texture handles)");
  stream_.Synchronize("cudaMemcpyAsync (texture handles)");
  return true;
}

void CudaEngine::Execute(const HostRun& r, RawResult& out) {
  const Offsets o(r);
  bool moved = false;
  const float* buf = cuda_.SyncFields(r.scene, &moved).get();
  const std::string hint = "fewer swarms or particles, or a larger field voxel";
  moved = in_.Grow(ctx_, o.in_bytes, "the run's inputs", hint) || moved;
  moved = work_.Grow(ctx_, o.work_bytes, "the swarm state", hint) || moved;
  moved = out_.Grow(ctx_, o.out_bytes, "the results", hint) || moved;
  bool pm = false;
  char* h = pin_in_.Reserve(o.in_bytes, &pm);
  moved = moved || pm;
  pin_out_.Reserve(o.out_bytes, &pm);
  moved = moved || pm;
  if (moved) DropTextures();  // made from a buffer that moved
  // The scene objective samples the one target field through the buffer (its queries are a
  // model's few hundred points: one block per particle either way).
  const bool texture = options_.texture && !r.scene;
  if (texture && Textures(r, buf)) moved = true;
  std::memcpy(h + o.cfg, r.cfg.data(), r.cfg.size() * sizeof(int));
  std::memcpy(h + o.coef, r.coef.data(), r.coef.size() * sizeof(double));
  std::memcpy(h + o.ref, r.ref.data(), r.ref.size() * sizeof(int));
  std::memcpy(h + o.lo, r.lo.data(), r.lo.size() * sizeof(double));
  std::memcpy(h + o.hi, r.hi.data(), r.hi.size() * sizeof(double));
  std::memcpy(h + o.per, r.per.data(), r.per.size() * sizeof(int));
  std::memcpy(h + o.rng, r.rng.data(), r.rng.size() * sizeof(int));
  auto* tmpl = reinterpret_cast<evorec_job*>(h + o.tmpl);
  std::copy(r.tmpl.begin(), r.tmpl.end(), tmpl);
  for (size_t k = 0; texture && k < r.tmpl.size(); ++k) {
    tmpl[k].texture = static_cast<int>(k % size_t(r.references));
    tmpl[k].texture_scale = options_.texture_half ? tmpl[k].voxel * tmpl[k].voxel : 1.0f;
  }
  // auto, as measured on an H100 (tools/bench/NOTES-resident.md): texture lookups are fastest
  // split; the portable lookups fused while a generation fits two waves of blocks.
  const bool fused = options_.launch == EngineOptions::Launch::kFused ||
                     (options_.launch == EngineOptions::Launch::kAuto && !texture &&
                      r.blocks() <= 2 * size_t(wave_blocks_));
  const Key key{r.swarms, r.population, r.generations, r.chunks, static_cast<int>(r.tmpl.size()),
                fused,    r.scene};
  if (moved || !(key == key_)) {
    graph_.Reset();
    key_ = Key{};
  }
  if (options_.graph) {
    if (!graph_.ready()) {
      graph_.Capture(stream_, [&] { Enqueue(r, o, buf, fused, texture); });
      key_ = key;
    }
    graph_.Launch(stream_);
  } else {
    Enqueue(r, o, buf, fused, texture);
  }
  stream_.Synchronize("the device loop (cudaStreamSynchronize)");
  const char* ph = pin_out_.data();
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
    out.partial.resize(r.partial_floats());
    const size_t cand = r.cfg[2] == 2 ? o.tr : o.x;
    stream_.CopyAsync(out.cand.data(), work_.get() + cand, N * 6 * sizeof(double),
                      cudaMemcpyDeviceToHost, "cudaMemcpyAsync (population)");
    stream_.CopyAsync(out.partial.data(), work_.get() + o.partial,
                      r.partial_floats() * sizeof(float), cudaMemcpyDeviceToHost,
                      "cudaMemcpyAsync (population fitness)");
    stream_.Synchronize("cudaMemcpyAsync (population)");
  }
}

/// The whole run on the stream: inputs up, init, generations, results down.
void CudaEngine::Enqueue(const HostRun& r, const Offsets& o, const float* buf, bool fused,
                         bool texture) {
  char* in = in_.get();
  char* w = work_.get();
  char* ob = out_.get();
  auto at = [](char* base, size_t off, auto* type) {
    return reinterpret_cast<decltype(type)>(base + off);
  };
  EvorecSearchState st;
  st.cfg = at(in, o.cfg, st.cfg);
  st.coef = at(in, o.coef, st.coef);
  st.ref = at(in, o.ref, st.ref);
  st.lo = at(in, o.lo, st.lo);
  st.hi = at(in, o.hi, st.hi);
  st.per = at(in, o.per, st.per);
  st.rng = at(in, o.rng, st.rng);
  st.x = at(w, o.x, st.x);
  st.v = at(w, o.v, st.v);
  st.pb = at(w, o.pb, st.pb);
  st.tr = at(w, o.tr, st.tr);
  st.pf = at(w, o.pf, st.pf);
  st.fi = at(w, o.fi, st.fi);
  st.cri = at(w, o.cri, st.cri);
  st.tfp = at(w, o.tfp, st.tfp);
  st.tcrp = at(w, o.tcrp, st.tcrp);
  st.best = at(w, o.best, st.best);
  st.stag = at(w, o.stag, st.stag);
  st.running = at(w, o.running, st.running);
  st.pose = at(w, o.pose, st.pose);
  st.res_x = at(ob, o.res_x, st.res_x);
  st.res_f = at(ob, o.res_f, st.res_f);
  st.hist = at(ob, o.hist, st.hist);
  st.gens_run = at(ob, o.gens_run, st.gens_run);
  const auto* tmpl = reinterpret_cast<const evorec_job*>(in + o.tmpl);
  const unsigned long long* texs = texture ? tex_handles_.get() : nullptr;
  auto* partial = reinterpret_cast<float*>(w + o.partial);
  auto* counter = reinterpret_cast<int*>(w + o.counter);
  // Merged chunks per eval block: as measured on an H100 (tools/bench/NOTES-resident.md), with
  // textures 2 on a generation of one wave (the paper's), 8 on one of many waves (the large one);
  // by the shape of one search, since merging changes the rounding of the sums.
  const int merge = !texture                                ? 1
                    : options_.tex_merge > 0                ? options_.tex_merge
                    : r.search_blocks > 8 * size_t(wave_blocks_) ? 8
                                                            : 2;
  const int groups = (r.chunks + merge - 1) / merge;
  stream_.CopyAsync(in, pin_in_.data(), o.in_bytes, cudaMemcpyHostToDevice,
                    "cudaMemcpyAsync (inputs)");
  stream_.MemsetAsync(counter, 0, r.swarms * sizeof(int));
  stream_.CheckLaunch(EvorecSearchInit(st, static_cast<int>(r.particles()), stream_.get()),
                      "evorec_search_init");
  for (int g = 0; g <= r.generations; ++g) {
    if (fused) {
      stream_.CheckLaunch(EvorecSearchFused(g, buf, texs, tmpl, partial, counter, st,
                                            static_cast<int>(r.blocks()), stream_.get()),
                          "evorec_search_fused");
      continue;
    }
    stream_.CheckLaunch(EvorecSearchEval(buf, texs, tmpl, merge, st, partial,
                                         static_cast<int>(r.particles() * groups), stream_.get()),
                        "evorec_search_eval");
    stream_.CheckLaunch(EvorecSearchStep(g, tmpl, partial, st, r.swarms, stream_.get()),
                        "evorec_search_step");
  }
  stream_.CopyAsync(pin_out_.data(), ob, o.out_bytes, cudaMemcpyDeviceToHost,
                    "cudaMemcpyAsync (results)");
}

}  // namespace

std::unique_ptr<Engine> CreateCudaEngine(const EngineOptions& options, fitness::Backend& backend,
                                         std::unique_ptr<fitness::Backend> owned) {
  auto* cuda = dynamic_cast<fitness::CudaBackend*>(&backend);
  if (!cuda)
    Fail(ExitCode::kSoftware,
         "device loop: a CUDA engine needs a CUDA backend, got " + backend.name());
  return std::make_unique<CudaEngine>(options, *cuda, std::move(owned));
}

}  // namespace evorec::resident
