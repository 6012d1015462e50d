#include "minari_spaces.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "il/error.h"

namespace il::minari {

using ojson = nlohmann::ordered_json;  // a Dict's subspaces keep the order they were written in

namespace {

// The same caps as our own space JSON (checkpoint.cpp): what a Box promises its users must fit.
constexpr int64_t kMaxElements = int64_t{1} << 26;
constexpr std::size_t kMaxBytes = std::size_t{1} << 28;

// A number the way Python's json.dumps writes a float (Infinity, -Infinity, NaN for the rest).
void put_number(std::string& out, float x, DType t) {
  if (std::isnan(x)) {
    out += "NaN";
  } else if (std::isinf(x)) {
    out += x > 0 ? "Infinity" : "-Infinity";
  } else if (t == DType::UInt8) {
    out += std::to_string(static_cast<int>(x));  // numpy's tolist() of a uint8 array: ints
  } else {
    out += ojson(static_cast<double>(x)).dump();  // shortest text of the float32 value as a double
  }
}

// low/high as numpy's tolist() gives them: nested lists of the full shape (a scalar for shape ()).
void put_bounds(std::string& out, const Box& b, bool low, std::size_t dim, int64_t& index) {
  if (dim == b.shape.size()) {
    put_number(out, low ? b.low_at(index) : b.high_at(index), b.dtype);
    ++index;
    return;
  }
  out += "[";
  for (int64_t i = 0; i < b.shape[dim]; ++i) {
    if (i) out += ", ";
    put_bounds(out, b, low, dim + 1, index);
  }
  out += "]";
}

std::string box_json(const Box& b) {
  std::string s = "{\"type\": \"Box\", \"dtype\": \"";
  s += dtype_name(b.dtype);
  s += "\", \"shape\": [";
  for (std::size_t i = 0; i < b.shape.size(); ++i) s += (i ? ", " : "") + std::to_string(b.shape[i]);
  s += "], \"low\": ";
  int64_t k = 0;
  put_bounds(s, b, true, 0, k);
  s += ", \"high\": ";
  k = 0;
  put_bounds(s, b, false, 0, k);
  return s + "}";
}

[[noreturn]] void bad(const std::string& where, const std::string& what) { throw Error(where + ": " + what); }

const ojson& field(const ojson& j, const char* key, const std::string& where) {
  if (!j.is_object()) bad(where, "expected a JSON object");
  auto it = j.find(key);
  if (it == j.end()) bad(where, std::string("missing '") + key + "'");
  return *it;
}

std::string type_of(const ojson& j, const std::string& where) {
  const ojson& t = field(j, "type", where);
  if (!t.is_string()) bad(where, "'type' is not a string");
  return t.get<std::string>();
}

float bound(const ojson& x, DType t, const std::string& where) {
  float v = 0;
  if (x.is_string()) {  // python_json_to_strict made the bare tokens strings
    const auto& s = x.get_ref<const std::string&>();
    if (s == "inf")
      v = std::numeric_limits<float>::infinity();
    else if (s == "-inf")
      v = -std::numeric_limits<float>::infinity();
    else if (s == "nan")
      v = std::numeric_limits<float>::quiet_NaN();
    else
      bad(where, "bound " + x.dump() + " is not a number");
  } else if (x.is_number()) {
    const double d = x.get<double>();
    // float64 bounds beyond float32 (np.finfo(np.float64).max) become infinite, as numpy's cast does.
    v = std::fabs(d) > std::numeric_limits<float>::max() ? static_cast<float>(d > 0 ? INFINITY : -INFINITY)
                                                         : static_cast<float>(d);
  } else {
    bad(where, "bound " + x.dump() + " is not a number");
  }
  if (t == DType::UInt8 && !(v >= 0 && v <= 255 && v == std::floor(v)))
    bad(where, "bound " + x.dump() + " of a uint8 Box is not an integer in [0, 255]");
  return v;
}

void flatten(const ojson& x, DType t, std::size_t depth, std::size_t rank, std::vector<float>& out, int64_t cap,
             const std::string& where) {
  if (!x.is_array()) {
    if (depth != rank) bad(where, "bounds are nested less deeply than the shape");
    out.push_back(bound(x, t, where));
    return;
  }
  if (depth >= rank) bad(where, "bounds are nested more deeply than the shape");
  for (const auto& e : x) {
    flatten(e, t, depth + 1, rank, out, cap, where);
    if (static_cast<int64_t>(out.size()) > cap) bad(where, "more bounds than the shape has elements");
  }
}

Box parse_box(const ojson& j, const std::string& where) {
  if (type_of(j, where) != "Box") bad(where, "expected a Box, got " + type_of(j, where));
  Box b;
  const ojson& shape = field(j, "shape", where);
  if (!shape.is_array() || shape.size() > 8) bad(where, "shape " + shape.dump() + " is not a list of 0-8 sizes");
  int64_t n = 1;
  for (const auto& d : shape) {
    if (!d.is_number_integer() || d.get<int64_t>() < 0 || d.get<int64_t>() > kMaxElements)
      bad(where, "shape " + shape.dump() + ": sizes must be integers in [0, " + std::to_string(kMaxElements) + "]");
    b.shape.push_back(d.get<int64_t>());
    n *= b.shape.back();
    if (n > kMaxElements)
      bad(where, "shape " + shape.dump() + " has more than " + std::to_string(kMaxElements) + " elements");
  }
  const ojson& dtype = field(j, "dtype", where);
  if (dtype == "uint8")
    b.dtype = DType::UInt8;
  else if (dtype == "float32" || dtype == "float64")  // float64 data is read as float32
    b.dtype = DType::Float32;
  else
    bad(where, "dtype " + dtype.dump() + " is not supported (uint8, float32, float64)");
  for (const char* key : {"low", "high"}) {
    std::vector<float> v;
    flatten(field(j, key, where), b.dtype, 0, b.shape.size(), v, n, where + " " + key);
    if (static_cast<int64_t>(v.size()) != n && v.size() != 1)
      bad(where,
          std::string(key) + " holds " + std::to_string(v.size()) + " values for " + std::to_string(n) + " elements");
    (key[0] == 'l' ? b.low : b.high) = std::move(v);
  }
  return b;
}

ojson parse(const std::string& text, const std::string& where) {
  ojson j = ojson::parse(python_json_to_strict(text), nullptr, false);
  if (j.is_discarded()) bad(where, "not valid JSON");
  return j;
}

}  // namespace

std::string observation_space_json(const ObservationSpace& space) {
  std::string s = "{\"type\": \"Dict\", \"subspaces\": {";
  for (std::size_t i = 0; i < space.parts.size(); ++i)
    s += (i ? ", " : "") + ojson(space.parts[i].name).dump() + ": " + box_json(space.parts[i].box);
  return s + "}}";
}

std::string action_space_json(const ActionSpace& a) {
  if (a.discrete)
    return "{\"type\": \"Discrete\", \"dtype\": \"int64\", \"start\": 0, \"n\": " + std::to_string(a.n) + "}";
  return box_json(a.box);
}

ObservationSpace parse_observation_space(const std::string& text, bool& dict) {
  const std::string where = "observation_space";
  ojson j = parse(text, where);
  ObservationSpace s;
  const std::string type = type_of(j, where);
  if (type == "Box") {
    dict = false;
    s.parts.push_back({kPlainBoxPart, parse_box(j, where)});
  } else if (type == "Dict") {
    dict = true;
    const ojson& subs = field(j, "subspaces", where);
    if (!subs.is_object()) bad(where, "'subspaces' is not an object");
    for (auto it = subs.begin(); it != subs.end(); ++it) {
      const std::string sub = where + " '" + printable(it.key()) + "'";
      // The name is an HDF5 link name: no '/', no NUL (it would name another key), not . or ..
      if (it.key().empty() || it.key().find_first_of(std::string("/\0", 2)) != std::string::npos || it.key() == "." ||
          it.key() == "..")
        bad(sub, "not a usable part name");
      if (it.value().is_object() && type_of(it.value(), sub) != "Box")
        bad(sub, "only Box subspaces are supported, not " + type_of(it.value(), sub));
      s.parts.push_back({it.key(), parse_box(it.value(), sub)});
    }
    if (s.parts.empty()) bad(where, "a Dict without subspaces");
  } else {
    bad(where, "only Box and Dict-of-Box observations are supported, not " + type);
  }
  std::size_t bytes = 0;
  for (const auto& p : s.parts) bytes += p.box.bytes();
  if (bytes > kMaxBytes) bad(where, "more than " + std::to_string(kMaxBytes) + " bytes per observation");
  return s;
}

ActionSpace parse_action_space(const std::string& text) {
  const std::string where = "action_space";
  ojson j = parse(text, where);
  ActionSpace a;
  const std::string type = type_of(j, where);
  if (type == "Discrete") {
    const ojson& n = field(j, "n", where);
    const ojson& start = field(j, "start", where);
    if (!n.is_number_integer() || n.get<int64_t>() < 1 || n.get<int64_t>() > (int64_t{1} << 24))
      bad(where, "n " + n.dump() + " is not an integer in [1, 2^24]");
    if (!start.is_number_integer() || start.get<int64_t>() != 0)
      bad(where, "Discrete start " + start.dump() + " is not supported (only 0)");
    a.discrete = true;
    a.n = n.get<int64_t>();
  } else if (type == "Box") {
    a.box = parse_box(j, where);
    if (a.box.dtype != DType::Float32) bad(where, "continuous actions must be a float Box");
  } else {
    bad(where, "only Box and Discrete actions are supported, not " + type);
  }
  return a;
}

bool is_image_space(const Box& b) {
  if (b.dtype != DType::UInt8 || (b.shape.size() != 2 && b.shape.size() != 3) || b.shape[0] < 32 || b.shape[1] < 32)
    return false;
  for (int64_t i = 0; i < b.numel(); ++i)
    if (b.low_at(i) != 0 || b.high_at(i) != 255) return false;
  return true;
}

std::string python_json_to_strict(const std::string& in) {
  std::string out;
  out.reserve(in.size());
  bool str = false, esc = false;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (str) {
      out += c;
      if (esc)
        esc = false;
      else if (c == '\\')
        esc = true;
      else if (c == '"')
        str = false;
      continue;
    }
    if (c == '"') {
      str = true;
      out += c;
    } else if (in.compare(i, 8, "Infinity") == 0) {
      out += "\"inf\"", i += 7;
    } else if (in.compare(i, 9, "-Infinity") == 0) {
      out += "\"-inf\"", i += 8;
    } else if (in.compare(i, 3, "NaN") == 0) {
      out += "\"nan\"", i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace il::minari
