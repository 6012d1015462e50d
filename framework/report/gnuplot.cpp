// The gnuplot driver (il/report/gnuplot.h).
#include "il/report/gnuplot.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "il/files.h"

namespace il::gnuplot {

namespace fs = std::filesystem;

std::string quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

std::string text(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c && std::strchr("_^@&~{}", c)) o += '\\';
    o += c;
  }
  return quote(o);
}

std::string data_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += c == '"' ? '\'' : c;
  return o + "\"";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

namespace {
std::string wanted(const std::string& requested) {
  std::string g = requested;
  if (g.empty())
    if (const char* e = std::getenv("IL_GNUPLOT")) g = e;
  return g.empty() ? "gnuplot" : g;
}
bool executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}
}  // namespace

std::string find(const std::string& requested) {
  const std::string g = wanted(requested);
  if (g.find('/') != std::string::npos) return executable(g) ? g : "";
  if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    std::string d;
    while (std::getline(ss, d, ':'))
      if (!d.empty() && executable(fs::path(d) / g)) return (fs::path(d) / g).string();
  }
  return "";
}

std::string not_found_message(const std::string& requested) {
  return "gnuplot not found ('" + wanted(requested) +
         "' is not an executable on PATH); install it (Debian: apt-get install gnuplot-nox) or set $IL_GNUPLOT";
}

std::string run(const std::string& exe, const fs::path& dir, const std::string& name) {
  const fs::path log = dir / (name + ".log");
  const std::string script = name + ".gp";
  pid_t pid = ::fork();
  if (pid < 0) return "fork failed: " + std::string(std::strerror(errno));
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 2), ::dup2(fd, 1), ::close(fd);
    ::execl(exe.c_str(), exe.c_str(), script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  std::string out;
  try {
    out = read_file(log);
  } catch (...) {}
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(dir / (name + ".png")) &&
      fs::exists(dir / (name + ".svg"))) {
    std::error_code ec;
    if (out.find_first_not_of(" \n\t") == std::string::npos) fs::remove(log, ec);
    return "";
  }
  if (out.size() > 600) out = out.substr(0, 600) + "...";
  return "gnuplot " + script + " failed (see " + log.string() + "): " + out;
}

void write_script(const fs::path& dir, const Figure& f) {
  if (!f.data.empty()) write_file_atomic(dir / (f.name + ".dat"), f.data);
  const std::string size = " size " + std::to_string(f.width) + "," + std::to_string(f.height);
  const std::string style = f.enhanced ? " enhanced font 'DejaVu Sans,10'" : " noenhanced";
  std::string gp = "# " + f.title + " — re-make with `gnuplot " + f.name + ".gp` in this folder" +
                   (f.data.empty() ? std::string() : " (data: " + f.name + ".dat)") + "\n";
  gp += "set terminal pngcairo" + size + style + "\n";
  gp += "set output " + quote(f.name + ".png") + "\n" + f.body + "set output\n";
  gp += "set terminal svg" + size + style + " background '#ffffff'\n";
  gp += "set output " + quote(f.name + ".svg") + "\nreset\n" + f.body + "set output\n";
  write_file_atomic(dir / (f.name + ".gp"), gp);
}

std::string draw(const std::string& exe, const fs::path& dir, const Figure& f) {
  write_script(dir, f);
  return run(exe, dir, f.name);
}

}  // namespace il::gnuplot
