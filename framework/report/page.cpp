// The report page (il/report/page.h): what sections and figures were added, written as
// report.md and a self-contained report.html (PNG figures embedded as base64, the video beside it).
#include "il/report/page.h"

#include <algorithm>
#include <iostream>

#include "il/error.h"
#include "il/files.h"
#include "il/report/format.h"

namespace il::report {

namespace {

// The Provenance list: what run.json (written by every run) says about the code, machine and
// command; empty for a run directory without one. The shared libraries come last, as one item.
std::vector<std::string> provenance_lines(const fs::path& run_dir) {
  const fs::path f = run_dir / "run.json";
  if (!entry_exists(f)) return {};
  json j;
  try {
    j = json::parse(read_file(f));
    if (!j.is_object()) throw Error("not a JSON object");
  } catch (const std::exception& e) {
    return {"run.json unreadable: " + std::string(e.what())};
  }
  auto str = [](const json& v) { return v.is_string() ? v.get<std::string>() : v.is_null() ? "?" : v.dump(); };
  auto at = [&](const char* a, const char* b = nullptr) {
    const json* v = &j;
    for (const char* k : {a, b})
      if (k) v = v->is_object() && v->contains(k) ? &(*v)[k] : nullptr;
    return v ? str(*v) : std::string("?");
  };
  std::vector<std::string> out;
  out.push_back("framework " + at("framework", "version") + ", commit " + at("framework", "git_commit") +
                ", plugin ABI " + at("framework", "plugin_abi"));
  std::string cmd;
  for (const auto& a : j.value("command", json::array())) cmd += (cmd.empty() ? "" : " ") + str(a);
  out.push_back("command: " + cmd + " (in " + at("cwd") + ")");
  std::string threads = "threads: " + at("threads", "used") + " used (spec: " + at("threads", "spec") +
                        ", hardware: " + at("threads", "hardware");
  if (j.contains("threads") && j["threads"].contains("OMP_NUM_THREADS"))
    threads += ", OMP_NUM_THREADS=" + at("threads", "OMP_NUM_THREADS");
  out.push_back("host " + at("host") + ": " + at("cpu", "model") + ", " + at("cpu", "cores") + " cores; " + threads +
                ")");
  std::string time = "started " + at("start_time") + ", ended " + at("end_time") + ": " + at("outcome");
  if (j.contains("exit_status") && !j["exit_status"].is_null()) time += " (exit status " + at("exit_status") + ")";
  if (j.contains("error")) time += ": " + at("error");
  if (j.contains("earlier") && j["earlier"].is_array())
    time += "; resumed, " + std::to_string(j["earlier"].size()) + " earlier invocation(s) in run.json";
  out.push_back(time);
  std::string plugins;
  for (const auto& p : j.value("plugins", json::array()))
    plugins += (plugins.empty() ? "" : ", ") + str(p.value("name", json())) + " (" + str(p.value("file", json())) +
               ", sha256 " + str(p.value("sha256", json())) + ")";
  out.push_back("plugins: " + (plugins.empty() ? std::string("none") : plugins));
  std::vector<std::string> names;
  for (const auto& x : j.value("libraries", json::array())) names.push_back(str(x.value("name", json())));
  std::sort(names.begin(), names.end());
  std::string libs;
  for (const auto& n : names) libs += (libs.empty() ? "" : ", ") + n;
  out.push_back("shared libraries (" + std::to_string(names.size()) + "): " + libs);
  return out;
}
std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
  }
  if (i + 1 == in.size()) {
    uint32_t v = uint8_t(in[i]) << 16;
    out += t[(v >> 18) & 63], out += t[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += t[(v >> 18) & 63], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += '=';
  }
  return out;
}

std::string rel_to(const fs::path& p, const fs::path& base) { return fs::relative(p, base).generic_string(); }

}  // namespace

std::string Contributor::role_title(const std::string&) const { return ""; }

