// Dataset::load reads the file in a child process. libhdf5 (1.10.8 in Debian 12) crashes, asks
// for absurd allocations or loops on crafted files (docs/reliability.md, finding F3), and none of
// that can be detected before libhdf5 parses the file. The child hands the dataset back through an
// in-memory file in the plain binary form below (same machine, same build: no portability
// concerns), episode by episode as it reads them, so the file is parsed and decompressed once and
// the frames are copied once on each side. (The child used to build the whole dataset first: with
// its growing arrays that was ~2 GB of fresh memory for the tutorial's 944 MB of frames, and
// loading them took 3.6-6.5 s instead of 2.5-2.9 s on a 2-core VM.)
#include <fcntl.h>  // fallocate
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "dataset_source.h"
#include "il/dataset.h"
#include "il/error.h"
#include "isolate.h"

namespace il {

namespace {

// Buffered writes to the child's result file.
class Out {
 public:
  explicit Out(int fd) : fd_(fd) {}
  ~Out() = default;
  void bytes(const void* p, std::size_t n) {
    if (buf_.size() + n > kBuffer) flush();
    if (n >= kBuffer) {
      write_all(p, n);
      return;
    }
    const auto* c = static_cast<const char*>(p);
    buf_.insert(buf_.end(), c, c + n);
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  void str(const std::string& s) {
    pod<uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  void flush() {
    write_all(buf_.data(), buf_.size());
    buf_.clear();
  }

 private:
  static constexpr std::size_t kBuffer = 1 << 20;
  void write_all(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    while (n > 0) {
      const ssize_t w = ::write(fd_, c, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) throw Error(std::string("cannot hand the dataset to the runner: ") + std::strerror(errno));
      c += w, n -= static_cast<std::size_t>(w);
    }
  }
  int fd_;
  std::vector<char> buf_;
};

// Reads what Out wrote; every length is checked against what is left (the child is ours, but a
// short result must not be read past its end).
class In {
 public:
  In(const char* p, std::size_t n) : p_(p), end_(p + n) {}
  const char* bytes(std::size_t n) {
    if (n > static_cast<std::size_t>(end_ - p_)) throw Error("the dataset handed back by the child is incomplete");
    const char* at = p_;
    p_ += n;
    return at;
  }
  // n elements of `size` bytes each (the product checked before it is formed).
  const char* array(std::size_t n, std::size_t size) {
    if (size > 0 && n > static_cast<std::size_t>(end_ - p_) / size)
      throw Error("the dataset handed back by the child is incomplete");
    return bytes(n * size);
  }
  template <class T>
  T pod() {
    T v;
    std::memcpy(&v, bytes(sizeof v), sizeof v);
    return v;
  }
  std::string str() {
    const auto n = pod<uint64_t>();
    return std::string(bytes(n), n);
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = pod<uint64_t>();
    if (n > static_cast<std::size_t>(end_ - p_) / sizeof(T))
      throw Error("the dataset handed back by the child is incomplete");
    std::vector<T> v(n);
    const char* src = bytes(n * sizeof(T));
    if (n > 0) std::memcpy(v.data(), src, n * sizeof(T));  // an empty vector's data() may be null
    return v;
  }

 private:
  const char* p_;
  const char* end_;
};

void put(Out& o, const Box& b) {
  o.vec(b.shape);
  o.pod(static_cast<uint8_t>(b.dtype));
  o.vec(b.low);
  o.vec(b.high);
}
Box get_box(In& in) {
  Box b;
  b.shape = in.vec<int64_t>();
  b.dtype = static_cast<DType>(in.pod<uint8_t>());
  b.low = in.vec<float>();
  b.high = in.vec<float>();
  return b;
}
void put(Out& o, const ObservationSpace& s) {
  o.pod<uint64_t>(s.parts.size());
  for (const auto& p : s.parts) {
    o.str(p.name);
    put(o, p.box);
  }
}
ObservationSpace get_space(In& in) {
  ObservationSpace s;
  const auto n = in.pod<uint64_t>();
  for (uint64_t i = 0; i < n; ++i) {
    std::string name = in.str();
    s.parts.push_back({std::move(name), get_box(in)});
  }
  return s;
}
void put(Out& o, const std::vector<std::string>& v) {
  o.pod<uint64_t>(v.size());
  for (const auto& s : v) o.str(s);
}

// Stages of one run often read the same dataset: bc, the shift diagnostic and dagger all read the
// demos, 14-17 s each for the tutorial's 34 k frames (most of it inflating the gzip'ed images in
// the child). What the child handed back for the last dataset loaded stays in memory, and loading
// the same files with the same parts again copies the transitions out of it (the first load is
// then one copy, not two). The key holds each file's size, modification time and
// inode, so a rewritten file is read again. File times advance in kernel ticks (<= 10 ms), so a
// file changed in place within the tick it was read in could keep its key (git's "racy" entries):
// a dataset whose newest file is younger than two ticks when it is read is not kept. (The demos
// are read ~40 ms after collect wrote their metadata.)
constexpr std::size_t kMaxCachedBytes = std::size_t{4} << 30;  // larger datasets are not kept
constexpr double kSettled = 0.02;                              // seconds: two 10 ms ticks (HZ 100)

struct CacheKey {
  std::string key;          // "" when a file cannot be identified: then nothing is cached
  double newest_mtime = 0;  // Unix time of the newest file
};

void add_file(const std::filesystem::path& f, CacheKey& k, std::error_code& ec) {
  struct stat st {};
  if (::stat(f.c_str(), &st) != 0) {
    ec = std::error_code(errno, std::generic_category());
    return;
  }
  k.key += f.string() + " " + std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) + "." +
           std::to_string(st.st_mtim.tv_nsec) + " " + std::to_string(st.st_ino) + "\n";
  k.newest_mtime = std::max(k.newest_mtime, static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * st.st_mtim.tv_nsec);
}

CacheKey cache_key(const std::filesystem::path& path, const std::vector<std::string>& parts) {
  std::error_code ec;
  CacheKey k;
  const auto canon = std::filesystem::canonical(path, ec);
  if (ec) return {};
  if (std::filesystem::is_directory(canon, ec)) {
    std::vector<std::filesystem::path> files;
    for (auto it = std::filesystem::recursive_directory_iterator(canon, ec);
         !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
      if (it->is_regular_file(ec) && !it->is_symlink(ec)) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) add_file(f, k, ec);
  } else {
    add_file(canon, k, ec);
  }
  if (ec || k.key.empty()) return {};
  k.key += "parts:";
  for (const auto& p : parts) k.key += " " + p;
  return k;
}

double unix_now() {
  timespec t{};
  ::clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// What the child handed back: its in-memory file, mapped.
struct Handed {
  void* map = nullptr;
  std::size_t size = 0;
  int fd = -1;
  Handed() = default;
  Handed(const Handed&) = delete;
  Handed& operator=(const Handed&) = delete;
  ~Handed() {
    if (map) ::munmap(map, size);
    if (fd >= 0) ::close(fd);
  }
};

struct LastLoaded {
  std::mutex m;
  std::string key;
  std::shared_ptr<const Handed> file;  // the child's result, parsed again for each later load
};
LastLoaded& last_loaded() {
  static LastLoaded l;
  return l;
}

}  // namespace

Dataset Dataset::load(const std::filesystem::path& path, const std::vector<std::string>& parts) {
  const double read_at = unix_now();
  const CacheKey k = cache_key(path, parts);
  LastLoaded& cache = last_loaded();
  auto read = [&]() -> std::shared_ptr<Handed> {
    // Generous for any real file (gzip inflates well over 100 MB/s); what stops libhdf5's loops.
    // A Minari dataset is a folder: its bytes are those of the regular files in it (a few), not
    // following symlinks (the reader checks what it opens).
    std::uintmax_t bytes = 0;
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      for (auto it = std::filesystem::recursive_directory_iterator(path, ec);
           !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
        if (it->is_regular_file(ec) && !it->is_symlink(ec)) bytes += it->file_size(ec);
    } else {
      bytes = std::filesystem::file_size(path, ec);
      if (ec) bytes = 0;
    }
    const unsigned cpu_seconds =
        60 + static_cast<unsigned>(std::min<std::uintmax_t>(bytes >> 22, std::uintmax_t{1} << 20));
    const int fd =
        detail::run_isolated_with_result(path.string(), "libhdf5 reading the dataset", cpu_seconds, [&](int out_fd) {
          // Streamed episode by episode as read (no copy of the whole dataset in the child).
          detail::DatasetSource src(path, parts);
          Out o(out_fd);
          put(o, src.space());
          o.pod<uint8_t>(src.actions().discrete);
          put(o, src.actions().box);
          o.pod(src.actions().n);
          const DatasetMeta& meta = src.meta();
          o.str(meta.env);
          o.str(meta.source);
          o.pod(static_cast<uint8_t>(meta.layout));
          o.str(meta.dataset_id);
          o.str(meta.algorithm);
          put(o, src.parts());
          const int64_t dim = src.actions().dim();
          o.pod(dim);
          detail::for_each_episode(src, [&](const detail::StoredEpisode& ep, const DatasetEpisode& e) {
            o.pod<uint8_t>(1);
            o.pod(e.seed), o.pod(e.length), o.pod(e.ret);
            o.pod<uint8_t>(e.terminated), o.pod<uint8_t>(e.truncated);
            const auto rows = static_cast<std::size_t>(e.length);
            for (std::size_t i = 0; i < src.parts().size(); ++i)
              o.bytes(ep.obs[i].data(), src.space().at(src.parts()[i]).box.bytes() * rows);
            const std::vector<float>& labels = ep.labels.empty() ? ep.actions : ep.labels;
            o.bytes(labels.data(), sizeof(float) * static_cast<std::size_t>(dim) * rows);
          });
          o.pod<uint8_t>(0);  // the end
          o.flush();
        });
    auto h = std::make_shared<Handed>();
    h->fd = fd;
    struct stat st {};
    if (::fstat(fd, &st) != 0 || st.st_size <= 0)
      throw Error(path.string() + ": the child that read the dataset handed nothing back");
    h->size = static_cast<std::size_t>(st.st_size);
    void* map = ::mmap(nullptr, h->size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (map == MAP_FAILED) throw Error(path.string() + ": cannot map the dataset handed back: " + std::strerror(errno));
    h->map = map;
    return h;
  };
  // The transitions, copied out of the child's file. With `release`, the file's pages are freed as
  // their rows are copied (32 MB at a time), so that reading a dataset the cache does not keep
  // needs its memory about once, not twice. (Errors of fallocate change nothing.)
  auto parse = [&](const Handed& h, bool release) -> Dataset {
    const void* map = h.map;
    const std::size_t size = h.size;
    const int fd = h.fd;
    std::size_t freed = 0;
    auto release_before = [&](const char* p) {
      if (!release) return;
      constexpr std::size_t kPage = 4096, kStep = std::size_t{32} << 20;
      const auto upto = static_cast<std::size_t>(p - static_cast<const char*>(map)) / kPage * kPage;
      if (upto < freed + kStep) return;
      ::fallocate(fd, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, static_cast<off_t>(freed),
                  static_cast<off_t>(upto - freed));
      freed = upto;
    };
    try {
      In in(static_cast<const char*>(map), size);
      Dataset d;
      d.obs_ = get_space(in);
      d.act_.discrete = in.pod<uint8_t>() != 0;
      d.act_.box = get_box(in);
      d.act_.n = in.pod<int64_t>();
      d.meta_.env = in.str();
      d.meta_.source = in.str();
      d.meta_.layout = static_cast<DatasetLayout>(in.pod<uint8_t>());
      d.meta_.dataset_id = in.str();
      d.meta_.algorithm = in.str();
      std::vector<std::string> names;
      for (auto n = in.pod<uint64_t>(); n > 0; --n) names.push_back(in.str());
      const auto dim = in.pod<int64_t>();
      // The episodes: where each one's rows are, then (their total known) the rows copied once.
      struct Stored {
        std::vector<const char*> parts;
        const char* labels;
      };
      std::vector<Stored> stored;
      std::vector<std::size_t> row_bytes;
      for (const auto& name : names) row_bytes.push_back(d.obs_.at(name).box.bytes());
      const auto label_bytes = sizeof(float) * static_cast<std::size_t>(dim);
      int64_t rows = 0;
      while (in.pod<uint8_t>() != 0) {
        DatasetEpisode e;
        e.seed = in.pod<int64_t>(), e.length = in.pod<int64_t>(), e.ret = in.pod<double>();
        e.terminated = in.pod<uint8_t>() != 0, e.truncated = in.pod<uint8_t>() != 0;
        if (e.length < 0) throw Error("the dataset handed back by the child is incomplete");
        const auto n = static_cast<std::size_t>(e.length);
        Stored s;
        for (std::size_t b : row_bytes) s.parts.push_back(in.array(n, b));
        s.labels = in.array(n, label_bytes);
        stored.push_back(std::move(s));
        d.rows_.emplace_back(rows, rows + e.length);
        d.meta_.seeds.push_back(e.seed);
        d.episodes_.push_back(e);
        rows += e.length;
      }
      d.transitions_ = Transitions(d.obs_, names, dim);
      d.transitions_.reserve(rows);
      ObservationBatch one(d.obs_, 1);
      Observation view = one.at(0);
      for (std::size_t k = 0; k < stored.size(); ++k) {
        detail::append_rows(d.transitions_, view, names, stored[k].parts, row_bytes, stored[k].labels, dim,
                            d.episodes_[k].length);
        release_before(stored[k].labels + static_cast<std::size_t>(d.episodes_[k].length) * label_bytes);
      }
      return d;
    } catch (const Error& e) {
      throw Error(path.string() + ": " + e.what());
    }
  };
  if (!k.key.empty()) {
    std::shared_ptr<const Handed> kept;
    {
      std::lock_guard lock(cache.m);
      if (cache.file && cache.key == k.key) kept = cache.file;
    }
    if (kept) return parse(*kept, false);
  }
  std::shared_ptr<Handed> h = read();
  if (k.key.empty() || read_at - k.newest_mtime <= kSettled || h->size > kMaxCachedBytes) return parse(*h, true);
  Dataset d = parse(*h, false);
  std::lock_guard lock(cache.m);
  cache.key = k.key;
  cache.file = std::move(h);
  return d;
}

}  // namespace il
