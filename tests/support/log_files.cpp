#include "il_test/log_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <map>
#include <set>

#include "il/files.h"
#include "il/metrics.h"

namespace il::test {

namespace fs = std::filesystem;

namespace {
// --- an independent TFRecord / protobuf reader ----------------------------------------------------

uint32_t crc32c_bitwise(const std::string& s) {  // bit by bit, unlike the framework's table
  uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0x82F63B78u & (0u - (c & 1u)));
  }
  return ~c;
}
uint32_t masked(uint32_t c) { return ((c >> 15) | (c << 17)) + 0xa282ead8u; }
uint64_t le(const std::string& s, std::size_t at, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(s.at(at + i));
  return v;
}

struct Field {
  int number = 0, wire = 0;
  uint64_t scalar = 0;  // varint, fixed64, fixed32
  std::string bytes;    // length-delimited
};
std::vector<Field> fields(const std::string& msg) {
  std::vector<Field> out;
  std::size_t p = 0;
  auto varint = [&] {
    uint64_t v = 0;
    for (int shift = 0;; shift += 7) {
      unsigned char b = static_cast<unsigned char>(msg.at(p++));
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
  };
  while (p < msg.size()) {
    uint64_t k = varint();
    Field f;
    f.number = static_cast<int>(k >> 3), f.wire = static_cast<int>(k & 7);
    if (f.wire == 0) {
      f.scalar = varint();
    } else if (f.wire == 1) {
      f.scalar = le(msg, p, 8), p += 8;
    } else if (f.wire == 5) {
      f.scalar = le(msg, p, 4), p += 4;
    } else if (f.wire == 2) {
      std::size_t n = varint();
      f.bytes = msg.substr(p, n), p += n;
      EXPECT_EQ(f.bytes.size(), n);
    } else {
      ADD_FAILURE() << "unexpected wire type " << f.wire;
      break;
    }
    out.push_back(f);
  }
  return out;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

std::vector<Event> read_events(const fs::path& file) {
  const std::string data = il::read_file(file);
  std::vector<Event> out;
  std::size_t p = 0;
  while (p < data.size()) {
    EXPECT_GE(data.size() - p, 12u) << "truncated record header";
    const std::string len_bytes = data.substr(p, 8);
    const uint64_t len = le(data, p, 8);
    EXPECT_EQ(le(data, p + 8, 4), masked(crc32c_bitwise(len_bytes))) << "length CRC at " << p;
    const std::string body = data.substr(p + 12, len);
    EXPECT_EQ(body.size(), len);
    EXPECT_EQ(le(data, p + 12 + len, 4), masked(crc32c_bitwise(body))) << "data CRC at " << p;
    p += 12 + len + 4;
    Event e;
    for (const auto& f : fields(body)) {
      if (f.number == 1 && f.wire == 1) {
        std::memcpy(&e.wall_time, &f.scalar, 8);
      } else if (f.number == 2 && f.wire == 0) {
        e.step = static_cast<int64_t>(f.scalar);
      } else if (f.number == 3 && f.wire == 2) {
        e.file_version = f.bytes;
      } else if (f.number == 5 && f.wire == 2) {
        for (const auto& v : fields(f.bytes)) {
          EXPECT_EQ(v.number, 1);  // Summary.value
          std::string tag;
          float x = NAN;
          for (const auto& vf : fields(v.bytes)) {
            if (vf.number == 1 && vf.wire == 2) tag = vf.bytes;
            if (vf.number == 2 && vf.wire == 5) {
              uint32_t bits = static_cast<uint32_t>(vf.scalar);
              std::memcpy(&x, &bits, 4);
            }
          }
          e.values.emplace_back(tag, x);
        }
      } else {
        ADD_FAILURE() << "unexpected Event field " << f.number;
      }
    }
    out.push_back(e);
  }
  return out;
}

// --- a CSV reader (the values are numbers; quoted header cells are not expected here) -----------

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::string text = il::read_file(file);
  EXPECT_TRUE(!text.empty() && text.back() == '\n');
  std::size_t p = 0;
  while (p < text.size()) {
    std::size_t nl = text.find('\n', p);
    std::string line = text.substr(p, nl - p);
    p = nl + 1;
    std::vector<std::string> cells(1);
    for (char c : line) {
      if (c == ',')
        cells.emplace_back();
      else
        cells.back().push_back(c);
    }
    rows.push_back(cells);
  }
  return rows;
}

void expect_sinks_equal_jsonl(const fs::path& run, std::size_t max_event_files) {
  const auto records = il::read_metrics(run / "metrics.jsonl");
  ASSERT_FALSE(records.empty());
  std::set<std::string> stages;
  for (const auto& r : records) stages.insert(r.stage);

  // TensorBoard: in name (= creation) order, each file holds the file_version event, then one
  // event per record: together, the records in order. A resumed run adds a file.
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(run / "tensorboard")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 1u);
  ASSERT_LE(files.size(), max_event_files);
  std::vector<Event> events;
  for (const auto& f : files) {
    EXPECT_EQ(f.filename().string().rfind("events.out.tfevents.", 0), 0u) << f;
    const auto in_file = read_events(f);
    ASSERT_GE(in_file.size(), 1u) << f;
    EXPECT_EQ(in_file[0].file_version, "brain.Event:2") << f;
    EXPECT_TRUE(in_file[0].values.empty());
    events.insert(events.end(), in_file.begin() + 1, in_file.end());
  }
  ASSERT_EQ(events.size(), records.size());
  const double now = static_cast<double>(std::time(nullptr));
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    const auto& e = events[i];
    EXPECT_EQ(e.step, r.step) << i;
    EXPECT_GT(e.wall_time, now - 3600);
    EXPECT_LE(e.wall_time, now + 1);
    ASSERT_EQ(e.values.size(), r.values.size()) << i;
    std::map<std::string, float> got(e.values.begin(), e.values.end());
    for (const auto& [k, v] : r.values) {
      ASSERT_TRUE(got.count(r.stage + "/" + k)) << r.stage + "/" + k;
      EXPECT_TRUE(same(got[r.stage + "/" + k], static_cast<float>(v))) << k << " " << v;
    }
  }

  // progress.csv per stage: header step, time + the union of keys; one row per record.
  for (const std::string& stage : stages) {
    auto rows = read_csv(run / stage / "progress.csv");
    std::vector<const il::MetricRecord*> mine;
    for (const auto& r : records)
      if (r.stage == stage) mine.push_back(&r);
    ASSERT_EQ(rows.size(), mine.size() + 1) << stage;
    const auto& head = rows[0];
    ASSERT_GE(head.size(), 2u);
    EXPECT_EQ(head[0], "step");
    EXPECT_EQ(head[1], "time");
    std::set<std::string> keys;
    for (const auto* r : mine)
      for (const auto& [k, v] : r->values) keys.insert(k);
    std::set<std::string> columns(head.begin() + 2, head.end());
    const std::string total = "time/total_timesteps";  // added for RL stages: the step
    if (!keys.count(total)) columns.erase(total);
    EXPECT_EQ(columns, keys) << stage;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      const auto& row = rows[i + 1];
      ASSERT_EQ(row.size(), head.size());
      EXPECT_EQ(std::stoll(row[0]), mine[i]->step);
      EXPECT_DOUBLE_EQ(std::stod(row[1]), mine[i]->time);
      std::map<std::string, double> want(mine[i]->values.begin(), mine[i]->values.end());
      for (std::size_t c = 2; c < head.size(); ++c) {
        if (!want.count(head[c])) {
          if (head[c] == total && !row[c].empty())
            EXPECT_EQ(row[c], row[0]);
          else
            EXPECT_EQ(row[c], "") << head[c];
          continue;
        }
        EXPECT_TRUE(same(std::stod(row[c]), want[head[c]])) << stage << " " << head[c] << " " << row[c];
      }
    }
  }
}

}  // namespace il::test
