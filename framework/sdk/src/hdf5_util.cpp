#include "hdf5_util.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>

#include "il/error.h"
#include "il/threadpool.h"

namespace il::h5 {

void quiet() {
  static bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw Error(what);
  return id;
}

H5 bool_type(hid_t base) {
  H5 t(H5Tenum_create(base), H5Tclose);
  uint8_t f = 0, tr = 1;
  int8_t fs = 0, ts = 1;
  const bool sign = H5Tget_sign(base) == H5T_SGN_2;
  H5Tenum_insert(t, "FALSE", sign ? static_cast<void*>(&fs) : static_cast<void*>(&f));
  H5Tenum_insert(t, "TRUE", sign ? static_cast<void*>(&ts) : static_cast<void*>(&tr));
  return t;
}

std::string shape_str(const std::vector<hsize_t>& d) {
  std::string s = "(";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
  return s + (d.size() == 1 ? ",)" : ")");
}

// --- writing -------------------------------------------------------------------------------------

H5 create_group(hid_t loc, const char* name, const std::string& where) {
  return H5(
      check(H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), where + ": cannot create group " + name),
      H5Gclose);
}

namespace {
void write_attr(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, hid_t space, const void* value) {
  H5 attr(check(H5Acreate2(obj, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                std::string("cannot create attribute ") + name),
          H5Aclose);
  if (H5Awrite(attr, mem_type, value) < 0) throw Error(std::string("cannot write attribute ") + name);
}
}  // namespace

void write_string_attr(hid_t obj, const char* name, const std::string& value) {
  H5 type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  H5 space(H5Screate(H5S_SCALAR), H5Sclose);
  const char* p = value.c_str();
  write_attr(obj, name, type, type, space, &p);
}

void write_int_attr(hid_t obj, const char* name, int64_t value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, space, &value);
}

void write_double_attr(hid_t obj, const char* name, double value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space, &value);
}

void write_uint8_attr(hid_t obj, const char* name, uint8_t value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(obj, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, space, &value);
}

void write_int_array_attr(hid_t obj, const char* name, const std::vector<int64_t>& v) {
  hsize_t n = v.size();
  H5 space(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL), H5Sclose);
  H5 attr(check(H5Acreate2(obj, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT),
                std::string("cannot create attribute ") + name),
          H5Aclose);
  if (n && H5Awrite(attr, H5T_NATIVE_INT64, v.data()) < 0) throw Error(std::string("cannot write attribute ") + name);
}

namespace {
// A byte dataset's chunks deflated here, on the OpenMP team, and stored as they are
// (H5Dwrite_chunk): libhdf5 deflates one chunk after another on the calling thread, while the
// rollout's other thread waits (collecting the tutorial's demos: zlib was 14 % of the CPU time).
// Each chunk is what the dataset's filters make of it: shuffle leaves 1-byte elements as they
// are, deflate is zlib at the same level, and the last chunk is padded with the fill value 0.
void write_byte_chunks(hid_t ds, const std::vector<hsize_t>& dims, hsize_t chunk_rows, int level, const uint8_t* data,
                       const std::string& name) {
  std::size_t row = 1;
  for (std::size_t i = 1; i < dims.size(); ++i) row *= static_cast<std::size_t>(dims[i]);
  const std::size_t chunk_bytes = static_cast<std::size_t>(chunk_rows) * row;
  const auto n = static_cast<int64_t>((dims[0] + chunk_rows - 1) / chunk_rows);
  std::vector<std::vector<uint8_t>> out(static_cast<std::size_t>(n));
  std::vector<int> status(static_cast<std::size_t>(n), Z_OK);
#pragma omp parallel for num_threads(std::max(1, compute_threads())) schedule(dynamic, 1) if (n > 1)
  for (int64_t k = 0; k < n; ++k) {
    try {
      const auto first = static_cast<std::size_t>(k) * static_cast<std::size_t>(chunk_rows);
      const std::size_t rows = std::min<std::size_t>(chunk_rows, static_cast<std::size_t>(dims[0]) - first);
      const uint8_t* src = data + first * row;
      std::vector<uint8_t> padded;
      if (rows < chunk_rows) {
        padded.assign(chunk_bytes, 0);
        std::memcpy(padded.data(), src, rows * row);
        src = padded.data();
      }
      auto& o = out[static_cast<std::size_t>(k)];
      uLongf len = compressBound(static_cast<uLong>(chunk_bytes));
      o.resize(len);
      status[static_cast<std::size_t>(k)] = compress2(o.data(), &len, src, static_cast<uLong>(chunk_bytes), level);
      o.resize(len);
    } catch (...) {  // out of memory: reported below, not thrown out of the parallel region
      status[static_cast<std::size_t>(k)] = Z_MEM_ERROR;
    }
  }
  std::vector<hsize_t> offset(dims.size(), 0);
  for (int64_t k = 0; k < n; ++k) {
    const auto& o = out[static_cast<std::size_t>(k)];
    if (status[static_cast<std::size_t>(k)] != Z_OK)
      throw Error("cannot compress dataset " + name + " (zlib error " +
                  std::to_string(status[static_cast<std::size_t>(k)]) + ")");
    offset[0] = static_cast<hsize_t>(k) * chunk_rows;
    if (H5Dwrite_chunk(ds, H5P_DEFAULT, 0, offset.data(), o.size(), o.data()) < 0)
      throw Error("cannot write dataset " + name);
  }
}
}  // namespace

