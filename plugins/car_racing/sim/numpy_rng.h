// numpy's default Generator: SeedSequence -> PCG64 (XSL-RR 128/64) -> random()/uniform()/integers()
// (docs/car_racing.md §5). Bit-exact with numpy 1.24: Gymnasium seeds with
// Generator(PCG64(SeedSequence(seed))) and the whole track depends on this stream.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace car_racing {

using uint128 = unsigned __int128;

class NumpyRng {
 public:
  // Entropy words least significant first (seed 2^40+7 = {7, 256}); an empty list means {0}.
  explicit NumpyRng(std::span<const uint32_t> entropy);
  explicit NumpyRng(uint64_t seed);
  // 128 bits from std::random_device, like numpy's SeedSequence() without a seed.
  static NumpyRng from_os_entropy();

  static std::vector<uint32_t> seed_words(uint64_t seed);
  // SeedSequence internals, exposed for the check values of docs/car_racing.md §5.7.
  static std::array<uint32_t, 4> seed_pool(std::span<const uint32_t> entropy);
  static std::array<uint64_t, 4> generate_state(std::span<const uint32_t> entropy);

  uint64_t next64() {
    state_ = state_ * kMult + inc_;
    const uint64_t hi = static_cast<uint64_t>(state_ >> 64), lo = static_cast<uint64_t>(state_);
    const unsigned rot = static_cast<unsigned>(hi >> 58);
    const uint64_t x = hi ^ lo;
    return (x >> rot) | (x << ((64 - rot) & 63));
  }
  // numpy keeps the unused upper half of a 64-bit draw for the next 32-bit request.
  uint32_t next32() {
    if (has_uint32_) {
      has_uint32_ = false;
      return uinteger_;
    }
    const uint64_t v = next64();
    has_uint32_ = true;
    uinteger_ = static_cast<uint32_t>(v >> 32);
    return static_cast<uint32_t>(v);
  }
  double random() { return static_cast<double>(next64() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double low, double high) {
    const double range = high - low;
    return low + range * random();
  }
  // Generator.integers(high) for 1 <= high <= 2^32 - 1: Lemire's method on buffered 32-bit draws.
  int64_t integers(uint32_t high);

  uint128 state() const { return state_; }
  uint128 inc() const { return inc_; }
  bool has_uint32() const { return has_uint32_; }

  static constexpr uint128 kMult = (static_cast<uint128>(2549297995355413924ULL) << 64) | 4865540595714422341ULL;

 private:
  void seed_pcg(const std::array<uint64_t, 4>& q);

  uint128 state_ = 0, inc_ = 0;
  bool has_uint32_ = false;
  uint32_t uinteger_ = 0;
};

}  // namespace car_racing
