#include "proto/convert/json_locator.h"

#include <cctype>

namespace conelab {
namespace {

class Scanner {
 public:
  Scanner(std::string_view text, std::map<std::string, int, std::less<>>* lines)
      : s_(text), lines_(lines) {}

  std::string Run() {
    SkipSpace();
    if (!Value("")) return error_;
    SkipSpace();
    if (i_ != s_.size()) return Error("unexpected text after the JSON value");
    return "";
  }

 private:
  bool Value(const std::string& path) {
    SkipSpace();
    (*lines_)[path] = line_;
    if (i_ >= s_.size()) return Fail("unexpected end of text");
    const char c = s_[i_];
    if (c == '{') return Object(path);
    if (c == '[') return Array(path);
    if (c == '"') return String(nullptr);
    if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) return Number();
    for (const std::string_view word : {"true", "false", "null"}) {
      if (s_.substr(i_, word.size()) == word) {
        Advance(word.size());
        return true;
      }
    }
    return Fail(std::string("unexpected character '") + c + "'");
  }

  bool Object(const std::string& path) {
    Advance(1);
    SkipSpace();
    if (Peek('}')) return Advance(1), true;
    while (true) {
      SkipSpace();
      std::string key;
      if (!Peek('"')) return Fail("expected a \"key\"");
      if (!String(&key)) return false;
      SkipSpace();
      if (!Peek(':')) return Fail("expected ':' after the key \"" + key + "\"");
      Advance(1);
      if (!Value(path.empty() ? key : path + "." + key)) return false;
      SkipSpace();
      if (Peek(',')) {
        Advance(1);
        continue;
      }
      if (Peek('}')) return Advance(1), true;
      return Fail("expected ',' or '}' after the value of \"" + key + "\"");
    }
  }

  bool Array(const std::string& path) {
    Advance(1);
    SkipSpace();
    if (Peek(']')) return Advance(1), true;
    for (int index = 0;; ++index) {
      if (!Value(path + "[" + std::to_string(index) + "]")) return false;
      SkipSpace();
      if (Peek(',')) {
        Advance(1);
        continue;
      }
      if (Peek(']')) return Advance(1), true;
      return Fail("expected ',' or ']' in the array");
    }
  }

  bool String(std::string* out) {
    Advance(1);
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\n') return Fail("unterminated string");
      if (s_[i_] == '\\') Advance(1);
      if (out != nullptr && i_ < s_.size()) out->push_back(s_[i_]);
      Advance(1);
    }
    if (i_ >= s_.size()) return Fail("unterminated string");
    Advance(1);
    return true;
  }

  bool Number() {
    const size_t start = i_;
    if (Peek('-')) Advance(1);
    while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.' ||
                              s_[i_] == 'e' || s_[i_] == 'E' || s_[i_] == '+' || s_[i_] == '-')) {
      Advance(1);
    }
    if (i_ == start || (i_ == start + 1 && s_[start] == '-')) return Fail("malformed number");
    return true;
  }

  void SkipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) Advance(1);
  }
  bool Peek(char c) const { return i_ < s_.size() && s_[i_] == c; }
  void Advance(size_t n) {
    for (size_t k = 0; k < n && i_ < s_.size(); ++k, ++i_) {
      if (s_[i_] == '\n') {
        ++line_;
        column_ = 1;
      } else {
        ++column_;
      }
    }
  }
  bool Fail(const std::string& what) {
    error_ = Error(what);
    return false;
  }
  std::string Error(const std::string& what) const {
    return "line " + std::to_string(line_) + ", column " + std::to_string(column_) + ": " + what;
  }

  std::string_view s_;
  std::map<std::string, int, std::less<>>* lines_;
  size_t i_ = 0;
  int line_ = 1, column_ = 1;
  std::string error_;
};

}  // namespace

JsonLocator::JsonLocator(std::string_view text) { syntax_error_ = Scanner(text, &lines_).Run(); }

std::optional<int> JsonLocator::LineOf(std::string_view path) const {
  std::string p(path);
  while (true) {
    if (const auto it = lines_.find(p); it != lines_.end()) return it->second;
    if (p.empty()) return std::nullopt;
    // Drop the last component: "a.b[2].c" -> "a.b[2]" -> "a.b" -> "a" -> "".
    const size_t cut = p.find_last_of(".[");
    p = cut == std::string::npos ? "" : p.substr(0, cut);
  }
}

}  // namespace conelab
