#include "sim/numpy_rng.h"

#include <random>

namespace car_racing {
namespace {

constexpr uint32_t INIT_A = 0x43b0d7e5, MULT_A = 0x931e8875, INIT_B = 0x8b51f9dd, MULT_B = 0x58f38ded;
constexpr uint32_t MIX_MULT_L = 0xca01f9dd, MIX_MULT_R = 0x4973f715;

struct HashMix {
  uint32_t h = INIT_A;
  uint32_t operator()(uint32_t v) {
    v ^= h;
    h *= MULT_A;
    v *= h;
    v ^= v >> 16;
    return v;
  }
};

uint32_t mix(uint32_t x, uint32_t y) {
  uint32_t r = MIX_MULT_L * x - MIX_MULT_R * y;
  r ^= r >> 16;
  return r;
}

}  // namespace

std::array<uint32_t, 4> NumpyRng::seed_pool(std::span<const uint32_t> entropy) {
  std::array<uint32_t, 4> pool{};
  HashMix hashmix;
  for (size_t i = 0; i < 4; ++i) pool[i] = hashmix(i < entropy.size() ? entropy[i] : 0u);
  for (size_t src = 0; src < 4; ++src)
    for (size_t dst = 0; dst < 4; ++dst)
      if (src != dst) pool[dst] = mix(pool[dst], hashmix(pool[src]));
  for (size_t i = 4; i < entropy.size(); ++i)
    for (size_t dst = 0; dst < 4; ++dst) pool[dst] = mix(pool[dst], hashmix(entropy[i]));
  return pool;
}

std::array<uint64_t, 4> NumpyRng::generate_state(std::span<const uint32_t> entropy) {
  const auto pool = seed_pool(entropy);
  uint32_t g = INIT_B;
  std::array<uint32_t, 8> w{};
  for (size_t k = 0; k < 8; ++k) {
    uint32_t v = pool[k % 4];
    v ^= g;
    g *= MULT_B;
    v *= g;
    v ^= v >> 16;
    w[k] = v;
  }
  std::array<uint64_t, 4> q{};
  for (size_t j = 0; j < 4; ++j) q[j] = static_cast<uint64_t>(w[2 * j]) | (static_cast<uint64_t>(w[2 * j + 1]) << 32);
  return q;
}

std::vector<uint32_t> NumpyRng::seed_words(uint64_t seed) {
  std::vector<uint32_t> words;
  do {
    words.push_back(static_cast<uint32_t>(seed));
    seed >>= 32;
  } while (seed != 0);
  return words;
}

void NumpyRng::seed_pcg(const std::array<uint64_t, 4>& q) {
  const uint128 initstate = (static_cast<uint128>(q[0]) << 64) | q[1];
  const uint128 initseq = (static_cast<uint128>(q[2]) << 64) | q[3];
  inc_ = (initseq << 1) | 1;
  state_ = 0;
  state_ = state_ * kMult + inc_;
  state_ += initstate;
  state_ = state_ * kMult + inc_;
  has_uint32_ = false;
  uinteger_ = 0;
}

NumpyRng::NumpyRng(std::span<const uint32_t> entropy) {
  static constexpr uint32_t kZero[1] = {0};
  seed_pcg(generate_state(entropy.empty() ? std::span<const uint32_t>(kZero) : entropy));
}

NumpyRng::NumpyRng(uint64_t seed) : NumpyRng(std::span<const uint32_t>(seed_words(seed))) {}

NumpyRng NumpyRng::from_os_entropy() {
  std::random_device rd;
  const std::array<uint32_t, 4> words{rd(), rd(), rd(), rd()};
  return NumpyRng(std::span<const uint32_t>(words));
}

int64_t NumpyRng::integers(uint32_t high) {
  if (high <= 1) return 0;  // numpy draws nothing for a single-value range
  const uint32_t rng = high - 1;
  const uint64_t rng_excl = static_cast<uint64_t>(rng) + 1;
  uint64_t m = static_cast<uint64_t>(next32()) * rng_excl;
  uint32_t leftover = static_cast<uint32_t>(m);
  if (leftover < rng_excl) {
    const uint32_t threshold = static_cast<uint32_t>((UINT32_MAX - rng) % rng_excl);
    while (leftover < threshold) {
      m = static_cast<uint64_t>(next32()) * rng_excl;
      leftover = static_cast<uint32_t>(m);
    }
  }
  return static_cast<int64_t>(m >> 32);
}

}  // namespace car_racing
