// Internal HDF5 helpers shared by the dataset writer and reader (not part of the plugin API):
// an owning handle, attribute and dataset writers, and a checked reader that refuses a shape or a
// stored size that does not fit before anything is allocated.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace il::h5 {

// Owns an HDF5 identifier and closes it with the matching function.
struct H5 {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H5() = default;
  H5(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
  H5(H5&& o) noexcept : id(o.id), close(o.close) { o.id = -1; }
  H5& operator=(H5&& o) noexcept {
    reset();
    id = o.id, close = o.close, o.id = -1;
    return *this;
  }
  ~H5() { reset(); }
  void reset() {
    if (id >= 0 && close) close(id);
    id = -1;
  }
  operator hid_t() const { return id; }
};

// HDF5 prints its own error stack to stderr by default; we report our own messages instead.
void quiet();
hid_t check(hid_t id, const std::string& what);

// h5py's boolean type (what numpy bool arrays become): an int8 enum FALSE = 0, TRUE = 1. `base`
// is the integer type of the members (the file type is int8; memory reads use uint8).
H5 bool_type(hid_t base);

// Writing.
H5 create_group(hid_t loc, const char* name, const std::string& where);
void write_string_attr(hid_t obj, const char* name, const std::string& value);
void write_int_attr(hid_t obj, const char* name, int64_t value);
void write_double_attr(hid_t obj, const char* name, double value);
void write_uint8_attr(hid_t obj, const char* name, uint8_t value);
void write_int_array_attr(hid_t obj, const char* name, const std::vector<int64_t>& v);
// dims[0] rows; `compress`: chunks of 16 rows, shuffle + gzip level 1 (pixels).
void write_dataset(hid_t loc, const char* name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
                   const void* data, bool compress);

// Reading. Every error names the file, `where` (e.g. "episode_3: ") and the key.
struct Reader {
  std::string file;
  bool has_attr(hid_t obj, const char* name) const { return H5Aexists(obj, name) > 0; }
  std::string string_attr(hid_t obj, const char* name, const std::string& where) const;
  // A scalar numeric attribute converted to `type` (int64, uint64, double or uint8 in memory).
  template <class T>
  T scalar_attr(hid_t obj, const char* name, hid_t type, const std::string& where) const {
    T v{};
    read_scalar_attr(obj, name, type, &v, sizeof v, where);
    return v;
  }
  // An integer seed that h5py may have stored as uint64 (Minari draws 64-bit seeds).
  int64_t seed_attr(hid_t obj, const char* name, const std::string& where) const;
  std::vector<int64_t> int_array_attr(hid_t obj, const char* name, const std::string& where) const;
  bool has_link(hid_t loc, const char* name) const { return H5Lexists(loc, name, H5P_DEFAULT) > 0; }
  bool is_group(hid_t loc, const char* name) const;
  H5 open_group(hid_t loc, const char* name, const std::string& where) const;
  // Reads dataset `name` into `out` (resized) after checking that its shape is `dims` and that the
  // file stores enough bytes for it (a crafted header may declare any extent; even gzip stores
  // more than 1/4096 of the data). `mem_type` is the element type in memory (HDF5 converts
  // between numeric types); boolean enums are read into uint8. Returns false only if optional and
  // absent.
  template <class T>
  bool read(hid_t loc, const char* name, hid_t mem_type, const std::vector<hsize_t>& dims, std::vector<T>& out,
            const std::string& where, std::size_t elem_bytes = sizeof(T), bool optional = false) const {
    std::size_t n = 0;
    H5 ds = open_checked(loc, name, mem_type, dims, elem_bytes, where, optional, n);
    if (ds < 0) return false;
    out.resize(n / sizeof(T));
    read_into(ds, name, mem_type, dims, out.data(), where);
    return true;
  }
  // The rank and extent of a dataset, and whether its elements are variable-length (empty dims
  // when absent).
  std::vector<hsize_t> extent(hid_t loc, const char* name, bool* vlen = nullptr) const;

 private:
  void read_scalar_attr(hid_t obj, const char* name, hid_t type, void* out, std::size_t size,
                        const std::string& where) const;
  H5 open_checked(hid_t loc, const char* name, hid_t mem_type, const std::vector<hsize_t>& dims, std::size_t elem_bytes,
                  const std::string& where, bool optional, std::size_t& bytes) const;
  void read_into(hid_t ds, const char* name, hid_t mem_type, const std::vector<hsize_t>& dims, void* out,
                 const std::string& where) const;
};

std::string shape_str(const std::vector<hsize_t>& d);

}  // namespace il::h5
