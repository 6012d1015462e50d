// Observation storage. An ObservationBatch owns one contiguous buffer per part for N copies
// ([N, *shape], row-major); environments write straight into their slot (Observation is a view),
// so stepping allocates nothing and a batch hands policies [N, ...] arrays as they are.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "il/spaces.h"

namespace il {

// A view of one observation (one slot of a batch): the parts' data pointers.
class Observation {
 public:
  Observation() = default;
  Observation(const ObservationSpace* space, std::vector<uint8_t*> parts) : space_(space), parts_(std::move(parts)) {}

  const ObservationSpace& space() const { return *space_; }
  // Index of a part in space().parts, or -1.
  int index(const std::string& name) const;
  uint8_t* bytes(int part) const { return parts_[part]; }
  template <class T>
  std::span<T> part(int i) const {
    return {reinterpret_cast<T*>(parts_[i]), static_cast<std::size_t>(space_->parts[i].box.numel())};
  }
  template <class T>
  std::span<T> part(const std::string& name) const {
    return part<T>(checked_index(name));
  }

 private:
  int checked_index(const std::string& name) const;
  const ObservationSpace* space_ = nullptr;
  std::vector<uint8_t*> parts_;
};

class ObservationBatch {
 public:
  ObservationBatch() = default;
  ObservationBatch(ObservationSpace space, int64_t n);

  int64_t size() const { return n_; }
  const ObservationSpace& space() const { return space_; }
  Observation at(int64_t i);
  // All N copies of one part: [N, *shape] contiguous.
  uint8_t* part_data(int part) { return data_[part].data(); }
  const uint8_t* part_data(int part) const { return data_[part].data(); }
  int index(const std::string& name) const;
  template <class T>
  const T* part(const std::string& name) const {
    return reinterpret_cast<const T*>(data_[checked_index(name)].data());
  }
  template <class T>
  T* part(const std::string& name) {
    return reinterpret_cast<T*>(data_[checked_index(name)].data());
  }
  // Copies slot `from` of `src` (same space) into slot `to`.
  void copy_slot(int64_t to, const ObservationBatch& src, int64_t from);

 private:
  int checked_index(const std::string& name) const;
  ObservationSpace space_;
  int64_t n_ = 0;
  std::vector<std::vector<uint8_t>> data_;
};

}  // namespace il
