// The report's video: CarRacing with the scripted pilot as all three "policies" of a synthetic
// run (skipped when those plugins are not built). The file's codec is read from its own boxes
// (stsd) and by OpenCV's decoder; headless Chromium (Debian `chromium`, skipped when absent) must
// decode the H.264 video of report.html and must refuse the mp4v one, which shows that the
// browser check can fail.
#include <gtest/gtest.h>
#include <unistd.h>  // access

#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/report.h"
#include "il_test/support.h"
#include "mp4.h"  // framework/report's own box walk, for its error cases

namespace fs = std::filesystem;

namespace {

const fs::path kFixtures = IL_REPORT_FIXTURES;
constexpr int64_t kSteps = 40;  // the video's episode cap: kSteps + 1 frames

// ---- a tiny MP4 box reader, independent of the report's own (framework/report/mp4.cpp)

uint32_t be32(const std::string& s, std::size_t at) {
  uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<uint8_t>(s.at(at + i));
  return v;
}
uint16_t be16(const std::string& s, std::size_t at) {
  return static_cast<uint16_t>((static_cast<uint8_t>(s.at(at)) << 8) | static_cast<uint8_t>(s.at(at + 1)));
}

struct Box {
  std::string type;
  std::size_t begin, body, end;
};
// The boxes in [begin, end) (32-bit sizes only: what a small video has).
std::vector<Box> boxes(const std::string& s, std::size_t begin, std::size_t end) {
  std::vector<Box> v;
  while (begin + 8 <= end) {
    const std::size_t size = be32(s, begin);
    if (size < 8 || begin + size > end) break;
    v.push_back({s.substr(begin + 4, 4), begin, begin + 8, begin + size});
    begin += size;
  }
  return v;
}
// The first box at `path` (e.g. moov/trak/mdia), or nullopt.
std::optional<Box> box_at(const std::string& s, const std::vector<std::string>& path) {
  std::optional<Box> cur;
  std::size_t b = 0, e = s.size();
  for (const auto& t : path) {
    cur.reset();
    for (const auto& x : boxes(s, b, e))
      if (x.type == t) {
        cur = x;
        break;
      }
    if (!cur) return std::nullopt;
    b = cur->body, e = cur->end;
  }
  return cur;
}

struct Mp4Info {
  std::vector<std::string> top;  // top-level box types in file order
  std::string entry;             // stsd's first sample entry type
  int width = 0, height = 0;     // from that (visual) sample entry
};
Mp4Info mp4_info(const fs::path& p) {
  const std::string s = il::read_file(p);
  Mp4Info m;
  for (const auto& b : boxes(s, 0, s.size())) m.top.push_back(b.type);
  auto stsd = box_at(s, {"moov", "trak", "mdia", "minf", "stbl", "stsd"});
  if (!stsd) return m;
  const std::size_t e = stsd->body + 8;  // after version/flags and the entry count
  m.entry = s.substr(e + 4, 4);
  // VisualSampleEntry: 6 reserved + data_reference_index + 16 bytes pre_defined/reserved, then size.
  m.width = be16(s, e + 8 + 24);
  m.height = be16(s, e + 8 + 26);
  return m;
}

int index_of(const std::vector<std::string>& v, const std::string& x) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] == x) return static_cast<int>(i);
  return -1;
}

// Whether FFmpeg here can encode H.264 at all (Debian's can: libx264), probed through OpenCV's
// FFmpeg backend, which uses the libavcodec the report's writer uses.
bool ffmpeg_has_h264(const fs::path& dir) {
  cv::VideoWriter w((dir / "probe.mp4").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 10,
                    cv::Size(64, 64));
  return w.isOpened();
}

// The chromium executable: $IL_CHROMIUM, else the first of the usual names on PATH; "" if none.
std::string find_chromium() {
  if (const char* e = std::getenv("IL_CHROMIUM"); e && *e) return e;
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "";
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    std::size_t b = 0;
    while (b <= p.size()) {
      std::size_t e = p.find(':', b);
      if (e == std::string::npos) e = p.size();
      fs::path c = fs::path(p.substr(b, e - b)) / name;
      if (!c.parent_path().empty() && access(c.c_str(), X_OK) == 0) return c.string();
      b = e + 1;
    }
  }
  return "";
}

