// OpenCL engine: runs on the OpenCL fitness backend's context and queue, over the clouds and
// fields uploaded there; compiles kernels_cl/search.cl (embedded) with the fitness math and
// optim_math.h at start, in double when the device has cl_khr_fp64 (else float), and enqueues a
// whole run back to back on the in-order queue: no host read until the final results.
#include <algorithm>

#include "core/error.h"
#include "fitness/opencl_backend.h"
#include "resident/engine_base.h"
#include "resident/engines.h"
#include "search_source.h"

namespace evorec::resident {
namespace {
namespace cl = device::cl;

using Bytes = cl::Buffer<unsigned char>;  // evorec_real arrays: double or float by device

class OpenClEngine final : public EngineBase {
 public:
  OpenClEngine(const EngineOptions& options, fitness::OpenClBackend& backend,
               std::unique_ptr<fitness::Backend> owned)
      : EngineBase(options, backend, std::move(owned)),
        cl_(backend),
        ctx_(backend.context()),
        q_(backend.queue()) {
    real_ = ctx_.fp64() ? sizeof(double) : sizeof(float);
    rows_ = options.rows == EngineOptions::Rows::kOn ||
            (options.rows == EngineOptions::Rows::kAuto && ctx_.cpu());
    const std::string prelude = std::string("#pragma OPENCL FP_CONTRACT OFF\n") +
                                (ctx_.fp64() ? "#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n"
                                             : "#define EVOREC_REAL_FLOAT 1\n");
    program_ = std::make_unique<cl::Program>(
        ctx_, std::vector<const char*>{prelude.c_str(), kSearchSource}, "-cl-std=CL1.2",
        "kernels_cl/search.cl");
    init_ = std::make_unique<cl::Kernel>(*program_, "evorec_search_init");
    eval_ = std::make_unique<cl::Kernel>(*program_,
                                         rows_ ? "evorec_search_eval_rows" : "evorec_search_eval");
    step_ = std::make_unique<cl::Kernel>(*program_, "evorec_search_step");
    fused_ = std::make_unique<cl::Kernel>(*program_, "evorec_search_fused");
  }
  std::string name() const override { return "opencl"; }
  std::string device() const override {
    return ctx_.name() + (ctx_.fp64() ? " (double state" : " (float state") +
           (rows_ ? ", per-particle eval)" : ")");
  }
  size_t DeviceBytes() const override {
    size_t n = cl_.DeviceBytes();
    for (const cl::Buffer<int>* b : Ints()) n += b->bytes();
    for (const Bytes* b : Reals()) n += b->bytes();
    return n + tmpl_.bytes() + pose_.bytes() + partial_.bytes();
  }

 protected:
  void Execute(const HostRun& r, RawResult& out) override;

 private:
  std::vector<const cl::Buffer<int>*> Ints() const {
    return {&cfg_, &ref_, &per_, &rng_, &best_, &stag_, &running_, &gens_run_, &counter_};
  }
  std::vector<const Bytes*> Reals() const {
    return {&coef_, &lo_,  &hi_,  &x_,    &v_,     &pb_,    &tr_,  &pf_,
            &fi_,   &cri_, &tfp_, &tcrp_, &res_x_, &res_f_, &hist_};
  }
  void Allocate(const HostRun& r);
  void WriteReal(Bytes& b, const std::vector<double>& v) {
    if (ctx_.fp64()) {
      q_.Write(b.get(), 0, v.size() * sizeof(double), v.data());
    } else {
      const std::vector<float> f(v.begin(), v.end());
      q_.Write(b.get(), 0, f.size() * sizeof(float), f.data());
    }
  }
  std::vector<double> ReadReal(const Bytes& b, size_t n) {
    if (ctx_.fp64()) {
      std::vector<double> v(n);
      q_.Read(b.get(), 0, n * sizeof(double), v.data());
      return v;
    }
    std::vector<float> f(n);
    q_.Read(b.get(), 0, n * sizeof(float), f.data());
    return std::vector<double>(f.begin(), f.end());
  }
  /// The EVOREC_STATE_PARAMS arguments from index `first`.
  void SetState(cl::Kernel& k, int first) {
    k.Args(first, cfg_.get(), coef_.get(), ref_.get(), lo_.get(), hi_.get(), per_.get(), rng_.get(),
           x_.get(), v_.get(), pb_.get(), tr_.get(), pf_.get(), fi_.get(), cri_.get(), tfp_.get(),
           tcrp_.get(), best_.get(), stag_.get(), running_.get(), res_x_.get(), res_f_.get(),
           hist_.get(), gens_run_.get(), pose_.get());
  }

