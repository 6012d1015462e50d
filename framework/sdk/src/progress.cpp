#include "il/progress.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>

#include <spdlog/spdlog.h>

namespace il {

static std::atomic<bool> g_quiet{false};
void Progress::set_quiet(bool q) { g_quiet = q; }

Progress::Progress(std::string label, int64_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { finish(); }

static std::string hms(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  int t = static_cast<int>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%d:%02d:%02d", t / 3600, t / 60 % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%d:%02d", t / 60, t % 60);
  return buf;
}

void Progress::update(int64_t done) {
  done_ = done;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_).count();
  // Terminal: redraw at most 10 times a second. Log file: a line every 15 s.
  if (since >= (tty_ ? 0.1 : 15.0)) {
    last_ = now;
    draw(false);
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final) {
  if (g_quiet) return;
  double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double rate = el > 0 ? static_cast<double>(done_) / el : 0;
  double frac = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 0;
  double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : -1;
  if (tty_) {
    const int width = 30;
    int fill = static_cast<int>(frac * width);
    std::string bar(static_cast<std::size_t>(std::max(0, std::min(width, fill))), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r%-12s [%s] %3.0f%% %lld/%lld %s  %.1f %s/s  %s<%s  ", label_.c_str(), bar.c_str(),
                 frac * 100, static_cast<long long>(done_), static_cast<long long>(total_), unit_.c_str(), rate,
                 unit_.c_str(), hms(el).c_str(), hms(eta).c_str());
    if (final) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  } else if (!final || done_ > 0) {
    spdlog::info("{}: {}/{} {} ({:.0f}%), {:.1f} {}/s, elapsed {}, ETA {}", label_, done_, total_, unit_, frac * 100,
                 rate, unit_, hms(el), final ? "0:00" : hms(eta));
  }
}

}  // namespace il
