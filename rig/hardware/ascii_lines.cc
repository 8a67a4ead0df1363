#include "rig/hardware/ascii_lines.h"

#include <cmath>
#include <cstdlib>

namespace conelab::rig {

Status ValidateAsciiFormat(const AsciiLineFormat& f) {
  if (f.terminator.empty()) return InvalidArgument("inclinometer terminator must not be empty");
  if (f.lines_per_record < 1 || f.lines_per_record > 16) {
    return InvalidArgument("inclinometer lines_per_record must be in [1, 16], got " + std::to_string(f.lines_per_record));
  }
  if (!std::isfinite(f.scale) || f.scale == 0.0) return InvalidArgument("inclinometer scale must be a finite non-zero number");
  if (f.max_line < 8 || f.max_line > 4096) {
    return InvalidArgument("inclinometer max_line must be in [8, 4096], got " + std::to_string(f.max_line));
  }
  std::regex compiled;
  try {
    compiled = std::regex(f.pattern, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    return InvalidArgument("inclinometer pattern does not compile: " + std::string(e.what()));
  }
  const int groups = static_cast<int>(compiled.mark_count());
  for (const auto& [name, g] : {std::pair<const char*, int>{"pitch_group", f.pitch_group}, {"roll_group", f.roll_group}}) {
    if (g < 1 || g > groups) {
      return InvalidArgument(std::string("inclinometer ") + name + " must name one of the pattern's " +
                             std::to_string(groups) + " groups, got " + std::to_string(g));
    }
  }
  if (f.pitch_group == f.roll_group) return InvalidArgument("inclinometer pitch_group and roll_group must differ");
  return Status::Ok();
}

AsciiLineParser::AsciiLineParser(AsciiLineFormat format)
    : format_(std::move(format)), pattern_(format_.pattern, std::regex::ECMAScript) {}

void AsciiLineParser::Feed(std::string_view bytes, std::vector<std::array<double, 2>>* out) {
  partial_.append(bytes);
  while (true) {
    const size_t end = partial_.find(format_.terminator);
    if (end == std::string::npos) {
      // Longer than a line and the start of its terminator could be: noise, dropped.
      if (partial_.size() > format_.max_line + format_.terminator.size() - 1) {
        // ... but for its last bytes, which may be the start of a terminator split between reads.
        partial_.erase(0, partial_.size() - (format_.terminator.size() - 1));
        if (!overlong_) ++counters_.too_long;
        overlong_ = true;
      }
      return;
    }
    std::string line = partial_.substr(0, end);
    partial_.erase(0, end + format_.terminator.size());
    if (overlong_ || line.size() > format_.max_line) {
      if (!overlong_) ++counters_.too_long;
      overlong_ = false;
      lines_.clear();  // a record broken by noise starts again
      continue;
    }
    lines_.push_back(std::move(line));
    if (static_cast<int>(lines_.size()) < format_.lines_per_record) continue;
    std::string record;
    for (size_t k = 0; k < lines_.size(); ++k) record += (k ? " " : "") + lines_[k];
    lines_.clear();
    Record(record, out);
  }
}

void AsciiLineParser::Record(const std::string& text, std::vector<std::array<double, 2>>* out) {
  std::smatch m;
  if (!std::regex_search(text, m, pattern_)) {
    ++counters_.unmatched;
    return;
  }
  auto number = [&](int group, double* v) {
    const std::string s = m[static_cast<size_t>(group)].str();
    char* end = nullptr;
    *v = std::strtod(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size() && std::isfinite(*v);
  };
  double pitch = 0.0, roll = 0.0;
  if (!number(format_.pitch_group, &pitch) || !number(format_.roll_group, &roll)) {
    ++counters_.unmatched;
    return;
  }
  out->push_back({pitch * format_.scale, roll * format_.scale});
  ++counters_.records;
}

}  // namespace conelab::rig
