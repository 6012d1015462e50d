// A minimal ISO BMFF (MP4) box walk (moov in memory; the top level read box header by box header):
// each box is a 32-bit big-endian size (1: a 64-bit size follows; 0: to the end of its container)
// and a four-character type; containers hold boxes, "full boxes" start with version and flags.
#include "mp4.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <limits>
#include <vector>

#include "il/error.h"
#include "il/files.h"

namespace il::report {

namespace fs = std::filesystem;

namespace {

struct Box {
  std::size_t begin = 0, header = 0, end = 0;  // the box is [begin, end); its payload starts at begin + header
  std::string type;
  std::size_t payload() const { return begin + header; }
};

uint64_t be(const std::string& s, std::size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<uint8_t>(s[at + static_cast<std::size_t>(i)]);
  return v;
}
void put_be(std::string& s, std::size_t at, int bytes, uint64_t v) {
  for (int i = bytes - 1; i >= 0; --i, v >>= 8) s[at + static_cast<std::size_t>(i)] = static_cast<char>(v & 0xff);
}

// The box whose header `h` (its first up to 16 bytes) starts at byte `p` of a container ending
// at `end`; il::Error naming the file when its size runs past `end`.
Box header(const std::string& h, std::size_t p, std::size_t end, const fs::path& file) {
  auto bad = [&](const std::string& what) {
    return Error(file.string() + ": malformed MP4: box at byte " + std::to_string(p) + ": " + what);
  };
  if (h.size() < 8) throw bad("truncated header");
  Box b;
  b.begin = p;
  b.header = 8;
  b.type = h.substr(4, 4);
  uint64_t size = be(h, 0, 4);
  if (size == 1) {
    if (h.size() < 16) throw bad("truncated 64-bit size");
    size = be(h, 8, 8);
    b.header = 16;
  } else if (size == 0) {
    size = end - p;
  }
  if (size < b.header || size > end - p)
    throw bad("'" + b.type + "' of " + std::to_string(size) + " bytes does not fit its container (" +
              std::to_string(end - p) + " bytes left)");
  b.end = p + static_cast<std::size_t>(size);
  return b;
}

// The boxes in [begin, end) of `s`.
std::vector<Box> boxes(const std::string& s, std::size_t begin, std::size_t end, const fs::path& file) {
  std::vector<Box> out;
  for (std::size_t p = begin; p < end; p = out.back().end)
    out.push_back(header(s.substr(p, std::min<std::size_t>(16, end - p)), p, end, file));
  return out;
}

// The top-level boxes of a file of `size` bytes, from their headers alone (the media data may be
// large).
std::vector<Box> top_boxes(std::ifstream& in, std::size_t size, const fs::path& file) {
  std::vector<Box> out;
  for (std::size_t p = 0; p < size; p = out.back().end) {
    std::string h(std::min<std::size_t>(16, size - p), '\0');
    in.seekg(static_cast<std::streamoff>(p));
    if (!in.read(h.data(), static_cast<std::streamsize>(h.size()))) throw Error(file.string() + ": cannot read");
    out.push_back(header(h, p, size, file));
  }
  return out;
}

// Bytes [b.begin, b.end) of the file.
std::string read_box(std::ifstream& in, const Box& b, const fs::path& file) {
  std::string s(b.end - b.begin, '\0');
  in.seekg(static_cast<std::streamoff>(b.begin));
  if (!in.read(s.data(), static_cast<std::streamsize>(s.size()))) throw Error(file.string() + ": cannot read");
  return s;
}

// A box moved to offset 0 (read on its own by read_box).
Box at_zero(Box b) {
  b.end -= b.begin;
  b.begin = 0;
  return b;
}

std::ifstream open_mp4(const fs::path& file, std::size_t& size) {
  std::error_code ec;
  size = static_cast<std::size_t>(fs::file_size(file, ec));
  std::ifstream in(file, std::ios::binary);
  if (ec || !in) throw Error(file.string() + ": cannot open");
  return in;
}

std::vector<Box> children(const std::string& s, const Box& b, const fs::path& file) {
  return boxes(s, b.payload(), b.end, file);
}
const Box* find(const std::vector<Box>& v, const char* type) {
  for (const auto& b : v)
    if (b.type == type) return &b;
  return nullptr;
}
// (A copy: the vector is often a temporary.)
Box need(const std::vector<Box>& v, const char* type, const char* in, const fs::path& file) {
  const Box* b = find(v, type);
  if (!b) throw Error(file.string() + ": malformed MP4: no '" + type + "' box in '" + in + "'");
  return *b;
}

// Adds `shift` to every chunk offset (stco: 32-bit, co64: 64-bit) in [lo, hi) inside the
// containers under `b`. False when a 32-bit offset would overflow.
bool shift_offsets(std::string& s, const Box& b, uint64_t lo, uint64_t hi, uint64_t shift, const fs::path& file) {
  static const char* const kContainers[] = {"moov", "trak", "mdia", "minf", "stbl"};
  for (const auto& c : children(s, b, file)) {
    bool container = false;
    for (const char* k : kContainers) container = container || c.type == k;
    if (container) {
      if (!shift_offsets(s, c, lo, hi, shift, file)) return false;
      continue;
    }
    if (c.type != "stco" && c.type != "co64") continue;
    const int width = c.type == "stco" ? 4 : 8;
    if (c.end - c.payload() < 8) throw Error(file.string() + ": malformed MP4: '" + c.type + "' too short");
    const uint64_t n = be(s, c.payload() + 4, 4);  // after version and flags
    if (n > (c.end - c.payload() - 8) / static_cast<uint64_t>(width))
      throw Error(file.string() + ": malformed MP4: '" + c.type + "' holds fewer than its " + std::to_string(n) +
                  " entries");
    for (uint64_t i = 0; i < n; ++i) {
      const std::size_t at = c.payload() + 8 + static_cast<std::size_t>(i) * static_cast<std::size_t>(width);
      uint64_t o = be(s, at, width);
      if (o < lo || o >= hi) continue;
      o += shift;
      if (width == 4 && o > std::numeric_limits<uint32_t>::max()) return false;
      put_be(s, at, width, o);
    }
  }
  return true;
}

}  // namespace

std::string mp4_video_codec(const fs::path& mp4) {
  std::size_t size = 0;
  std::ifstream in = open_mp4(mp4, size);
  const Box moov_in_file = need(top_boxes(in, size, mp4), "moov", "the file", mp4);
  const std::string s = read_box(in, moov_in_file, mp4);
  for (const auto& trak : children(s, at_zero(moov_in_file), mp4)) {
    if (trak.type != "trak") continue;
    const auto t = children(s, trak, mp4);
    const Box* mdia = find(t, "mdia");
    if (!mdia) continue;
    const auto m = children(s, *mdia, mp4);
    const Box* hdlr = find(m, "hdlr");  // version/flags, pre_defined, then the handler type
    if (!hdlr || hdlr->end - hdlr->payload() < 12 || s.compare(hdlr->payload() + 8, 4, "vide") != 0) continue;
    const auto minf = children(s, need(m, "minf", "mdia", mp4), mp4);
    const auto stbl = children(s, need(minf, "stbl", "minf", mp4), mp4);
    const Box stsd = need(stbl, "stsd", "stbl", mp4);
    if (stsd.end - stsd.payload() < 8) throw Error(mp4.string() + ": malformed MP4: 'stsd' too short");
    const auto entries = boxes(s, stsd.payload() + 8, stsd.end, mp4);  // after version/flags and the count
    return entries.empty() ? "" : entries.front().type;
  }
  return "";
}

bool mp4_faststart(const fs::path& mp4) {
  std::size_t size = 0;
  std::ifstream in = open_mp4(mp4, size);
  const auto top = top_boxes(in, size, mp4);
  const Box moov = need(top, "moov", "the file", mp4);
  const Box* mdat = find(top, "mdat");
  if (!mdat || moov.begin < mdat->begin) return false;
  // The rewrite holds the file in memory twice: a video past 1 GiB stays as it is (browsers
  // still play it, fetching moov from the end first).
  if (size > (std::size_t{1} << 30)) return false;
  // moov goes where the first mdat begins; everything from there up to moov moves by moov's size.
  std::string head = read_box(in, moov, mp4);
  if (!shift_offsets(head, at_zero(moov), mdat->begin, moov.begin, head.size(), mp4)) return false;
  const std::string s = read_box(in, Box{0, 0, size, ""}, mp4);
  in.close();
  std::string out;
  out.reserve(size);
  out.append(s, 0, mdat->begin).append(head).append(s, mdat->begin, moov.begin - mdat->begin).append(s, moov.end);
  write_file_atomic(mp4, out);
  return true;
}

}  // namespace il::report
