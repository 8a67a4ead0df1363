// A table for the CLI's human output: a header row of names with their units, aligned columns
// (numbers right, text left), two spaces between columns, and an optional "|" between groups.
// Cells are text: format numbers with FormatFixed (never "-0.0000") or leave a cell empty.
#pragma once

#include <string>
#include <vector>

namespace conelab::cli {

class TextTable {
 public:
  enum class Align { kLeft, kRight };
  // A column; `group_break` puts a "|" before it.
  void AddColumn(std::string header, Align align = Align::kRight, bool group_break = false);
  // One row: a cell per column (missing cells are empty).
  void AddRow(std::vector<std::string> cells);
  bool empty() const { return rows_.empty(); }
  std::string Render() const;

 private:
  struct Column {
    std::string header;
    Align align;
    bool group_break;
  };
  std::vector<Column> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// Seconds since the epoch as "2026-12-23 15:31:03" (UTC), "-" for 0 (not yet).
std::string UtcTimeText(double unix_s);

}  // namespace conelab::cli