Page::Page(std::vector<RunData> runs, fs::path dir, const ReportOptions& options, std::string gnuplot)
    : runs_(std::move(runs)),
      dir_(std::move(dir)),
      files_dir_(dir_ / "report"),
      options_(options),
      gnuplot_(std::move(gnuplot)) {
  if (runs_.empty()) throw Error("report: no run");
  fs::create_directories(files_dir_);
  result_.dir = dir_;
}

void Page::add_section(Place where, Section s) {
  (where == Place::Lead ? lead_ : where == Place::Body ? body_ : tail_).push_back(std::move(s));
}

bool Page::plot(const gnuplot::Figure& f, const std::string& caption, const std::string& group) {
  const std::string err = gnuplot::draw(gnuplot_, files_dir_, f);
  if (!err.empty()) {
    missing(f.name, err);
    return false;
  }
  result_.plots.push_back(f.name);
  figures_.push_back({Figure::Plot, f.name, f.title, caption, "", group});
  return true;
}

void Page::add_image(const std::string& name, const std::string& title, const std::string& caption) {
  figures_.push_back({Figure::Image, name, title, caption, "", "Plots"});
}

void Page::add_video(const std::string& name, const std::string& title, const std::string& caption,
                     const std::string& note) {
  figures_.push_back({Figure::Video, name, title, caption, note, "Plots"});
}

void Page::missing(const std::string& name, const std::string& why) { result_.missing.push_back(name + ": " + why); }
void Page::note(const std::string& text) { result_.notes.push_back(text); }
void Page::say(const std::string& s) const {
  if (!options_.quiet) std::cerr << "report: " << s << "\n";
}