class ReportVideo : public ::testing::Test {
 protected:
  void SetUp() override {
    plugins_ = il::test::plugin_dir();
    if (!fs::exists(plugins_ / "libil_car_racing.so") || !fs::exists(plugins_ / "libil_car_racing_pilot.so"))
      GTEST_SKIP() << "car_racing / car_racing_pilot plugins not built in " << plugins_;
  }
  // fixtures/run_b with the scripted pilot as the expert, BC and DAgger policies.
  fs::path pilot_run(const std::string& name) {
    const fs::path d = tmp_ / name;
    fs::copy(kFixtures / "run_b", d, fs::copy_options::recursive);
    std::string spec = il::read_file(d / "spec.yaml");
    for (const char* st : {"eval_expert", "eval_bc", "eval_dagger"}) {
      std::string key = std::string(st) + ":\n  plugin: evaluator\n  checkpoint: ";
      auto pos = spec.find(key);
      if (pos == std::string::npos) throw il::Error("fixture spec.yaml changed: no " + key);
      auto eol = spec.find('\n', pos + key.size());
      spec.replace(pos, eol - pos, std::string(st) + ":\n  plugin: evaluator\n  policy: {plugin: car_racing_pilot}");
    }
    il::write_file_atomic(d / "spec.yaml", spec);
    return d;
  }
  // Its report.
  il::ReportResult report(const std::string& name, const std::string& codec) {
    const fs::path d = pilot_run(name);
    il::ReportOptions o;
    o.quiet = true;
    o.plugins = &reg_;
    o.video_max_steps = kSteps;
    o.video_codec = codec;
    return il::write_report(d, o);
  }
  // report.html's <video> element played in headless Chromium: what the page's script saw,
  // "decoded WxH frames N" or "error CODE".
  std::string play_in_chromium(const std::string& chromium, const fs::path& run) {
    const std::string html = il::read_file(run / "report.html");
    const auto b = html.find("<video"), e = html.find("</video>");
    if (b == std::string::npos || e == std::string::npos) return "no <video> in report.html";
    std::string tag = html.substr(b, e + 8 - b);
    tag.insert(6, " id=\"v\"");
    // Beside report.html, so that the element's relative src/poster resolve the same way. (No
    // sandbox: the page is our own file, and root or a container without user namespaces could
    // not start one; no /dev/shm: a container's is often too small.)
    il::write_file_atomic(run / "probe.html", "<!DOCTYPE html><html><body>" + tag + R"(
<pre id="out">pending</pre>
<script>
const v = document.getElementById('v'), out = document.getElementById('out');
let shown = false;
function report() {
  if (shown) return;
  shown = true;
  out.textContent = 'decoded ' + v.videoWidth + 'x' + v.videoHeight + ' frames ' +
                    v.getVideoPlaybackQuality().totalVideoFrames;
  v.pause();
}
v.addEventListener('error', () => { shown = true; out.textContent = 'error ' + (v.error ? v.error.code : '?'); });
v.addEventListener('loadeddata', () => v.play().catch(x => { out.textContent = 'play refused: ' + x; }));
v.addEventListener('timeupdate', () => { if (v.currentTime > 0.2) report(); });
v.addEventListener('ended', report);
v.preload = 'auto';
v.load();
</script></body></html>
)");
    std::string cmd = "timeout 120 " + il::test::shell_quote(chromium) +
                      " --headless --disable-gpu --no-first-run --mute-audio --autoplay-policy=no-user-gesture-required"
                      " --virtual-time-budget=30000 --user-data-dir=" +
                      il::test::shell_quote((tmp_ / ("profile-" + run.filename().string())).string()) +
                      " --no-sandbox --disable-dev-shm-usage --dump-dom " +
                      il::test::shell_quote("file://" + fs::absolute(run / "probe.html").string());
    auto r = il::test::run_command(cmd);
    const std::string mark = "<pre id=\"out\">";
    const auto at = r.output.find(mark);
    if (at == std::string::npos)
      return "no result from chromium (exit " + std::to_string(r.status) + "): " + r.output.substr(0, 2000);
    const auto from = at + mark.size();
    return r.output.substr(from, r.output.find('<', from) - from);
  }

  fs::path plugins_;
  il::PluginRegistry reg_{il::PluginRegistry::default_search_path({il::test::plugin_dir()})};
  il::test::TempDir tmp_dir_{"il_report_video"};
  const fs::path tmp_ = tmp_dir_.path;
};

