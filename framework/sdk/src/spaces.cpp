#include "il/spaces.h"

#include <sstream>

#include "il/error.h"

namespace il {

const char* dtype_name(DType t) { return t == DType::UInt8 ? "uint8" : "float32"; }

int64_t Box::numel() const {
  int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

static std::string bound_str(const std::vector<float>& v) {
  std::ostringstream s;
  if (v.size() == 1) {
    s << v[0];
  } else {
    s << "[";
    for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
    s << "]";
  }
  return s.str();
}

std::string Box::str() const {
  std::ostringstream s;
  s << "Box(" << bound_str(low) << ", " << bound_str(high) << ", (";
  for (std::size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
  if (shape.size() == 1) s << ",";
  s << "), " << dtype_name(dtype) << ")";
  return s.str();
}

std::string ActionSpace::str() const { return discrete ? "Discrete(" + std::to_string(n) + ")" : box.str(); }

const ObservationPart* ObservationSpace::find(const std::string& name) const {
  for (const auto& p : parts)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> ObservationSpace::names() const {
  std::vector<std::string> n;
  for (const auto& p : parts) n.push_back(p.name);
  return n;
}

const ObservationPart& ObservationSpace::at(const std::string& name) const {
  if (auto p = find(name)) return *p;
  std::string known;
  for (const auto& p : parts) known += (known.empty() ? "" : ", ") + p.name;
  throw Error("no observation part '" + name + "' (the environment provides: " + known + ")");
}

std::string ObservationSpace::str() const {
  std::string s = "Dict(";
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? ", " : "") + parts[i].name + ": " + parts[i].box.str();
  return s + ")";
}

static void check_box(const Box& b, const std::string& where) {
  if (b.shape.empty()) throw Error(where + ": " + b.str() + " has no shape (a scalar is shape (1,))");
  for (auto d : b.shape)
    if (d <= 0)
      throw Error(where + ": " + b.str() + " has a dimension of size " + std::to_string(d) + ", expected >= 1");
  const auto n = static_cast<std::size_t>(b.numel());
  for (const auto* v : {&b.low, &b.high}) {
    const char* name = v == &b.low ? "low" : "high";
    if (v->size() != 1 && v->size() != n)
      throw Error(where + ": " + b.str() + ": '" + name + "' has " + std::to_string(v->size()) + " values for " +
                  std::to_string(n) + " elements, expected 1 (broadcast) or " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!(b.low_at(static_cast<int64_t>(i)) <= b.high_at(static_cast<int64_t>(i))))
      throw Error(where + ": " + b.str() + ": element " + std::to_string(i) + " has low " +
                  std::to_string(b.low_at(static_cast<int64_t>(i))) + " > high " +
                  std::to_string(b.high_at(static_cast<int64_t>(i))) + " (or a NaN bound)");
}

void check_spaces(const ObservationSpace& obs, const ActionSpace& act, const std::string& owner) {
  if (obs.parts.empty()) throw Error(owner + ": the observation space has no parts");
  for (std::size_t i = 0; i < obs.parts.size(); ++i) {
    const auto& p = obs.parts[i];
    if (p.name.empty()) throw Error(owner + ": observation part " + std::to_string(i) + " has an empty name");
    for (std::size_t j = 0; j < i; ++j)
      if (obs.parts[j].name == p.name) throw Error(owner + ": observation part '" + p.name + "' is declared twice");
    check_box(p.box, owner + ": observation part '" + p.name + "'");
  }
  if (act.discrete) {
    if (act.n < 1) throw Error(owner + ": action space Discrete(" + std::to_string(act.n) + "), expected n >= 1");
    return;
  }
  if (act.box.dtype != DType::Float32) throw Error(owner + ": action space " + act.box.str() + " must be float32");
  check_box(act.box, owner + ": action space");
}

}  // namespace il
