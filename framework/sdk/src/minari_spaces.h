// Spaces as Minari stores them in metadata.json (minari/serialization.py, serialize_space and
// deserialize_space): a JSON text per space, Box = {"type": "Box", "dtype": "float32", "shape":
// [..], "low": <nested list of the full shape>, "high": ...}, infinite bounds as Python's json
// writes them (the bare tokens Infinity, -Infinity, NaN), Dict = {"type": "Dict", "subspaces":
// {name: space}}, Discrete = {"type": "Discrete", "dtype": "int64", "start": 0, "n": n}.
// Internal to il_sdk (datasets).
#pragma once
#include <string>

#include "il/spaces.h"

namespace il::minari {

// Our observation space is always written as a Dict of its parts (one HDF5 sub-dataset each).
std::string observation_space_json(const ObservationSpace& space);
std::string action_space_json(const ActionSpace& space);

// The name given to the one part of a plain Box observation space (datasets made by others).
inline constexpr const char* kPlainBoxPart = "observation";

// Parses what Minari wrote. Accepted: a Box or a Dict of Boxes (uint8, float32, or float64 read
// as float32) for observations; a float Box or Discrete(n) starting at 0 for actions. `dict` says
// whether the observations were a Dict (sub-datasets) or a plain Box (one dataset). Throws
// il::Error "<space>: what is wrong".
ObservationSpace parse_observation_space(const std::string& text, bool& dict);
ActionSpace parse_action_space(const std::string& text);

// Minari's is_image_space (minari/dataset/minari_storage.py): a uint8 Box of rank 2 or 3, at
// least 32 x 32, bounds 0 and 255. Minari JPEG-encodes such parts unless jpeg_encoding is false.
bool is_image_space(const Box& box);

// Python's json accepts the bare tokens NaN, Infinity and -Infinity; nlohmann::json does not.
// Returns the text with those tokens (outside strings) replaced by the strings "nan", "inf",
// "-inf".
std::string python_json_to_strict(const std::string& text);

}  // namespace il::minari