void Page::write() {
  std::string title =
      multi() ? "Report: " + std::to_string(runs_.size()) + " runs" : "Report: " + runs_[0].dir.filename().string();
  std::string experiment = runs_[0].summary.value("experiment", std::string("?"));
  std::string md = "# " + title + "\n\n";
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(title) +
      "</title>\n<style>\nbody{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}\n"
      "table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #bbb;padding:4px 8px}"
      "th{background:#eee}td.n{text-align:right}\nfigure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}"
      "\nfigcaption{font-size:90%;color:#444}.note{font-size:90%;color:#555}\n</style>\n</head>\n<body>\n<h1>" +
      html_escape(title) + "</h1>\n";
  std::string info = "Experiment: `" + experiment + "`";
  std::string hinfo = "<p>Experiment: <code>" + html_escape(experiment) + "</code>";
  if (multi()) {
    info += "; runs:";
    hinfo += "; runs:";
    for (const auto& r : runs_) {
      info += " `" + r.dir.string() + "`";
      hinfo += " <code>" + html_escape(r.dir.string()) + "</code>";
    }
  } else {
    std::string seed = runs_[0].summary.contains("seed") ? runs_[0].summary["seed"].dump() : "?";
    info += "; seed " + seed + "; run directory `" + runs_[0].dir.string() + "`";
    hinfo += "; seed " + html_escape(seed) + "; run directory <code>" + html_escape(runs_[0].dir.string()) + "</code>";
  }
  md += info +
        ".\nMade by `runner report` from metrics.jsonl, summary.json, state.json, spec.yaml and the stages' files "
        "only.\n\n";
  html += hinfo +
          ".<br>Made by <code>runner report</code> from metrics.jsonl, summary.json, state.json, spec.yaml and the "
          "stages' files only.</p>\n";

  for (const auto* list : {&lead_, &body_})
    for (const auto& s : *list) {
      md += "## " + s.title + "\n\n" + s.markdown + "\n";
      html += "<h2>" + html_escape(s.title) + "</h2>\n" + s.html;
    }

  std::vector<std::string> groups = {"Plots"};
  for (const auto& f : figures_)
    if (std::find(groups.begin(), groups.end(), f.group) == groups.end()) groups.push_back(f.group);
  for (const auto& group : groups) {
    md += "## " + group + "\n\n";
    html += "<h2>" + html_escape(group) + "</h2>\n";
    for (const auto& f : figures_) {
      if (f.group != group) continue;
      if (f.kind == Figure::Video) {
        std::string v = rel_to(files_dir_ / (f.name + ".mp4"), dir_),
                    p = rel_to(files_dir_ / (f.name + "_poster.png"), dir_);
        md += "### " + f.title + "\n\n[![" + f.title + "](" + p + ")](" + v + ")\n\n" + f.caption + " (" + v + ").\n\n";
        if (!f.note.empty()) md += "Note: " + f.note + ".\n\n";
        // muted + playsinline: allowed to play inline everywhere, also on phones; the poster shows
        // before the first frame loads (and stays when the browser cannot decode the file).
        html += "<figure id=\"" + f.name + "\">\n<h3>" + html_escape(f.title) +
                "</h3>\n<video controls muted playsinline preload=\"metadata\" width=\"100%\" poster=\"" + p +
                "\" src=\"" + v + "\"></video>\n<figcaption>" + html_escape(f.caption) + ". <a href=\"" + v +
                "\">MP4</a>";
        if (!f.note.empty()) html += "<br><span class=\"note\">Note: " + html_escape(f.note) + ".</span>";
        html += "</figcaption>\n</figure>\n";
        continue;
      }
      std::string png = rel_to(files_dir_ / (f.name + ".png"), dir_);
      md += "### " + f.title + "\n\n![" + f.title + "](" + png + ")\n\n" + f.caption + "\n";
      std::string b64 = base64(read_file(files_dir_ / (f.name + ".png")));
      html += "<figure id=\"" + f.name + "\">\n<h3>" + html_escape(f.title) + "</h3>\n<img alt=\"" +
              html_escape(f.title) + "\" src=\"data:image/png;base64," + b64 + "\">\n<figcaption>" +
              html_escape(f.caption);
      if (f.kind == Figure::Plot) {
        std::string svg = rel_to(files_dir_ / (f.name + ".svg"), dir_),
                    gp = rel_to(files_dir_ / (f.name + ".gp"), dir_),
                    dat = rel_to(files_dir_ / (f.name + ".dat"), dir_);
        md += "Files: [SVG](" + svg + ") · [gnuplot script](" + gp + ") · [data](" + dat + ")\n";
        html += " <a href=\"" + svg + "\">SVG</a> · <a href=\"" + gp + "\">gnuplot script</a> · <a href=\"" + dat +
                "\">data</a>";
      }
      md += "\n";
      html += "</figcaption>\n</figure>\n";
    }
  }
  auto list = [&](const std::string& heading, const std::vector<std::string>& items) {
    if (items.empty()) return;
    md += "### " + heading + "\n\n";
    html += "<h3>" + html_escape(heading) + "</h3>\n<ul>\n";
    for (const auto& m : items) md += "- " + m + "\n", html += "<li>" + html_escape(m) + "</li>\n";
    md += "\n";
    html += "</ul>\n";
  };
  list("Not in this report", result_.missing);
  std::vector<std::string> notes = result_.notes;
  for (const auto& r : runs_)
    for (const auto& n : r.notes) notes.push_back(r.dir.filename().string() + ": " + n);
  list("Notes", notes);
  std::vector<std::string> prov;
  for (const auto& r : runs_) {
    const std::string who = multi() ? r.dir.filename().string() + ": " : "";
    for (const auto& line : provenance_lines(r.dir)) prov.push_back(who + line);
  }
  list("Provenance", prov);
  for (const auto& s : tail_) {
    md += "## " + s.title + "\n\n" + s.markdown;
    html += "<h2>" + html_escape(s.title) + "</h2>\n" + s.html;
  }
  html += "</body>\n</html>\n";
  result_.markdown = dir_ / "report.md";
  result_.html = dir_ / "report.html";
  write_file_atomic(result_.markdown, md);
  write_file_atomic(result_.html, html);
}

}  // namespace il::report
