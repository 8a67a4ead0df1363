#include "clients/cpp/cli/text_table.h"

#include <algorithm>
#include <cmath>
#include <ctime>

namespace conelab::cli {
namespace {

// Display width: UTF-8 continuation bytes take no column ("°" is one).
size_t Width(const std::string& text) {
  size_t n = 0;
  for (const char c : text) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

}  // namespace

void TextTable::AddColumn(std::string header, Align align, bool group_break) {
  columns_.push_back({std::move(header), align, group_break});
}

void TextTable::AddRow(std::vector<std::string> cells) {
  cells.resize(columns_.size());
  rows_.push_back(std::move(cells));
}

std::string TextTable::Render() const {
  std::vector<size_t> widths(columns_.size());
  for (size_t c = 0; c < columns_.size(); ++c) {
    widths[c] = Width(columns_[c].header);
    for (const auto& row : rows_) widths[c] = std::max(widths[c], Width(row[c]));
  }
  std::string out;
  auto append_line = [&](auto cell_of) {
    std::string line;
    for (size_t c = 0; c < columns_.size(); ++c) {
      if (c > 0) line += columns_[c].group_break ? " | " : "  ";
      const std::string& text = cell_of(c);
      const std::string pad(widths[c] - Width(text), ' ');
      line += columns_[c].align == Align::kRight ? pad + text : text + pad;
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  };
  append_line([&](size_t c) -> const std::string& { return columns_[c].header; });
  for (const auto& row : rows_) append_line([&](size_t c) -> const std::string& { return row[c]; });
  return out;
}

std::string UtcTimeText(double unix_s) {
  if (!(unix_s > 0.0) || !std::isfinite(unix_s)) return "-";
  const std::time_t t = static_cast<std::time_t>(std::floor(unix_s));
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &utc);
  return text;
}

}  // namespace conelab::cli