void write_dataset(hid_t loc, const char* name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
                   const void* data, bool compress) {
  H5 space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  H5 dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  constexpr int kLevel = 1;
  std::vector<hsize_t> chunk = dims;
  if (compress && dims[0] > 0) {
    chunk[0] = std::min<hsize_t>(dims[0], 16);  // 16 frames of 96x96x3: ~440 KB chunks
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, kLevel);
  }
  H5 ds(check(H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
              std::string("cannot create dataset ") + name),
        H5Dclose);
  if (dims[0] == 0) return;
  if (compress && H5Tget_size(file_type) == 1 && H5Tequal(mem_type, file_type) > 0) {
    write_byte_chunks(ds, dims, chunk[0], kLevel, static_cast<const uint8_t*>(data), name);
    return;
  }
  if (H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw Error(std::string("cannot write dataset ") + name);
}

// --- reading -------------------------------------------------------------------------------------

namespace {
// An attribute holding exactly one value: a crafted array attribute would otherwise make H5Aread
// write past the scalar it is given.
H5 open_scalar_attr(const Reader& r, hid_t obj, const char* name, const std::string& where) {
  if (H5Aexists(obj, name) <= 0) throw Error(r.file + ": " + where + "missing attribute '" + name + "'");
  H5 attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (attr < 0) throw Error(r.file + ": " + where + "cannot open attribute '" + name + "'");
  H5 space(H5Aget_space(attr), H5Sclose);
  if (space < 0 || H5Sget_simple_extent_npoints(space) != 1)
    throw Error(r.file + ": " + where + "attribute '" + name + "' is not a single value");
  return attr;
}
}  // namespace

std::string Reader::string_attr(hid_t obj, const char* name, const std::string& where) const {
  H5 attr = open_scalar_attr(*this, obj, name, where);
  H5 type(H5Aget_type(attr), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) <= 0)
    throw Error(file + ": " + where + "attribute '" + name + "' is not a variable-length string");
  H5 mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem, H5T_VARIABLE);
  H5Tset_cset(mem, H5T_CSET_UTF8);
  char* p = nullptr;
  if (H5Aread(attr, mem, &p) < 0 || !p) throw Error(file + ": " + where + "cannot read attribute '" + name + "'");
  std::string s(p);
  H5free_memory(p);
  return s;
}

void Reader::read_scalar_attr(hid_t obj, const char* name, hid_t type, void* out, std::size_t size,
                              const std::string& where) const {
  H5 attr = open_scalar_attr(*this, obj, name, where);
  H5 ftype(H5Aget_type(attr), H5Tclose);
  const auto cls = H5Tget_class(ftype);
  if ((cls != H5T_INTEGER && cls != H5T_FLOAT) || H5Tget_size(type) != size)
    throw Error(file + ": " + where + "attribute '" + name + "' is not a number");
  if (H5Aread(attr, type, out) < 0) throw Error(file + ": " + where + "cannot read attribute '" + name + "'");
}

int64_t Reader::seed_attr(hid_t obj, const char* name, const std::string& where) const {
  H5 attr = open_scalar_attr(*this, obj, name, where);
  H5 ftype(H5Aget_type(attr), H5Tclose);
  if (H5Tget_class(ftype) == H5T_INTEGER && H5Tget_sign(ftype) == H5T_SGN_NONE) {
    const auto u = scalar_attr<uint64_t>(obj, name, H5T_NATIVE_UINT64, where);
    return static_cast<int64_t>(u);  // the same 64 bits
  }
  return scalar_attr<int64_t>(obj, name, H5T_NATIVE_INT64, where);
}