  fitness::OpenClBackend& cl_;
  cl::Context& ctx_;
  cl::Queue& q_;
  size_t real_ = sizeof(double);
  bool rows_ = false;  // evorec_search_eval_rows instead of block evaluation
  std::unique_ptr<cl::Program> program_;
  std::unique_ptr<cl::Kernel> init_, eval_, step_, fused_;
  cl::Buffer<int> cfg_, ref_, per_, rng_, best_, stag_, running_, gens_run_, counter_;
  Bytes coef_, lo_, hi_, x_, v_, pb_, tr_, pf_, fi_, cri_, tfp_, tcrp_, res_x_, res_f_, hist_;
  cl::Buffer<evorec_job> tmpl_;
  cl::Buffer<float> pose_, partial_;
};

void OpenClEngine::Allocate(const HostRun& r) {
  const size_t S = r.swarms, N = r.particles(), G1 = r.generations + 1;
  const std::string hint = "fewer swarms or particles, or a larger field voxel";
  auto ints = [&](cl::Buffer<int>& b, size_t n, const char* what) { b.Grow(ctx_, n, what, hint); };
  auto reals = [&](Bytes& b, size_t n, const char* what) { b.Grow(ctx_, n * real_, what, hint); };
  ints(cfg_, r.cfg.size(), "the run's configuration");
  reals(coef_, r.coef.size(), "the run's coefficients");
  ints(ref_, S, "the swarms' references");
  reals(lo_, S * 6, "the boxes");
  reals(hi_, S * 6, "the boxes");
  ints(per_, S * 6, "the boxes");
  ints(rng_, S * 3, "the swarms' random streams");
  tmpl_.Grow(ctx_, r.tmpl.size(), "the job templates", hint);
  for (Bytes* b : {&x_, &v_, &pb_, &tr_}) reals(*b, N * 6, "the swarm state");
  for (Bytes* b : {&pf_, &fi_, &cri_, &tfp_, &tcrp_}) reals(*b, N, "the swarm state");
  for (cl::Buffer<int>* b : {&best_, &stag_, &running_, &gens_run_, &counter_})
    ints(*b, S, "the swarm state");
  reals(res_x_, S * 6, "the results");
  reals(res_f_, S, "the results");
  reals(hist_, S * G1, "the results");
  pose_.Grow(ctx_, N * 12, "the poses", hint);
  partial_.Grow(ctx_, r.partial_floats(), "the partial sums", hint);
}

void OpenClEngine::Execute(const HostRun& r, RawResult& out) {
  const size_t S = r.swarms, N = r.particles(), G1 = r.generations + 1;
  const cl::Buffer<float>& buf = cl_.SyncFields(r.scene);
  Allocate(r);
  cfg_.Write(q_, r.cfg.data(), r.cfg.size());
  WriteReal(coef_, r.coef);
  ref_.Write(q_, r.ref.data(), S);
  WriteReal(lo_, r.lo);
  WriteReal(hi_, r.hi);
  per_.Write(q_, r.per.data(), S * 6);
  rng_.Write(q_, r.rng.data(), S * 3);
  tmpl_.Write(q_, r.tmpl.data(), r.tmpl.size());
  q_.Fill(counter_.get(), 0, S * sizeof(int));
  SetState(*init_, 0);
  q_.Launch(*init_, (N + 63) / 64 * 64, 64);
  const size_t groups = r.blocks();
  const bool fused = options_.launch != EngineOptions::Launch::kSplit && !rows_;
  const cl_mem no_textures = nullptr;  // OpenCL samples the buffer
  if (fused) {
    SetState(*fused_,
             fused_->Args(1, buf.get(), no_textures, tmpl_.get(), partial_.get(), counter_.get()));
  } else if (rows_) {
    eval_->Args(0, buf.get(), tmpl_.get(), cfg_.get(), coef_.get(), ref_.get(), running_.get(),
                pose_.get(), partial_.get());
  } else {
    eval_->Args(0, buf.get(), no_textures, tmpl_.get(), 1, cfg_.get(), coef_.get(), ref_.get(),
                running_.get(), pose_.get(), partial_.get());
  }
  if (!fused) {
    step_->Args(1, tmpl_.get(), partial_.get());
    SetState(*step_, 3);
  }
  for (int g = 0; g <= r.generations; ++g) {
    if (fused) {
      fused_->Arg(0, g);
      q_.Launch(*fused_, groups * EVOREC_BLOCK, EVOREC_BLOCK);
      continue;
    }
    if (rows_) {
      q_.Launch(*eval_, (N + 15) / 16 * 16, 16);
    } else {
      q_.Launch(*eval_, groups * EVOREC_BLOCK, EVOREC_BLOCK);
    }
    step_->Arg(0, g);
    q_.Launch(*step_, S * EVOREC_BLOCK, EVOREC_BLOCK);
  }
  out.res_x = ReadReal(res_x_, S * 6);
  out.res_f = ReadReal(res_f_, S);
  out.hist = ReadReal(hist_, S * G1);
  out.gens_run.resize(S);
  gens_run_.Read(q_, out.gens_run.data(), S);
  if (r.keep_population) {
    out.cand = ReadReal(r.cfg[2] == 2 ? tr_ : x_, N * 6);
    out.partial.resize(r.partial_floats());
    partial_.Read(q_, out.partial.data(), r.partial_floats());
  }
}

}  // namespace

std::unique_ptr<Engine> CreateOpenClEngine(const EngineOptions& options, fitness::Backend& backend,
                                           std::unique_ptr<fitness::Backend> owned) {
  auto* cl = dynamic_cast<fitness::OpenClBackend*>(&backend);
  if (!cl)
    Fail(ExitCode::kSoftware,
         "device loop: an OpenCL engine needs an OpenCL backend, got " + backend.name());
  return std::make_unique<OpenClEngine>(options, *cl, std::move(owned));
}

}  // namespace evorec::resident
