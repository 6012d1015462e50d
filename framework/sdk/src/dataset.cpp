// Transitions: the in-memory training view of a dataset. The writer is dataset_writer.cpp, the
// reader dataset_reader.cpp.
#include "il/dataset.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstring>

#include "il/error.h"

namespace il {

namespace {

// The parts' arrays are large (the tutorial's demos: 944 MB of frames) and filled right after
// they are allocated. Backed by 4 KiB pages that is one page fault per 4 KiB, expensive in a VM
// (loading the demos took 15 s, 7 s with huge pages); so they are allocated empty, advised to use
// transparent huge pages (where the kernel allows them: "madvise" or "always"), and then filled.
void advise_huge_pages(void* p, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto a = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto b = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);  // advice only: errors are harmless
}

// Room for n elements, moving to a fresh buffer advised before it is written (geometric growth).
template <class T>
void make_room(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  std::vector<T> grown;
  grown.reserve(std::max(n, 2 * v.capacity()));
  advise_huge_pages(grown.data(), grown.capacity() * sizeof(T));
  grown.insert(grown.end(), v.begin(), v.end());
  v.swap(grown);
}

}  // namespace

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
    make_room(data_[i], space_.parts[i].box.bytes() * static_cast<std::size_t>(n));
  make_room(actions_, static_cast<std::size_t>(n * action_dim_));
}

void Transitions::add(const Observation& obs, std::span<const float> label) {
  if (static_cast<int64_t>(label.size()) != action_dim_)
    throw Error("transition label has " + std::to_string(label.size()) + " values, expected " +
                std::to_string(action_dim_));
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    int k = obs.index(parts_[i]);
    if (k < 0) throw Error("observation lacks part '" + parts_[i] + "'");
    const uint8_t* p = obs.bytes(k);
    make_room(data_[i], data_[i].size() + space_.parts[i].box.bytes());
    data_[i].insert(data_[i].end(), p, p + space_.parts[i].box.bytes());
  }
  make_room(actions_, actions_.size() + label.size());
  actions_.insert(actions_.end(), label.begin(), label.end());
  ++n_;
}

void Transitions::append(const Transitions& o) {
  if (o.parts_ != parts_ || o.action_dim_ != action_dim_)
    throw Error("cannot append transitions with other parts or actions");
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    make_room(data_[i], data_[i].size() + o.data_[i].size());
    data_[i].insert(data_[i].end(), o.data_[i].begin(), o.data_[i].end());
  }
  make_room(actions_, actions_.size() + o.actions_.size());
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
