// Tables of a report, the same rows as Markdown and as HTML.
#pragma once
#include <string>
#include <vector>

namespace il::report {

struct Row {
  std::vector<std::string> cells;
};
// Columns before `left` are text (left-aligned), the others numbers (right-aligned).
std::string md_table(const std::vector<std::string>& head, const std::vector<Row>& rows, std::size_t left = 1);
std::string html_table(const std::vector<std::string>& head, const std::vector<Row>& rows, std::size_t left = 1);

}  // namespace il::report