std::vector<int64_t> Reader::int_array_attr(hid_t obj, const char* name, const std::string& where) const {
  if (H5Aexists(obj, name) <= 0) throw Error(file + ": " + where + "missing attribute '" + name + "'");
  H5 attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  H5 space(H5Aget_space(attr), H5Sclose);
  H5 ftype(H5Aget_type(attr), H5Tclose);
  if (attr < 0 || space < 0 || H5Tget_class(ftype) != H5T_INTEGER)
    throw Error(file + ": " + where + "attribute '" + name + "' is not a list of integers");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0 || n > (hssize_t{1} << 24)) throw Error(file + ": " + where + "attribute '" + name + "' is too large");
  std::vector<int64_t> v(static_cast<std::size_t>(n));
  if (n > 0 && H5Aread(attr, H5T_NATIVE_INT64, v.data()) < 0)
    throw Error(file + ": " + where + "cannot read attribute '" + name + "'");
  return v;
}

bool Reader::is_group(hid_t loc, const char* name) const {
  if (!has_link(loc, name)) return false;
  H5O_info_t info;
  if (H5Oget_info_by_name(loc, name, &info, H5P_DEFAULT) < 0) return false;
  return info.type == H5O_TYPE_GROUP;
}

H5 Reader::open_group(hid_t loc, const char* name, const std::string& where) const {
  if (!is_group(loc, name)) throw Error(file + ": " + where + "missing group '" + name + "'");
  H5 g(H5Gopen2(loc, name, H5P_DEFAULT), H5Gclose);
  if (g < 0) throw Error(file + ": " + where + "cannot open group '" + name + "'");
  return g;
}

std::vector<hsize_t> Reader::extent(hid_t loc, const char* name, bool* vlen) const {
  if (vlen) *vlen = false;
  if (!has_link(loc, name) || is_group(loc, name)) return {};
  H5 ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
  if (ds < 0) return {};
  H5 space(H5Dget_space(ds), H5Sclose);
  H5 type(H5Dget_type(ds), H5Tclose);
  if (vlen) *vlen = H5Tget_class(type) == H5T_VLEN;
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> got(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, got.data(), nullptr);
  return got;
}

