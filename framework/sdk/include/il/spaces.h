// Observation and action spaces, following Gymnasium: Box (bounded array) and Discrete(n).
// Observations are a dictionary of named Box parts (e.g. "pixels", "state"); a policy names the
// part it consumes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace il {

enum class DType { UInt8, Float32 };
const char* dtype_name(DType t);
inline std::size_t dtype_size(DType t) { return t == DType::UInt8 ? 1 : 4; }

struct Box {
  std::vector<int64_t> shape;
  DType dtype = DType::Float32;
  std::vector<float> low, high;  // one entry per element, or one entry broadcast to all

  int64_t numel() const;
  std::size_t bytes() const { return static_cast<std::size_t>(numel()) * dtype_size(dtype); }
  float low_at(int64_t i) const { return low.size() == 1 ? low[0] : low[i]; }
  float high_at(int64_t i) const { return high.size() == 1 ? high[0] : high[i]; }
  std::string str() const;  // "Box(0, 255, (96, 96, 3), uint8)"
};

// Continuous actions are a float32 Box; Discrete(n) actions are passed as one float holding an
// integer in [0, n) so that every policy writes actions into the same float buffer.
struct ActionSpace {
  bool discrete = false;
  Box box;        // continuous
  int64_t n = 0;  // discrete
  int64_t dim() const { return discrete ? 1 : box.numel(); }
  std::string str() const;
};

struct ObservationPart {
  std::string name;
  Box box;
};

struct ObservationSpace {
  std::vector<ObservationPart> parts;
  const ObservationPart* find(const std::string& name) const;
  const ObservationPart& at(const std::string& name) const;  // throws naming the known parts
  std::vector<std::string> names() const;
  std::string str() const;
};

// Checks what an env declares: every Box has a non-empty shape of positive sizes, `low` and `high`
// with one value or one per element and low <= high; part names are unique and non-empty;
// Discrete has n >= 1 (and continuous actions are float32). Throws il::Error naming `owner`, the
// space and the part. The registry checks every env it makes.
void check_spaces(const ObservationSpace& obs, const ActionSpace& act, const std::string& owner);

}  // namespace il
