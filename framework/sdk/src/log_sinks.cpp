#include "log_sinks.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <optional>

#include "il/error.h"
#include "il/files.h"
#include "sysinfo.h"

namespace il::detail {

namespace {

// One write(2) per record on an O_APPEND descriptor, as metrics.jsonl.
void write_all(int fd, std::string_view data, const fs::path& path) {
  while (!data.empty()) {
    ssize_t w = ::write(fd, data.data(), data.size());
    if (w < 0) {
      if (errno == EINTR) continue;
      throw Error(path.string() + ": write failed: " + std::strerror(errno));
    }
    data.remove_prefix(static_cast<std::size_t>(w));
  }
}

// Python's str(float) spelling for the special values, so csv/pandas readers parse them.
std::string number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that round-trips
  return std::string(buf, r.ptr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The fields of one CSV line (RFC 4180 quoting).
std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        out.back() += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

std::string header(const std::vector<std::string>& columns) {
  std::string h;
  for (const auto& c : columns) h += (h.empty() ? "" : ",") + csv_field(c);
  return h + "\n";
}

// --- protobuf wire format, just what Event needs -------------------------------------------------

void varint(std::string& out, uint64_t v) {
  while (v >= 0x80) out += static_cast<char>((v & 0x7f) | 0x80), v >>= 7;
  out += static_cast<char>(v);
}
void key(std::string& out, int field, int wire_type) { varint(out, static_cast<uint64_t>(field << 3 | wire_type)); }
void fixed(std::string& out, uint64_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) out += static_cast<char>((bits >> (8 * i)) & 0xff);  // little-endian
}
void field_double(std::string& out, int field, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  key(out, field, 1);
  fixed(out, bits, 8);
}
void field_float(std::string& out, int field, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  key(out, field, 5);
  fixed(out, bits, 4);
}
void field_bytes(std::string& out, int field, std::string_view v) {
  key(out, field, 2);
  varint(out, v.size());
  out.append(v);
}

// Field numbers of tensorboard/compat/proto/event.proto and summary.proto.
constexpr int kEventWallTime = 1, kEventStep = 2, kEventFileVersion = 3, kEventSummary = 5;
constexpr int kSummaryValue = 1, kValueTag = 1, kValueSimpleValue = 2;

}  // namespace

int open_append(const fs::path& path, int extra_flags) {
  // O_NONBLOCK: a FIFO put in the file's place never blocks; O_NOFOLLOW: a symlink cannot lead the
  // appends outside the run directory. Only a regular file is written to.
  const auto refuse = [&](std::string kind) {
    if (kind.empty()) kind = "a symlink";
    throw Error(path.string() + ": cannot append: it is " + kind + ", not a regular file");
  };
  const int fd =
      ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | O_NONBLOCK | O_NOFOLLOW | extra_flags, 0644);
  if (fd < 0) {
    if (errno == ELOOP) refuse(special_file_kind(path));  // a symlink: say to what
    if (errno == EISDIR) refuse("a directory");
    if (errno == ENXIO) refuse(special_file_kind(path));  // a FIFO without a reader
    return fd;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    refuse(special_file_kind(path));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

const std::vector<std::string>& log_sink_names() {
  static const std::vector<std::string> names = {"jsonl", "csv", "tensorboard"};
  return names;
}

std::unique_ptr<LogSink> make_log_sink(const std::string& name, const fs::path& run_dir) {
  if (name == "csv") return std::make_unique<CsvSink>(run_dir);
  if (name == "tensorboard") return std::make_unique<TensorBoardSink>(run_dir);
  if (name == "jsonl") return nullptr;
  throw Error("unknown log sink '" + name + "'");
}

// --- CSV ----------------------------------------------------------------------------------------

CsvSink::~CsvSink() {
  for (auto& [stage, f] : files_)
    if (f.fd >= 0) ::close(f.fd);
}

CsvSink::File& CsvSink::open(const std::string& stage) {
  auto it = files_.find(stage);
  if (it != files_.end()) return it->second;
  File f;
  f.path = run_dir_ / stage / "progress.csv";
  fs::create_directories(f.path.parent_path());
  f.columns = {"step", "time"};
  // A resumed stage continues its file, as metrics.jsonl keeps the earlier attempt's records.
  if (fs::is_regular_file(f.path)) {
    std::string text = read_file(f.path, kMaxMetricsBytes);
    if (auto nl = text.find('\n'); nl != std::string::npos) {
      f.columns = csv_split(text.substr(0, nl));
      if (text.back() != '\n')  // a row cut short by a crash
        write_file_atomic(f.path, text.substr(0, text.rfind('\n') + 1));
    } else {
      write_file_atomic(f.path, header(f.columns));
    }
  } else {
    write_file_atomic(f.path, header(f.columns));
  }
  f.fd = open_append(f.path);
  if (f.fd < 0) throw Error(f.path.string() + ": cannot open for appending: " + std::strerror(errno));
  return files_.emplace(stage, std::move(f)).first->second;
}

// A new key: the header grows, so the file is rewritten (atomically) with every earlier row
// padded by `added` empty cells; appending resumes on the new file.
void CsvSink::rewrite(File& f, std::size_t added) {
  std::string old = read_file(f.path, kMaxMetricsBytes), text = header(f.columns);
  std::size_t pos = old.find('\n');
  pos = pos == std::string::npos ? old.size() : pos + 1;
  const std::string pad(added, ',');
  while (pos < old.size()) {
    std::size_t nl = old.find('\n', pos);
    if (nl == std::string::npos) break;
    text.append(old, pos, nl - pos);
    text += pad + "\n";
    pos = nl + 1;
  }
  write_file_atomic(f.path, text);
  ::close(f.fd);
  f.fd = open_append(f.path);
  if (f.fd < 0) throw Error(f.path.string() + ": cannot open for appending: " + std::strerror(errno));
}

void CsvSink::write(const LogRecord& r) {
  File& f = open(r.stage);
  std::map<std::string, std::string> cells = {{"step", std::to_string(r.step)}, {"time", number(r.time)}};
  std::vector<std::string> keys;
  bool rl = false, has_total = false;
  for (const auto& [k, v] : r.values) {
    rl = rl || k == "time/fps" || k.rfind("rollout/", 0) == 0;
    has_total = has_total || k == "time/total_timesteps";
  }
  if (rl && !has_total) {
    keys.push_back("time/total_timesteps");
    cells["time/total_timesteps"] = std::to_string(r.step);
  }
  for (const auto& [k, v] : r.values) keys.push_back(k), cells[k] = number(v);
  std::size_t added = 0;
  for (const auto& k : keys)
    if (std::find(f.columns.begin(), f.columns.end(), k) == f.columns.end()) f.columns.push_back(k), ++added;
  if (added > 0) rewrite(f, added);
  std::string row;
  for (std::size_t i = 0; i < f.columns.size(); ++i) {
    if (i > 0) row += ',';
    if (auto c = cells.find(f.columns[i]); c != cells.end()) row += c->second;
  }
  write_all(f.fd, row + "\n", f.path);
}

void CsvSink::rewind(const nlohmann::json&, const std::vector<MetricRecord>& records) {
  for (auto& [stage, f] : files_)
    if (f.fd >= 0) ::close(f.fd);
  files_.clear();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir_, ec))
    if (e.is_directory(ec)) fs::remove(e.path() / "progress.csv", ec);
  const double no_wall_time = 0;  // the CSV has no wall-time column
  for (const auto& r : records) write(LogRecord{r.stage, r.step, r.time, no_wall_time, r.values});
}