H5 Reader::open_checked(hid_t loc, const char* name, hid_t mem_type, const std::vector<hsize_t>& dims,
                        std::size_t elem_bytes, const std::string& where, bool optional, std::size_t& bytes_out) const {
  if (!has_link(loc, name)) {
    if (optional) return H5();
    throw Error(file + ": " + where + "missing dataset '" + name + "'");
  }
  if (is_group(loc, name)) throw Error(file + ": " + where + "'" + name + "' is a group, expected a dataset");
  H5 ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw Error(file + ": " + where + "cannot open dataset '" + name + "'");
  H5 space(H5Dget_space(ds), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> got(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, got.data(), nullptr);
  if (got != dims)
    throw Error(file + ": " + where + "dataset '" + name + "' has shape " + shape_str(got) + ", expected " +
                shape_str(dims));
  H5 ftype(H5Dget_type(ds), H5Tclose);
  const auto cls = H5Tget_class(ftype);
  const bool flags = H5Tequal(mem_type, H5T_NATIVE_UINT8) > 0;
  if (cls != H5T_INTEGER && cls != H5T_FLOAT && !(cls == H5T_ENUM && flags))
    throw Error(file + ": " + where + "dataset '" + name + "' does not hold numbers");
  if (H5Tget_size(mem_type) != elem_bytes) throw Error(file + ": internal: element size mismatch");
  unsigned __int128 bytes = elem_bytes;
  for (auto d : dims) bytes = std::min<unsigned __int128>(bytes * d, static_cast<unsigned __int128>(1) << 80);
  const unsigned __int128 stored = H5Dget_storage_size(ds);
  if (bytes > 0 && (bytes > (std::size_t{1} << 40) || stored * 4096 + 4096 < bytes))
    throw Error(file + ": " + where + "dataset '" + name + "' of shape " + shape_str(dims) + " holds only " +
                std::to_string(static_cast<uint64_t>(stored)) + " bytes (truncated or corrupt file?)");
  bytes_out = static_cast<std::size_t>(bytes);
  return ds;
}

namespace {
// Byte datasets stored as write_byte_chunks stores them (chunks of whole rows, shuffle and/or
// deflate only): the chunks are read raw and inflated on `threads` threads, as they were deflated.
// libhdf5 inflates one chunk after another on the calling thread, and that was ~40 % of loading
// the tutorial's demos. false, having written nothing that matters, whenever the dataset is stored
// any other way or a chunk does not inflate to exactly its size: the caller reads it with H5Dread,
// which reports what is wrong with it.
bool read_byte_chunks(hid_t ds, const std::vector<hsize_t>& dims, uint8_t* out, int threads) {
  H5 dcpl(H5Dget_create_plist(ds), H5Pclose);
  if (dcpl < 0 || H5Pget_layout(dcpl) != H5D_CHUNKED) return false;
  const int rank = static_cast<int>(dims.size());
  std::vector<hsize_t> chunk(dims.size());
  if (H5Pget_chunk(dcpl, rank, chunk.data()) != rank || chunk[0] == 0) return false;
  std::size_t row = 1;
  for (int i = 1; i < rank; ++i) {
    if (chunk[static_cast<std::size_t>(i)] != dims[static_cast<std::size_t>(i)]) return false;
    row *= static_cast<std::size_t>(dims[static_cast<std::size_t>(i)]);
  }
  const int nf = H5Pget_nfilters(dcpl);
  bool deflate = false;
  for (int f = 0; f < nf; ++f) {
    unsigned flags = 0, conf = 0;
    std::size_t nv = 0;
    const H5Z_filter_t id = H5Pget_filter2(dcpl, static_cast<unsigned>(f), &flags, &nv, nullptr, 0, nullptr, &conf);
    if (id == H5Z_FILTER_DEFLATE && !deflate && f == nf - 1) {
      deflate = true;
    } else if (id != H5Z_FILTER_SHUFFLE) {  // shuffling 1-byte elements leaves them as they are
      return false;
    }
  }
  if (!deflate) return false;
  const std::size_t chunk_rows = static_cast<std::size_t>(chunk[0]), total = static_cast<std::size_t>(dims[0]);
  const std::size_t chunk_bytes = chunk_rows * row;
  if (chunk_bytes == 0 || chunk_bytes > (std::size_t{1} << 30)) return false;
  const std::size_t n = (total + chunk_rows - 1) / chunk_rows;
  // A deflate stream of this much data is at most compressBound of it; a larger one is not ours.
  const hsize_t max_raw = compressBound(static_cast<uLong>(chunk_bytes)) + 64;
  constexpr std::size_t kBatch = 64;  // raw chunks held at a time (~30 MB of the tutorial's frames)
  std::vector<std::vector<uint8_t>> raw(std::min(n, kBatch));
  std::vector<uint8_t> ok(raw.size());
  ThreadPool pool(n > 1 ? threads : 1);
  std::vector<hsize_t> offset(dims.size(), 0);
  for (std::size_t first = 0; first < n; first += kBatch) {
    const std::size_t m = std::min(kBatch, n - first);
    for (std::size_t k = 0; k < m; ++k) {  // libhdf5 is not thread-safe: its reads stay here
      offset[0] = static_cast<hsize_t>((first + k) * chunk_rows);
      hsize_t size = 0;
      uint32_t mask = 0;
      if (H5Dget_chunk_storage_size(ds, offset.data(), &size) < 0 || size == 0 || size > max_raw) return false;
      raw[k].resize(static_cast<std::size_t>(size));
      if (H5Dread_chunk(ds, H5P_DEFAULT, offset.data(), &mask, raw[k].data()) < 0 || mask != 0) return false;
    }
    pool.parallel_for(static_cast<int64_t>(m), [&](int64_t i) {
      const auto k = static_cast<std::size_t>(i);
      const std::size_t c = first + k, rows = std::min(chunk_rows, total - c * chunk_rows);
      uint8_t* dst = out + c * chunk_rows * row;
      uLongf len = static_cast<uLongf>(chunk_bytes);
      int z = Z_OK;
      if (rows == chunk_rows) {
        z = uncompress(dst, &len, raw[k].data(), static_cast<uLong>(raw[k].size()));
      } else {  // the last chunk is padded to its full size in the file
        std::vector<uint8_t> whole(chunk_bytes);
        z = uncompress(whole.data(), &len, raw[k].data(), static_cast<uLong>(raw[k].size()));
        if (z == Z_OK) std::memcpy(dst, whole.data(), rows * row);
      }
      ok[k] = z == Z_OK && len == chunk_bytes;
    });
    for (std::size_t k = 0; k < m; ++k)
      if (!ok[k]) return false;
  }
  return true;
}
}  // namespace

void Reader::read_into(hid_t ds, const char* name, hid_t mem_type, const std::vector<hsize_t>& dims, void* out,
                       const std::string& where) const {
  if (dims.empty() || dims[0] == 0) return;
  H5 ftype(H5Dget_type(ds), H5Tclose);
  if (H5Tget_class(ftype) == H5T_INTEGER && H5Tget_size(ftype) == 1 && H5Tequal(mem_type, ftype) > 0 &&
      read_byte_chunks(ds, dims, static_cast<uint8_t*>(out), compute_threads()))
    return;
  H5 mem;
  hid_t m = mem_type;
  if (H5Tget_class(ftype) == H5T_ENUM) {  // h5py booleans: converted by member name
    mem = bool_type(H5T_NATIVE_UINT8);
    m = mem;
  }
  if (H5Dread(ds, m, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    throw Error(file + ": " + where + "cannot read dataset '" + name + "' (truncated or corrupt file?)");
}

}  // namespace il::h5