// H.264 (where OpenCV can write it; else the fallback with its note), the moov box first,
// the side-by-side size, every frame decodable, the poster equal to the last frame.
TEST_F(ReportVideo, IsH264MoovFirstAndDecodesToTheEpisode) {
  const bool h264 = ffmpeg_has_h264(tmp_);
  auto r = report("run", "h264");
  const fs::path d = tmp_ / "run", mp4 = d / "report" / "video.mp4";
  ASSERT_TRUE(fs::is_regular_file(mp4)) << (r.notes.empty() ? "" : r.notes.back());
  const std::string md = il::read_file(d / "report.md"), html = il::read_file(d / "report.html");
  Mp4Info m = mp4_info(mp4);
  ASSERT_FALSE(m.top.empty());
  EXPECT_EQ(m.top.front(), "ftyp");
  ASSERT_GE(index_of(m.top, "moov"), 0);
  EXPECT_LT(index_of(m.top, "moov"), index_of(m.top, "mdat")) << "moov after mdat: not faststart";
  EXPECT_EQ(m.width, 3 * 600);
  EXPECT_EQ(m.height, 400);
  if (h264) {
    EXPECT_EQ(m.entry, "avc1");
    EXPECT_EQ(r.video_codec, "avc1");
    EXPECT_NE(md.find("video: report/video.mp4 (H.264, avc1)"), std::string::npos) << md;
    EXPECT_EQ(md.find("mp4v"), std::string::npos) << md;
  } else {  // the fallback, as on a libavcodec without an H.264 encoder
    EXPECT_EQ(m.entry, "mp4v");
    EXPECT_EQ(r.video_codec, "mp4v");
    EXPECT_NE(md.find("has no H.264 encoder"), std::string::npos) << md;
  }

  cv::VideoCapture cap(mp4.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  const int fourcc = static_cast<int>(cap.get(cv::CAP_PROP_FOURCC));
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&fourcc), 4), m.entry);
  cv::Mat frame, last;
  int frames = 0;
  while (cap.read(frame)) {
    ASSERT_EQ(frame.cols, 1800);
    ASSERT_EQ(frame.rows, 400);
    last = frame.clone();
    ++frames;
  }
  EXPECT_EQ(frames, kSteps + 1);
  // The poster is the last frame here (episodes shorter than 100 steps); lossy coding keeps it close.
  cv::Mat poster = cv::imread((d / "report" / "video_poster.png").string());
  ASSERT_EQ(poster.size(), cv::Size(1800, 400));
  ASSERT_FALSE(last.empty());
  cv::Mat absdiff;
  cv::absdiff(poster, last, absdiff);
  cv::Scalar diff = cv::mean(absdiff);
  EXPECT_LT(diff[0] + diff[1] + diff[2], 3 * 6.0) << "decoded last frame differs from the poster";
  cv::Scalar mean, stddev;
  cv::meanStdDev(last, mean, stddev);
  EXPECT_GT(stddev[0], 10.0) << "a flat frame";

  // The inline player: muted + playsinline, the poster and the file beside it.
  EXPECT_NE(html.find("<video controls muted playsinline"), std::string::npos);
  EXPECT_NE(html.find("poster=\"report/video_poster.png\" src=\"report/video.mp4\""), std::string::npos);
  EXPECT_NE(html.find("<a href=\"report/video.mp4\">MP4</a>"), std::string::npos);
}

// mp4v when asked: the file says so, the report explains why browsers will not play it.
TEST_F(ReportVideo, Mp4vWhenAskedCarriesTheNote) {
  auto r = report("run", "mp4v");
  const fs::path d = tmp_ / "run";
  ASSERT_TRUE(fs::is_regular_file(d / "report" / "video.mp4")) << (r.notes.empty() ? "" : r.notes.back());
  EXPECT_EQ(mp4_info(d / "report" / "video.mp4").entry, "mp4v");
  EXPECT_EQ(r.video_codec, "mp4v");
  const std::string md = il::read_file(d / "report.md"), html = il::read_file(d / "report.html");
  EXPECT_NE(md.find("video: report/video.mp4 (mp4v)"), std::string::npos) << md;
  EXPECT_NE(md.find("browsers do not play it inline"), std::string::npos) << md;
  EXPECT_NE(html.find("<span class=\"note\">Note: MPEG-4 Part 2 (mp4v), as asked"), std::string::npos);
}

// The fallback itself: `runner report` with FFmpeg's H.264 encoder hidden (tests/report/
// hide_h264.cpp through LD_PRELOAD) writes mp4v, warns, and says why in the report.
TEST_F(ReportVideo, FallsBackToMp4vWithAWarningWhenTheEncoderIsMissing) {
  const fs::path d = pilot_run("run");
  // (An ASan runner would refuse a preloaded library ahead of its runtime without the option.)
  auto c = il::test::run_command(
      "ASAN_OPTIONS=\"$ASAN_OPTIONS:verify_asan_link_order=0\" LD_PRELOAD=" + il::test::shell_quote(IL_TEST_HIDE_H264) +
      " " + il::test::shell_quote(il::test::runner()) + " report --video-steps " + std::to_string(kSteps) + " " +
      il::test::shell_quote(d.string()));
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_EQ(mp4_info(d / "report" / "video.mp4").entry, "mp4v");
  EXPECT_NE(c.output.find("report: warning: FFmpeg's libavcodec has no H.264 encoder"), std::string::npos) << c.output;
  const std::string md = il::read_file(d / "report.md"), html = il::read_file(d / "report.html");
  EXPECT_NE(md.find("- video: report/video.mp4 (mp4v)"), std::string::npos) << md;
  EXPECT_NE(md.find("Note: FFmpeg's libavcodec has no H.264 encoder"), std::string::npos) << md;
  EXPECT_NE(html.find("<span class=\"note\">Note: FFmpeg's libavcodec has no H.264 encoder"), std::string::npos);
}