// --- TensorBoard --------------------------------------------------------------------------------

uint32_t crc32c(std::string_view data, uint32_t crc) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (unsigned char b : data) crc = table[(crc ^ b) & 0xff] ^ (crc >> 8);
  return ~crc;
}

uint32_t masked_crc32c(std::string_view data) {
  uint32_t crc = crc32c(data);
  return ((crc >> 15) | (crc << 17)) + 0xa282ead8u;
}

std::string tfrecord(std::string_view data) {
  std::string len;
  fixed(len, data.size(), 8);
  std::string out = len;
  fixed(out, masked_crc32c(len), 4);
  out.append(data);
  fixed(out, masked_crc32c(data), 4);
  return out;
}

std::string tb_file_version_event(double wall_time) {
  std::string e;
  field_double(e, kEventWallTime, wall_time);
  field_bytes(e, kEventFileVersion, "brain.Event:2");
  return e;
}

std::string tb_scalars_event(double wall_time, int64_t step, const std::string& tag_prefix, const MetricList& values) {
  std::string summary;
  for (const auto& [k, v] : values) {
    std::string value;
    field_bytes(value, kValueTag, tag_prefix + k);
    field_float(value, kValueSimpleValue, static_cast<float>(v));
    field_bytes(summary, kSummaryValue, value);
  }
  std::string e;
  field_double(e, kEventWallTime, wall_time);
  if (step != 0) {  // proto3 leaves a zero out
    key(e, kEventStep, 0);
    varint(e, static_cast<uint64_t>(step));
  }
  field_bytes(e, kEventSummary, summary);
  return e;
}

