// The packed linear layer (packed_linear.h says why it exists and why its bits are torch's).
#include "il/nn/packed_linear.h"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <tuple>
#include <utility>

namespace il::nn {

namespace {

constexpr int kPanel = 16;   // outputs per packed panel: packed[(p * in + k) * 16 + j] = W[16 p + j][k]
constexpr int64_t kQ = 320;  // OpenBLAS's SGEMM_DEFAULT_Q for Haswell: the inputs summed per block

// The next block of inputs [ls, ls + length): OpenBLAS's level-3 driver takes Q at a time and splits
// a remainder between Q and 2Q in two halves rounded up to its unroll of 8.
int64_t block_length(int64_t remaining) {
  if (remaining >= 2 * kQ) return kQ;
  if (remaining > kQ) return (remaining / 2 + 7) / 8 * 8;
  return remaining;
}

enum class Isa { None, Avx2, Avx512 };
bool has_avx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
bool has_avx512() { return __builtin_cpu_supports("avx512f") != 0; }
// The kernel used: the widest the CPU has, unless IL_PACKED_LINEAR says otherwise (0: none, avx2).
Isa cpu_isa() {
  static const Isa isa = [] {
    const char* e = std::getenv("IL_PACKED_LINEAR");
    if (e && std::strcmp(e, "0") == 0) return Isa::None;
    if (has_avx512() && !(e && std::strcmp(e, "avx2") == 0)) return Isa::Avx512;
    return has_avx2() ? Isa::Avx2 : Isa::None;
  }();
  return isa;
}

// MR rows of x times NP panels: c[m][0 .. 16 NP) = bias + the blocks' chains (c starts as the bias).
template <int MR, int NP>
__attribute__((target("avx512f"))) void tile_avx512(const float* x, int64_t in, const float* pk, float* c) {
  for (int64_t ls = 0; ls < in;) {
    const int64_t len = block_length(in - ls);
    __m512 acc[MR][NP];
    for (int m = 0; m < MR; ++m)
      for (int p = 0; p < NP; ++p) acc[m][p] = _mm512_setzero_ps();
    for (int64_t k = ls; k < ls + len; ++k) {
      __m512 w[NP];
      for (int p = 0; p < NP; ++p) w[p] = _mm512_loadu_ps(pk + (p * in + k) * kPanel);
      for (int m = 0; m < MR; ++m) {
        const __m512 xb = _mm512_set1_ps(x[m * in + k]);
        for (int p = 0; p < NP; ++p) acc[m][p] = _mm512_fmadd_ps(xb, w[p], acc[m][p]);
      }
    }
    for (int m = 0; m < MR; ++m)
      for (int p = 0; p < NP; ++p) {
        float* cp = c + m * NP * kPanel + p * kPanel;
        _mm512_storeu_ps(cp, _mm512_add_ps(_mm512_loadu_ps(cp), acc[m][p]));
      }
    ls += len;
  }
}

// The same sums with 8-wide vectors: one panel as two halves, MR <= 4 rows.
template <int MR>
__attribute__((target("avx2,fma"))) void tile_avx2(const float* x, int64_t in, const float* pk, float* c) {
  for (int64_t ls = 0; ls < in;) {
    const int64_t len = block_length(in - ls);
    __m256 acc[MR][2];
    for (int m = 0; m < MR; ++m) acc[m][0] = acc[m][1] = _mm256_setzero_ps();
    for (int64_t k = ls; k < ls + len; ++k) {
      const __m256 w0 = _mm256_loadu_ps(pk + k * kPanel), w1 = _mm256_loadu_ps(pk + k * kPanel + 8);
      for (int m = 0; m < MR; ++m) {
        const __m256 xb = _mm256_set1_ps(x[m * in + k]);
        acc[m][0] = _mm256_fmadd_ps(xb, w0, acc[m][0]);
        acc[m][1] = _mm256_fmadd_ps(xb, w1, acc[m][1]);
      }
    }
    for (int m = 0; m < MR; ++m)
      for (int h = 0; h < 2; ++h) {
        float* cp = c + m * kPanel + h * 8;
        _mm256_storeu_ps(cp, _mm256_add_ps(_mm256_loadu_ps(cp), acc[m][h]));
      }
    ls += len;
  }
}

using TileFn = void (*)(const float*, int64_t, const float*, float*);

template <int NP, int... MR>
constexpr std::array<TileFn, sizeof...(MR)> avx512_table(std::integer_sequence<int, MR...>) {
  return {&tile_avx512<MR + 1, NP>...};
}
template <int... MR>
constexpr std::array<TileFn, sizeof...(MR)> avx2_table(std::integer_sequence<int, MR...>) {
  return {&tile_avx2<MR + 1>...};
}

// y [batch, out] = x [batch, in] W^T + bias (bias_padded: the bias, or zeros, over all panels).
void compute(Isa isa, const float* x, int64_t batch, int64_t in, const float* packed, int64_t out,
             const float* bias_padded, float* y) {
  const int64_t panels = (out + kPanel - 1) / kPanel;
  const int rows = isa == Isa::Avx512 ? 8 : 4;       // rows per tile
  const int64_t group = isa == Isa::Avx512 ? 2 : 1;  // panels per tile
  const int64_t row_tiles = (batch + rows - 1) / rows, groups = (panels + group - 1) / group;
  static constexpr auto t1 = avx512_table<1>(std::make_integer_sequence<int, 8>{});
  static constexpr auto t2 = avx512_table<2>(std::make_integer_sequence<int, 8>{});
  static constexpr auto ta = avx2_table(std::make_integer_sequence<int, 4>{});
  // Tiles ordered panel group first: a thread's share of the tiles reads its share of the weights
  // (the weights, 4 MB for Linear(4096, 256), are what a small batch's time goes to), and the row
  // tiles of a group reuse its panels from cache.
  at::parallel_for(0, row_tiles * groups, 1, [&](int64_t begin, int64_t end) {
    alignas(64) float c[8 * 2 * kPanel];
    for (int64_t u = begin; u < end; ++u) {
      const int64_t g = u / row_tiles, r0 = (u % row_tiles) * rows;
      const int64_t p0 = g * group, np = std::min(group, panels - p0);
      const int mr = int(std::min<int64_t>(rows, batch - r0));
      const int64_t width = np * kPanel;
      for (int m = 0; m < mr; ++m) std::memcpy(c + m * width, bias_padded + p0 * kPanel, size_t(width) * sizeof(float));
      const float* pk = packed + p0 * in * kPanel;
      if (isa == Isa::Avx512)
        (np == 2 ? t2 : t1)[size_t(mr - 1)](x + r0 * in, in, pk, c);
      else
        ta[size_t(mr - 1)](x + r0 * in, in, pk, c);
      const int64_t cols = std::min(width, out - p0 * kPanel);
      for (int m = 0; m < mr; ++m)
        std::memcpy(y + (r0 + m) * out + p0 * kPanel, c + m * width, size_t(cols) * sizeof(float));
    }
  });
}

void pack(const float* w, int64_t out, int64_t in, std::vector<float>& packed) {
  const int64_t panels = (out + kPanel - 1) / kPanel;
  packed.assign(size_t(panels * in * kPanel), 0.0f);
  for (int64_t n = 0; n < out; ++n) {
    float* dst = packed.data() + (n / kPanel) * in * kPanel + n % kPanel;
    const float* src = w + n * in;
    for (int64_t k = 0; k < in; ++k) dst[k * kPanel] = src[k];
  }
}

std::vector<float> padded_bias(const torch::Tensor& bias, int64_t out) {
  std::vector<float> b(size_t((out + kPanel - 1) / kPanel * kPanel), 0.0f);
  if (bias.defined()) {
    const auto bc = bias.contiguous();
    std::memcpy(b.data(), bc.data_ptr<float>(), size_t(out) * sizeof(float));
  }
  return b;
}

// The packed kernel against at::linear on random data of this shape. The sums' order does not
// depend on the values, but two orders can round alike on one draw, so two draws must both match.
bool check(Isa isa, int64_t batch, int64_t in, int64_t out, bool has_bias) {
  torch::NoGradGuard no_grad;
  std::mt19937 gen(12345);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto fill = [&](torch::Tensor t, float scale) {
    float* p = t.data_ptr<float>();
    for (int64_t i = 0; i < t.numel(); ++i) p[i] = scale * u(gen);
    return t;
  };
  for (int draw = 0; draw < 2; ++draw) {
    auto x = fill(torch::empty({batch, in}), 1.0f);
    auto w = fill(torch::empty({out, in}), 0.05f);
    auto b = has_bias ? fill(torch::empty({out}), 0.5f) : torch::Tensor();
    const auto want = at::linear(x, w, b);
    std::vector<float> packed;
    pack(w.data_ptr<float>(), out, in, packed);
    const auto bias = padded_bias(b, out);
    std::vector<float> got(size_t(batch * out));
    compute(isa, x.data_ptr<float>(), batch, in, packed.data(), out, bias.data(), got.data());
    if (std::memcmp(got.data(), want.contiguous().data_ptr<float>(), got.size() * sizeof(float)) != 0) return false;
  }
  return true;
}

}  // namespace

bool PackedLinear::verified(int64_t batch, int64_t in, int64_t out, bool bias) {
  const Isa isa = cpu_isa();
  if (isa == Isa::None || batch <= 0 || in <= 0 || out <= 0) return false;
  using Key = std::tuple<int64_t, int64_t, int64_t, bool, int>;
  static std::mutex mu;
  static std::map<Key, bool> verdicts;
  const Key key{batch, in, out, bias, at::get_num_threads()};
  std::lock_guard<std::mutex> lock(mu);
  auto it = verdicts.find(key);
  if (it == verdicts.end()) it = verdicts.emplace(key, check(isa, batch, in, out, bias)).first;
  return it->second;
}

std::vector<std::string> PackedLinear::kernels() {
  switch (cpu_isa()) {
    case Isa::Avx512:
      return {"avx512", "avx2"};
    case Isa::Avx2:
      return {"avx2"};
    case Isa::None:
      break;
  }
  return {};
}

bool PackedLinear::matches_torch(const std::string& kernel, int64_t batch, int64_t in, int64_t out, bool bias) {
  const auto ks = kernels();
  if (std::find(ks.begin(), ks.end(), kernel) == ks.end() || batch <= 0 || in <= 0 || out <= 0) return false;
  return check(kernel == "avx512" ? Isa::Avx512 : Isa::Avx2, batch, in, out, bias);
}

torch::Tensor PackedLinear::operator()(torch::nn::LinearImpl& layer, const torch::Tensor& x) {
  const torch::Tensor& w = layer.weight;
  const torch::Tensor& b = layer.bias;
  const bool usable = !torch::GradMode::is_enabled() && x.dim() == 2 && x.scalar_type() == torch::kFloat32 &&
                      x.device().is_cpu() && w.scalar_type() == torch::kFloat32 && w.is_contiguous() &&
                      x.size(1) == w.size(1) && (!b.defined() || b.scalar_type() == torch::kFloat32);
  if (!usable || !verified(x.size(0), w.size(1), w.size(0), b.defined())) return layer.forward(x);
  const int64_t batch = x.size(0), in = w.size(1), out = w.size(0);
  if (packed_of_ != w.data_ptr() || version_ != int64_t(w._version()) || in_ != in || out_ != out) {
    pack(w.data_ptr<float>(), out, in, packed_);
    packed_of_ = w.data_ptr(), version_ = int64_t(w._version()), in_ = in, out_ = out;
  }
  const auto xc = x.contiguous();
  const auto bias = padded_bias(b, out);
  auto y = torch::empty({batch, out});
  compute(cpu_isa(), xc.data_ptr<float>(), batch, in, packed_.data(), out, bias.data(), y.data_ptr<float>());
  return y;
}

}  // namespace il::nn
