#include "il/report/table.h"

#include "il/report/format.h"

namespace il::report {

std::string md_table(const std::vector<std::string>& head, const std::vector<Row>& rows, std::size_t left) {
  std::string s = "|";
  for (const auto& h : head) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < head.size(); ++i) s += i >= left ? "---:|" : "---|";
  s += "\n";
  for (const auto& r : rows) {
    s += "|";
    for (const auto& c : r.cells) s += " " + c + " |";
    s += "\n";
  }
  return s;
}

std::string html_table(const std::vector<std::string>& head, const std::vector<Row>& rows, std::size_t left) {
  std::string s = "<table>\n<thead><tr>";
  for (const auto& h : head) s += "<th>" + html_escape(h) + "</th>";
  s += "</tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    s += "<tr>";
    for (std::size_t i = 0; i < r.cells.size(); ++i)
      s += (i >= left ? "<td class=\"n\">" : "<td>") + html_escape(r.cells[i]) + "</td>";
    s += "</tr>\n";
  }
  return s + "</tbody>\n</table>\n";
}

}  // namespace il::report