TensorBoardSink::~TensorBoardSink() {
  if (fd_ >= 0) ::close(fd_);
}

void TensorBoardSink::open(double wall_time) {
  fs::create_directories(dir_);
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "%010lld", static_cast<long long>(wall_time));
  const std::string base = "events.out.tfevents." + std::string(stamp) + "." + host_name();
  // A resumed run gets its own file (TensorBoard reads every file of the folder); O_EXCL keeps
  // two processes started in the same second apart.
  for (int k = 1; fd_ < 0; ++k) {
    path_ = dir_ / (k == 1 ? base : base + "." + std::to_string(k));
    fd_ = open_append(path_, O_EXCL);
    if (fd_ < 0 && (errno != EEXIST || k == 1000))
      throw Error(path_.string() + ": cannot create the TensorBoard event file: " + std::strerror(errno));
  }
  write_all(fd_, tfrecord(tb_file_version_event(wall_time)), path_);
}

static bool is_event_file(const fs::path& p) { return p.filename().string().rfind("events.out.tfevents.", 0) == 0; }

nlohmann::json TensorBoardSink::mark() const {
  nlohmann::json m = nlohmann::json::object();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec))
    if (is_event_file(e.path()) && e.is_regular_file(ec)) m[e.path().filename().string()] = e.file_size(ec);
  return m;
}

void TensorBoardSink::rewind(const nlohmann::json& mark, const std::vector<MetricRecord>&) {
  if (fd_ >= 0) ::close(fd_), fd_ = -1;  // the next record starts a new file
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir_, ec))
    if (is_event_file(e.path())) files.push_back(e.path());
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    if (!mark.is_object() || !mark.contains(name)) {
      fs::remove(f, ec);  // written after the mark
      continue;
    }
    const auto size = mark[name].is_number_unsigned() ? mark[name].get<std::uintmax_t>() : ~std::uintmax_t{0};
    if (!fs::is_regular_file(f) || fs::file_size(f) < size)
      throw Error(f.string() + ": shorter than the journal says (" + mark[name].dump() +
                  " bytes); the run's TensorBoard file was changed");
    fs::resize_file(f, size);
  }
}

void TensorBoardSink::write(const LogRecord& r) {
  if (fd_ < 0) open(r.wall_time);
  write_all(fd_, tfrecord(tb_scalars_event(r.wall_time, r.step, r.stage + "/", r.values)), path_);
}

// --- dropping one stage's records -----------------------------------------------------------------

namespace {

// A cursor over protobuf bytes read back from disk: every read is bounds-checked.
struct Wire {
  std::string_view b;
  bool ok = true;
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (b.empty()) break;
      const auto c = static_cast<unsigned char>(b.front());
      b.remove_prefix(1);
      v |= uint64_t{c & 0x7fu} << shift;
      if (!(c & 0x80)) return v;
    }
    ok = false;
    return 0;
  }
  // Skips a field of `wire_type`, or returns its bytes when length-delimited.
  std::string_view field(int wire_type) {
    std::size_t n = 0;
    if (wire_type == 0) return varint(), std::string_view();
    if (wire_type == 1) n = 8;
    if (wire_type == 5) n = 4;
    if (wire_type == 2) n = static_cast<std::size_t>(varint());
    if (!ok || (wire_type != 1 && wire_type != 2 && wire_type != 5) || n > b.size()) {
      ok = false;
      return {};
    }
    std::string_view out = b.substr(0, n);
    b.remove_prefix(n);
    return out;
  }
  // The first length-delimited field `number` of the message, if any.
  std::optional<std::string_view> find(int number) {
    while (ok && !b.empty()) {
      const uint64_t k = varint();
      std::string_view v = field(static_cast<int>(k & 7));
      if (ok && (k & 7) == 2 && (k >> 3) == static_cast<uint64_t>(number)) return v;
    }
    return std::nullopt;
  }
};