TEST_F(ReportVideo, UnknownCodecIsAnErrorNamingTheOption) {
  try {
    report("run", "vp9");
    FAIL() << "no error";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("video_codec: expected h264 or mp4v, got 'vp9'"), std::string::npos)
        << e.what();
  }
  auto c = il::test::run_runner("report --video-codec vp9 " + il::test::shell_quote((tmp_ / "run").string()));
  EXPECT_NE(c.status, 0);
  EXPECT_NE(c.output.find("--video-codec"), std::string::npos) << c.output;
}

// Where reports are read: the H.264 video of report.html decodes in a real browser.
TEST_F(ReportVideo, PlaysInlineInHeadlessChromium) {
  const std::string chromium = find_chromium();
  if (chromium.empty())
    GTEST_SKIP() << "no chromium on PATH (Debian: apt-get install chromium; or set IL_CHROMIUM): the browser check "
                    "is skipped";
  if (!ffmpeg_has_h264(tmp_)) GTEST_SKIP() << "FFmpeg here cannot write H.264: nothing a browser would play";
  report("run", "h264");
  const std::string got = play_in_chromium(chromium, tmp_ / "run");
  EXPECT_EQ(got.rfind("decoded 1800x400 frames ", 0), 0u) << got;
  EXPECT_NE(got, "decoded 1800x400 frames 0") << got;
}

// The same check on the mp4v video must fail (MEDIA_ERR_SRC_NOT_SUPPORTED = 4): the browser
// check above can tell a video that plays from one that does not.
TEST_F(ReportVideo, HeadlessChromiumRefusesTheMp4vVideo) {
  const std::string chromium = find_chromium();
  if (chromium.empty())
    GTEST_SKIP() << "no chromium on PATH (Debian: apt-get install chromium; or set IL_CHROMIUM): the browser check "
                    "is skipped";
  report("run", "mp4v");
  EXPECT_EQ(play_in_chromium(chromium, tmp_ / "run"), "error 4");
}

// The report's box walk on broken files: il::Error naming the file (the report then says "video:
// not made: ..."), never a crash; faststart twice is a no-op the second time.
TEST(Mp4Boxes, BrokenFilesAreErrorsNamingTheFileAndFaststartIsIdempotent) {
  il::test::TempDir tmp("il_mp4");
  const fs::path good = tmp / "good.mp4";
  {
    cv::VideoWriter w(good.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 10, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 5; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * i, 0, 0)));
  }
  const std::string bytes = il::read_file(good);
  Mp4Info m = mp4_info(good);
  ASSERT_LT(index_of(m.top, "mdat"), index_of(m.top, "moov")) << "OpenCV now writes moov first?";
  EXPECT_EQ(il::report::mp4_video_codec(good), "mp4v");
  EXPECT_TRUE(il::report::mp4_faststart(good));
  EXPECT_FALSE(il::report::mp4_faststart(good));
  m = mp4_info(good);
  EXPECT_LT(index_of(m.top, "moov"), index_of(m.top, "mdat"));
  EXPECT_EQ(fs::file_size(good), bytes.size());
  cv::VideoCapture cap(good.string(), cv::CAP_FFMPEG);
  int frames = 0;
  for (cv::Mat f; cap.read(f);) ++frames;
  EXPECT_EQ(frames, 5) << "chunk offsets not shifted with moov";

  auto error_of = [&](const std::string& name, const std::string& content) {
    il::write_file_atomic(tmp / name, content);
    try {
      il::report::mp4_video_codec(tmp / name);
    } catch (const il::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("empty.mp4", "").find("empty.mp4: malformed MP4: no 'moov' box"), std::string::npos);
  EXPECT_NE(error_of("text.mp4", "garbage").find("text.mp4: malformed MP4: box at byte 0: truncated header"),
            std::string::npos);
  EXPECT_NE(error_of("cut.mp4", bytes.substr(0, bytes.size() - 100)).find("cut.mp4: malformed MP4: box at byte "),
            std::string::npos);
  std::string huge = bytes;
  huge[0] = '\x7f';  // ftyp's size now runs past the end of the file
  EXPECT_NE(error_of("huge.mp4", huge).find("'ftyp' of "), std::string::npos);
}

}  // namespace
