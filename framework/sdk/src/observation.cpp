#include "il/observation.h"

#include <cstring>

#include "il/error.h"

namespace il {

int Observation::index(const std::string& name) const {
  for (std::size_t i = 0; i < space_->parts.size(); ++i)
    if (space_->parts[i].name == name) return static_cast<int>(i);
  return -1;
}

int Observation::checked_index(const std::string& name) const {
  int i = index(name);
  if (i < 0) space_->at(name);  // throws with the known names
  return i;
}

ObservationBatch::ObservationBatch(ObservationSpace space, int64_t n) : space_(std::move(space)), n_(n) {
  for (const auto& p : space_.parts) data_.emplace_back(p.box.bytes() * static_cast<std::size_t>(n));
}

Observation ObservationBatch::at(int64_t i) {
  std::vector<uint8_t*> ptrs;
  for (std::size_t k = 0; k < data_.size(); ++k)
    ptrs.push_back(data_[k].data() + space_.parts[k].box.bytes() * static_cast<std::size_t>(i));
  return Observation(&space_, std::move(ptrs));
}

int ObservationBatch::index(const std::string& name) const {
  for (std::size_t i = 0; i < space_.parts.size(); ++i)
    if (space_.parts[i].name == name) return static_cast<int>(i);
  return -1;
}

int ObservationBatch::checked_index(const std::string& name) const {
  int i = index(name);
  if (i < 0) space_.at(name);
  return i;
}

void ObservationBatch::copy_slot(int64_t to, const ObservationBatch& src, int64_t from) {
  for (std::size_t k = 0; k < data_.size(); ++k) {
    std::size_t b = space_.parts[k].box.bytes();
    std::memcpy(data_[k].data() + b * static_cast<std::size_t>(to),
                src.data_[k].data() + b * static_cast<std::size_t>(from), b);
  }
}

}  // namespace il