// The tag of an Event's first summary value ("" for the file_version event); nullopt if malformed.
std::optional<std::string> event_tag(std::string_view event) {
  Wire e{event};
  auto summary = e.find(kEventSummary);
  if (!e.ok) return std::nullopt;
  if (!summary) return std::string();
  Wire s{*summary};
  auto value = s.find(kSummaryValue);
  if (!s.ok) return std::nullopt;
  if (!value) return std::string();
  Wire v{*value};
  auto tag = v.find(kValueTag);
  if (!v.ok) return std::nullopt;
  return tag ? std::string(*tag) : std::string();
}

uint64_t read_fixed(std::string_view b, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t{static_cast<unsigned char>(b[i])} << (8 * i);
  return v;
}

}  // namespace

void drop_stage_records(const fs::path& run_dir, const std::string& stage) {
  std::error_code ec;
  const fs::path metrics = run_dir / "metrics.jsonl";
  if (fs::exists(fs::symlink_status(metrics, ec))) {
    const std::string text = read_file(metrics, kMaxMetricsBytes);
    std::string kept;
    std::size_t pos = 0;
    int lineno = 0;
    while (pos < text.size()) {
      std::size_t nl = text.find('\n', pos);
      const bool last = nl == std::string::npos;
      std::string_view line(text.data() + pos, (last ? text.size() : nl) - pos);
      pos = last ? text.size() : nl + 1;
      ++lineno;
      if (line.empty()) continue;
      nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("stage") || !j["stage"].is_string()) {
        if (last) break;  // a record cut short by a kill
        throw Error(metrics.string() + ":" + std::to_string(lineno) + ": malformed metrics record");
      }
      if (j["stage"].get<std::string>() != stage) kept.append(line).append("\n");
    }
    write_file_atomic(metrics, kept);
  }
  fs::remove(run_dir / stage / "progress.csv", ec);  // CsvSink starts it again from the new records

  const fs::path tb = run_dir / "tensorboard";
  if (!fs::is_directory(fs::symlink_status(tb, ec))) return;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(tb, ec))
    if (is_event_file(e.path())) files.push_back(e.path());
  const std::string prefix = stage + "/";
  for (const auto& f : files) {
    const std::string bytes = read_file(f, kMaxMetricsBytes);
    std::string kept;
    std::size_t pos = 0;
    bool dropped = false;
    while (pos < bytes.size()) {
      const auto bad = [&](const std::string& what) {
        return Error(f.string() + ": byte " + std::to_string(pos) + ": " + what +
                     "; the TensorBoard file is not one this runner wrote");
      };
      if (bytes.size() - pos < 12) break;  // a record cut short by a kill
      std::string_view head(bytes.data() + pos, 8);
      if (read_fixed(std::string_view(bytes.data() + pos + 8, 4), 4) != masked_crc32c(head))
        throw bad("the record length's CRC does not match");
      const uint64_t n = read_fixed(head, 8);
      if (n > bytes.size() - pos - 12 || bytes.size() - pos - 12 - n < 4) break;  // cut short
      std::string_view data(bytes.data() + pos + 12, static_cast<std::size_t>(n));
      if (read_fixed(std::string_view(bytes.data() + pos + 12 + n, 4), 4) != masked_crc32c(data))
        throw bad("the record's CRC does not match");
      const auto tag = event_tag(data);
      if (!tag) throw bad("a malformed Event");
      const std::size_t size = static_cast<std::size_t>(16 + n);
      if (tag->rfind(prefix, 0) == 0)
        dropped = true;
      else
        kept.append(bytes, pos, size);
      pos += size;
    }
    if (dropped) write_file_atomic(f, kept);
  }
}

}  // namespace il::detail
