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

}  // namespace il
