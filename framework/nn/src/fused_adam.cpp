// The fused Adam step (fused_adam.h says why its bits are torch's). This file is compiled with
// -ffp-contract=off, so that the only fused multiply-adds are the std::fma calls written here,
// and -fno-math-errno, so that sqrt vectorises.
#include "il/nn/fused_adam.h"

#include <ATen/Parallel.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <random>

namespace il::nn {

namespace {

// The scalars as ATen casts them to float for a float tensor.
struct Scalars {
  float b1, a1, b2, c2, s2, eps, ss;
};
Scalars scalars(double lr, double beta1, double beta2, double eps, int64_t step) {
  const double bc1 = 1 - std::pow(beta1, double(step)), bc2 = 1 - std::pow(beta2, double(step));
  return {float(beta1),          float(1 - beta1), float(beta2),      float(1 - beta2),
          float(std::sqrt(bc2)), float(eps),       float(-(lr / bc1))};
}

// exp_avg.mul_(b1).add_(g, 1 - b1); exp_avg_sq.mul_(b2).addcmul_(g, g, 1 - b2);
// denom = (exp_avg_sq.sqrt() / sqrt(bc2)).add_(eps); p.addcdiv_(exp_avg, denom, -lr / bc1)
template <bool FusedAddcmul>
__attribute__((always_inline)) inline void adam_loop(float* __restrict p, const float* __restrict g,
                                                     float* __restrict m, float* __restrict v, int64_t n,
                                                     const Scalars& s) {
#pragma GCC ivdep
  for (int64_t i = 0; i < n; ++i) {
    const float gi = g[i];
    const float mi = std::fma(gi, s.a1, m[i] * s.b1);  // ATen's vector add_: fmadd(other, alpha, self)
    const float vs = v[i] * s.b2, t = s.c2 * gi;
    const float vi = FusedAddcmul ? std::fma(t, gi, vs) : vs + t * gi;  // self + value * t1 * t2
    const float d = std::sqrt(vi) / s.s2 + s.eps;
    p[i] = p[i] + s.ss * mi / d;  // self + value * t1 / t2
    m[i] = mi;
    v[i] = vi;
  }
}
// The loop compiled for each ISA (inlined into each: the same operations, wider vectors); chosen
// at run time. Without FMA, std::fma is libm's (exact, slow).
using LoopFn = void (*)(float*, const float*, float*, float*, int64_t, const Scalars&);
template <bool F>
__attribute__((target("avx512f"))) void loop_avx512(float* p, const float* g, float* m, float* v, int64_t n,
                                                    const Scalars& s) {
  adam_loop<F>(p, g, m, v, n, s);
}
template <bool F>
__attribute__((target("avx2,fma"))) void loop_avx2(float* p, const float* g, float* m, float* v, int64_t n,
                                                   const Scalars& s) {
  adam_loop<F>(p, g, m, v, n, s);
}
template <bool F>
void loop_plain(float* p, const float* g, float* m, float* v, int64_t n, const Scalars& s) {
  adam_loop<F>(p, g, m, v, n, s);
}
template <bool F>
LoopFn loop_for_cpu() {
  if (__builtin_cpu_supports("avx512f")) return &loop_avx512<F>;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return &loop_avx2<F>;
  return &loop_plain<F>;
}

void run(int variant, float* p, const float* g, float* m, float* v, int64_t n, const Scalars& s) {
  static const LoopFn fused = loop_for_cpu<true>(), unfused = loop_for_cpu<false>();
  const LoopFn loop = variant == 1 ? fused : unfused;
  at::parallel_for(0, n, at::internal::GRAIN_SIZE,
                   [&](int64_t b, int64_t e) { loop(p + b, g + b, m + b, v + b, e - b, s); });
}

bool dense_alike(const torch::Tensor& a, const torch::Tensor& b) {
  return a.scalar_type() == torch::kFloat32 && b.scalar_type() == torch::kFloat32 && a.device().is_cpu() &&
         b.device().is_cpu() && a.is_non_overlapping_and_dense() && a.strides() == b.strides() &&
         a.sizes() == b.sizes();
}

// torch::optim::Adam::step's ops for one parameter at step `step`, as libtorch 1.13 writes them (no
// weight decay, no amsgrad).
void torch_ops(torch::Tensor& p, const torch::Tensor& grad, torch::Tensor& exp_avg, torch::Tensor& exp_avg_sq,
               double lr, double beta1, double beta2, double eps, int64_t step) {
  const double bias_correction1 = 1 - std::pow(beta1, double(step));
  const double bias_correction2 = 1 - std::pow(beta2, double(step));
  exp_avg.mul_(beta1).add_(grad, 1 - beta1);
  exp_avg_sq.mul_(beta2).addcmul_(grad, grad, 1 - beta2);
  auto denom = (exp_avg_sq.sqrt() / std::sqrt(bias_correction2)).add_(eps);
  p.addcdiv_(exp_avg, denom, -(lr / bias_correction1));
}

// The variant (0 or 1) whose loop gives torch's op sequence's bits for tensors of n elements over
// a few steps of random gradients, or -1.
int check_variant(int64_t n, double lr, double beta1, double beta2, double eps) {
  torch::NoGradGuard no_grad;
  std::mt19937 gen(777);
  std::normal_distribution<float> u(0.0f, 1.0f);
  auto random = [&](float scale) {
    auto t = torch::empty({n});
    float* q = t.data_ptr<float>();
    for (int64_t i = 0; i < n; ++i) q[i] = scale * u(gen);
    return t;
  };
  const auto p0 = random(0.1f);
  std::vector<torch::Tensor> grads;
  for (int k = 0; k < 3; ++k) grads.push_back(random(k == 0 ? 1e-3f : 1.0f));
  auto want_p = p0.clone(), want_m = torch::zeros({n}), want_v = torch::zeros({n});
  for (int k = 0; k < 3; ++k) torch_ops(want_p, grads[size_t(k)], want_m, want_v, lr, beta1, beta2, eps, k + 1);
  auto same = [](const torch::Tensor& a, const torch::Tensor& b) {
    return std::memcmp(a.data_ptr<float>(), b.data_ptr<float>(), size_t(a.numel()) * sizeof(float)) == 0;
  };
  for (int variant : {1, 0}) {
    auto p = p0.clone(), m = torch::zeros({n}), v = torch::zeros({n});
    for (int k = 0; k < 3; ++k)
      run(variant, p.data_ptr<float>(), grads[size_t(k)].data_ptr<float>(), m.data_ptr<float>(), v.data_ptr<float>(), n,
          scalars(lr, beta1, beta2, eps, k + 1));
    if (same(p, want_p) && same(m, want_m) && same(v, want_v)) return variant;
  }
  return -1;
}

}  // namespace

FusedAdam::FusedAdam(std::vector<torch::Tensor> params, double lr, double beta1, double beta2, double eps)
    : params_(std::move(params)), state_(params_.size()), lr_(lr), beta1_(beta1), beta2_(beta2), eps_(eps) {
  static std::mutex mu;
  static std::map<std::tuple<int64_t, double, double, double, double, int>, int> verdicts;
  const char* env = std::getenv("IL_FUSED_ADAM");  // 0: torch's op sequence everywhere (to measure)
  const bool off = env && std::strcmp(env, "0") == 0;
  for (size_t i = 0; i < params_.size(); ++i) {
    const auto& p = params_[i];
    state_[i].exp_avg = torch::zeros_like(p, at::MemoryFormat::Preserve);
    state_[i].exp_avg_sq = torch::zeros_like(p, at::MemoryFormat::Preserve);
    if (off || !dense_alike(p, state_[i].exp_avg)) continue;
    const auto key = std::make_tuple(p.numel(), lr, beta1, beta2, eps, at::get_num_threads());
    std::lock_guard<std::mutex> lock(mu);
    auto it = verdicts.find(key);
    if (it == verdicts.end()) it = verdicts.emplace(key, check_variant(p.numel(), lr, beta1, beta2, eps)).first;
    state_[i].variant = it->second;
  }
}

void FusedAdam::zero_grad() {
  for (auto& p : params_)
    if (p.grad().defined()) {
      p.mutable_grad().detach_();
      p.mutable_grad().zero_();
    }
}

void FusedAdam::step_ops(torch::Tensor& p, const torch::Tensor& grad, State& s) const {
  torch_ops(p, grad, s.exp_avg, s.exp_avg_sq, lr_, beta1_, beta2_, eps_, s.step);
}

void FusedAdam::step() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    auto& p = params_[i];
    const auto& grad = p.grad();
    if (!grad.defined()) continue;
    State& s = state_[i];
    ++s.step;
    if (s.variant < 0 || !dense_alike(p, grad)) {
      step_ops(p, grad, s);
      continue;
    }
    run(s.variant, p.data_ptr<float>(), grad.data_ptr<float>(), s.exp_avg.data_ptr<float>(),
        s.exp_avg_sq.data_ptr<float>(), p.numel(), scalars(lr_, beta1_, beta2_, eps_, s.step));
    // Written through the raw pointer: bump the version as addcdiv_ would (packed weights and
    // autograd's saved-tensor checks read it).
    p.unsafeGetTensorImpl()->bump_version();
  }
}

int FusedAdam::fused_parameters() const {
  int n = 0;
  for (const auto& s : state_) n += s.variant >= 0;
  return n;
}

}  // namespace il::nn
