// Transitions: the in-memory training view of a dataset. The writer is dataset_writer.cpp, the
// reader dataset_reader.cpp.
#include "il/dataset.h"

#include <cstring>

#include "il/error.h"

namespace il {

// --- Transitions -------------------------------------------------------------------------------

Transitions::Transitions(ObservationSpace space, std::vector<std::string> parts, int64_t action_dim)
    : parts_(std::move(parts)), action_dim_(action_dim) {
  if (parts_.empty()) parts_ = space.names();
  for (const auto& p : parts_) space_.parts.push_back(space.at(p));
  data_.resize(parts_.size());
}

int Transitions::index(const std::string& name) const {
  for (std::size_t i = 0; i < parts_.size(); ++i)
    if (parts_[i] == name) return static_cast<int>(i);
  std::string known;
  for (const auto& p : parts_) known += " " + p;
  throw Error("transitions hold no observation part '" + name + "' (stored:" + known + ")");
}

const uint8_t* Transitions::part(const std::string& name) const { return data_[index(name)].data(); }
std::size_t Transitions::part_bytes(const std::string& name) const { return space_.parts[index(name)].box.bytes(); }

void Transitions::reserve(int64_t n) {
  for (std::size_t i = 0; i < parts_.size(); ++i)
    data_[i].reserve(space_.parts[i].box.bytes() * static_cast<std::size_t>(n));
  actions_.reserve(static_cast<std::size_t>(n * action_dim_));
}

void Transitions::add(const Observation& obs, std::span<const float> label) {
  if (static_cast<int64_t>(label.size()) != action_dim_)
    throw Error("transition label has " + std::to_string(label.size()) + " values, expected " +
                std::to_string(action_dim_));
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    int k = obs.index(parts_[i]);
    if (k < 0) throw Error("observation lacks part '" + parts_[i] + "'");
    const uint8_t* p = obs.bytes(k);
    data_[i].insert(data_[i].end(), p, p + space_.parts[i].box.bytes());
  }
  actions_.insert(actions_.end(), label.begin(), label.end());
  ++n_;
}

void Transitions::append(const Transitions& o) {
  if (o.parts_ != parts_ || o.action_dim_ != action_dim_)
    throw Error("cannot append transitions with other parts or actions");
  for (std::size_t i = 0; i < parts_.size(); ++i) data_[i].insert(data_[i].end(), o.data_[i].begin(), o.data_[i].end());
  actions_.insert(actions_.end(), o.actions_.begin(), o.actions_.end());
  n_ += o.n_;
}

void Transitions::gather(const std::vector<int64_t>& rows, ObservationBatch& out, std::vector<float>* labels) const {
  if (out.size() != static_cast<int64_t>(rows.size()) || out.space().parts.size() != parts_.size())
    out = ObservationBatch(space_, static_cast<int64_t>(rows.size()));
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    std::size_t b = space_.parts[i].box.bytes();
    uint8_t* dst = out.part_data(static_cast<int>(i));
    for (std::size_t r = 0; r < rows.size(); ++r)
      std::memcpy(dst + r * b, data_[i].data() + static_cast<std::size_t>(rows[r]) * b, b);
  }
  if (labels) {
    labels->resize(rows.size() * static_cast<std::size_t>(action_dim_));
    for (std::size_t r = 0; r < rows.size(); ++r)
      std::memcpy(labels->data() + r * action_dim_, actions_.data() + rows[r] * action_dim_,
                  sizeof(float) * action_dim_);
  }
}

}  // namespace il
